"""Scene Lighting tone against EEVEE: scenes built here, each rendered by EEVEE (1 sample) and by the
engine in the same Blender process, compared as display luminance (luma of the display values) blurred
with a Gaussian of sigma 1.5 % of the width, over the pixels where EEVEE's alpha shows a surface.

Also: white paper stays 255 under AgX and Filmic (the engine inverts the view transform), EEVEE's white
is bare paper and its black full ink, and bad input (odd light energies, a missing image, an unreadable
world) still renders, with a note in the log.
"""

from __future__ import annotations

import numpy as np
import pytest

from helpers.blender import run_bpy
from helpers.render_scene import SCENE_PRELUDE, blur, blurred_pair, compare, darkness, read_png
from helpers.snippets import snippet

pytestmark = pytest.mark.blender

RES = 160
LOD_BIAS = -2.0
MAX_ERROR = 0.04

EEVEE_PRELUDE = SCENE_PRELUDE + snippet("scene_tone/eevee_prelude")

SCENES = snippet("scene_tone/scenes")


MAX_OBJECT_ERROR = 0.075  # the worst object: 0.060 (the sphere under the area light), then 0.045
MIN_STROKES = 0.07  # std of the engine's luminance less its 1 px blur, on every object: 0.143 or more
MIN_OBJECT_PIXELS = 200


def object_ids(objects_png: str) -> np.ndarray:
    """Per pixel, the object (from 1) that render_objects coloured there; 0 for the background."""
    a = read_png(objects_png).astype(np.int64)
    ids = (a[..., 0] > 127) * 1 + (a[..., 1] > 127) * 2 + (a[..., 2] > 127) * 4
    return np.where(a[..., 3] > 127, ids, 0)


def object_failures(eevee_png: str, lum_tam: np.ndarray, ids: np.ndarray) -> dict[int, str]:
    """Objects whose tone, blurred within the object, is off EEVEE's by more than MAX_OBJECT_ERROR on
    average, or that hold no strokes (a grey with EEVEE's tone is not hatching): object id -> why.
    """
    ee = read_png(eevee_png).astype(np.float64) / 255.0
    surface = ee[..., 3] > 0.99
    lum_ee = ee[..., :3] @ np.array([0.2126, 0.7152, 0.0722])
    strokes = lum_tam - blur(lum_tam, 1.0)
    bad = {}
    for k in np.unique(ids[surface]):
        m = surface & (ids == k)
        if m.sum() < MIN_OBJECT_PIXELS:
            continue
        b_ee, b_tam = blurred_pair(lum_ee, lum_tam, m)
        err, std = float(np.abs(b_ee - b_tam)[m].mean()), float(strokes[m].std())
        if err > MAX_OBJECT_ERROR or std < MIN_STROKES:
            bad[int(k)] = f"tone error {err:.4f}, strokes {std:.3f}"
    return bad


GROUPS = {
    "suns": "sun_standard_0,sun_standard_40,sun_standard_70,sun_agx_0,sun_agx_40,sun_agx_70",
    "lights": "point,spot,area,world,environment,environment_turned",
    "materials": (
        "coloured,textured,procedural,emissive,metal,glass,saturated,backface,exposure_plus1,exposure_minus1"
    ),
}


@pytest.mark.slow
@pytest.mark.parametrize("group", list(GROUPS))
def test_tone_matches_eevee(group, tmp_path, blender_user_dirs):
    run = run_bpy(
        EEVEE_PRELUDE + SCENES,
        args=[str(tmp_path), str(RES), GROUPS[group], str(LOD_BIAS)],
        user_dirs=blender_user_dirs,
    )
    errors, flat_passes = {}, []
    for name, ee, tam, objects in run.result:
        err, b_ee, _, mask = compare(ee, tam)
        errors[name] = err
        ids = object_ids(objects)
        assert len(np.unique(ids[mask])) >= 2, name  # the object pass sees the scene's objects
        lum_tam = read_png(tam)[..., :3].astype(np.float64).mean(axis=2) / 255.0
        worst = object_failures(ee, lum_tam, ids)
        print(f"{name}: mean blurred tone error {err:.4f}; failing objects {worst}")
        assert not worst, (name, worst)
        # Control: a flat grey at EEVEE's mean tone fails every scene: by an object's tone in 14 of the 19
        # (not where EEVEE's objects share one tone: world, back faces; nor emissive, environment turned:
        # 0.053, 0.042), by the missing strokes in all. The frame's mean error alone let 5 through.
        flat = np.full(mask.shape, b_ee[mask].mean())
        if not object_failures(ee, flat, ids):
            flat_passes.append(name)
    bad = {k: round(v, 4) for k, v in errors.items() if v > MAX_ERROR}
    assert not bad, bad
    assert not flat_passes, flat_passes


PAPER = EEVEE_PRELUDE + snippet("scene_tone/paper")


@pytest.mark.slow
def test_paper_is_paper_and_eevee_extremes(tmp_path, blender_user_dirs):
    run = run_bpy(PAPER, args=[str(tmp_path), str(RES), "", str(LOD_BIAS)], user_dirs=blender_user_dirs)
    for name, ee_png, tam_png, paper_png, dither_png in run.result:
        ee = read_png(ee_png).astype(np.float64) / 255.0
        surface = ee[..., 3] > 0.99
        lum = ee[..., :3] @ np.array([0.2126, 0.7152, 0.0722])
        _, b_ee, b_tam, _ = compare(ee_png, tam_png)
        white = surface & (b_ee >= 0.99)
        black = surface & (b_ee <= 0.01)
        paper = read_png(paper_png)[..., :3]
        background = ~surface
        print(
            f"{name}: EEVEE white px {white.sum()}, black px {black.sum()}, darkness on white "
            f"{1 - b_tam[white].mean():.4f}, on black {1 - b_tam[black].mean():.4f}, background min "
            f"{paper[background].min()}"
        )
        assert white.sum() > 200 and black.sum() > 200, name  # the scene has both extremes
        assert 1.0 - b_tam[white].mean() <= 0.01, name  # bare paper where EEVEE shows white
        # Full ink where EEVEE shows black: the TAM's darkest tone (63/64 for the test TAMs).
        assert 1.0 - b_tam[black].mean() >= 63 / 64 - 0.01, name
        assert paper[background].min() == 255, name  # exact without dither
        dithered = read_png(dither_png)[..., :3]
        print(f"{name}: with dither 1, background min {dithered[background].min()}")
        assert dithered[background].min() >= 254, name
        assert lum[black].max() < 0.05


BAD_INPUT = EEVEE_PRELUDE + snippet("scene_tone/bad_input")


@pytest.mark.slow
@pytest.mark.smoke
def test_bad_scene_input_renders_with_notes(tmp_path, blender_user_dirs):
    run = run_bpy(BAD_INPUT, args=[str(tmp_path), str(RES), "", str(LOD_BIAS)], user_dirs=blender_user_dirs)
    log = run.stdout + run.stderr
    notes = [line for line in log.splitlines() if "TAM Hatching:" in line]
    print("\n".join(notes))
    pngs, objects = run.result
    ids = object_ids(objects)
    for png in pngs:
        d = darkness(png)
        strokes = d - blur(d, 1.0)
        # Each surface (sphere, floor) is hatched: neither solid black nor blank paper, nor a flat grey.
        # The frame's mean alone (0.05-0.95) passed a solid black sphere and floor, 0.66 with the paper.
        per_object = [
            (round(float(d[ids == k].mean()), 3), round(float(strokes[ids == k].std()), 3)) for k in (1, 2)
        ]
        print(png, "mean darkness", round(d.mean(), 3), "sphere, floor: (mean, strokes)", per_object)
        for mean, std in per_object:
            assert 0.05 < mean < 0.95 and std > MIN_STROKES
    expected_notes = (
        "energy -500",
        "energy nan",
        "has no pixels",
        "world 'sky world': Cycles could not evaluate it",
        "inside a mesh",
        "'False Color' cannot be inverted",
    )
    for expected in expected_notes:
        assert any(expected in n for n in notes), expected


VIEWPORT_AGX = EEVEE_PRELUDE + snippet("scene_tone/viewport_agx")


@pytest.mark.slow
def test_viewport_shows_paper_under_agx(tmp_path, blender_user_dirs):
    run = run_bpy(
        VIEWPORT_AGX, args=[str(tmp_path), str(RES), "", str(LOD_BIAS)], user_dirs=blender_user_dirs
    )
    f12, shown = (read_png(p)[..., :3].astype(int) for p in run.result)
    diff = np.abs(f12 - shown)
    print("viewport vs F12 under AgX Punchy: max", diff.max(), "mean", diff.mean())
    assert shown.max() == 255 and (shown == 255).all(axis=2).mean() > 0.1  # paper is white
    assert diff.mean() < 1.0 and np.percentile(diff, 99) <= 3


MATERIAL_SWITCH = EEVEE_PRELUDE + snippet("scene_tone/material_switch")


@pytest.mark.slow
def test_tone_from_material_switch(tmp_path, blender_user_dirs):
    """A dark red material hatches darker than Blender's default grey, which the switch falls back to."""
    run = run_bpy(
        MATERIAL_SWITCH, args=[str(tmp_path), str(RES), "", str(LOD_BIAS)], user_dirs=blender_user_dirs
    )
    on, off = (darkness(p).mean() for p in run.result)
    print(f"mean darkness: material {on:.3f}, grey 0.8 {off:.3f}")
    assert on > off + 0.15


MEASURE_SETTINGS = snippet("scene_tone/measure_settings")


def test_measuring_leaves_output_settings(bpy_run):
    """Measuring the view transform saves a 16-bit PNG through the scene's settings: video, EXR and JPEG
    output settings come back as they were; AgX's white point follows exposure (about 16.5 / 2^EV).
    """
    for k, (before, after, white) in enumerate(bpy_run(MEASURE_SETTINGS).result):
        print(before[1], "white at", white)
        assert before == after
        assert white == pytest.approx(16.5 / 2 ** (0.5 * (k + 1)), rel=0.03)


SKY = EEVEE_PRELUDE + snippet("scene_tone/sky")

SKY_GROUPS = {"skies": "multiple,single,preetham,hosek", "gradient_room": "gradient,room"}


@pytest.mark.slow
@pytest.mark.parametrize("group", list(SKY_GROUPS))
def test_sky_and_node_worlds_match_eevee(group, tmp_path, blender_user_dirs):
    """Worlds the node reading does not cover (every Sky Texture type, its sun disc taken out as EEVEE's
    world sun; a Gradient through a Color Ramp and a Mix; a room lit through its window) light the tone
    as EEVEE shows them, object by object; unevaluated (the viewport colour, as before) they fail.
    """
    run = run_bpy(
        SKY, args=[str(tmp_path), str(RES), SKY_GROUPS[group], str(LOD_BIAS)], user_dirs=blender_user_dirs
    )
    for name, ee, tam, unevaluated, objects, notes in run.result:
        ids = object_ids(objects)
        err, *_ = compare(ee, tam)
        lum_tam = read_png(tam)[..., :3].astype(np.float64).mean(axis=2) / 255.0
        lum_old = read_png(unevaluated)[..., :3].astype(np.float64).mean(axis=2) / 255.0
        worst = object_failures(ee, lum_tam, ids)
        old = object_failures(ee, lum_old, ids)
        print(f"{name}: mean blurred tone error {err:.4f}; failing objects {worst}; notes {notes}")
        print(f"{name} unevaluated: mean error {compare(ee, unevaluated)[0]:.4f}; failing objects {old}")
        assert not notes, (name, notes)
        assert not worst, (name, worst)
        assert err <= MAX_ERROR, (name, err)
        assert old, name  # the control: the viewport colour's light fails


MANY_LIGHTS = EEVEE_PRELUDE + snippet("scene_tone/many_lights")


@pytest.mark.slow
def test_many_lights_all_count(tmp_path, blender_user_dirs):
    """13 area lights in a row all light the tone (the shader takes 16); of 24 points in a grid the 8
    weakest at the scene's centre join the nearest of the 16 kept.  Controls: the first 8 lights alone
    (what the shader took before) fail both scenes; the first 16 alone, the rest dropped, fail the grid's
    frame bound.
    """
    run = run_bpy(MANY_LIGHTS, args=[str(tmp_path), str(RES), "", str(LOD_BIAS)], user_dirs=blender_user_dirs)
    for name, ee, tam, first8, first16, objects, notes in run.result:
        ids = object_ids(objects)
        lum = {
            k: read_png(p)[..., :3].astype(np.float64).mean(axis=2) / 255.0
            for k, p in (("tam", tam), ("first8", first8), ("first16", first16))
        }
        fails = {k: object_failures(ee, v, ids) for k, v in lum.items()}
        errs = {
            k: round(compare(ee, p)[0], 4)
            for k, p in (("tam", tam), ("first8", first8), ("first16", first16))
        }
        print(f"{name}: frame errors {errs}; failing objects {fails}; notes {notes}")
        assert not fails["tam"], (name, fails["tam"])
        assert errs["tam"] <= MAX_ERROR, name
        assert fails["first8"], name
        if name == "grid":
            # Left out, the 8 weakest leave the frame 0.044 off (the sphere 0.064 darker); as ambient light
            # it was 0.043 (the sphere 0.063 lighter); joined to their neighbours 0.030 (+0.006).
            assert errs["first16"] > MAX_ERROR, name
            assert notes == [
                "8 lights beyond the 16 strongest are added to the nearest kept light of their type"
            ]
        else:
            assert not notes, notes


LUMA_LOOKUP = snippet("scene_tone/luma_lookup")


def test_colour_lookup_only_where_the_view_mixes_channels(bpy_run):
    """The colour lookup of the display luma (color_management.luma_correction) is there for AgX, whose
    bright saturated colours show far from the grey curve per channel, and is None for Standard and
    Filmic (per channel); greys need no correction.
    """
    r = bpy_run(LUMA_LOOKUP).result
    assert r["Standard"] is None and r["Filmic"] is None
    agx = r["AgX"]
    print(agx)
    assert agx["greys"] <= 0.002
    assert agx["red"] > 0.2  # AgX takes a bright red toward white
