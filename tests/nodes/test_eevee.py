"""The TAM Hatching shader node group in EEVEE, measured on real headless EEVEE renders (1 sample).

- tone: a hatched sphere and plane under a sun, a point light and a grey world, against EEVEE's unhatched
  render of the same scene (and, printed, against the TAM engine's render), after a Gaussian blur of sigma
  1.5 % of the width, where a surface is;
- stroke size: spacing on screen (the engine tests' FFT measure) over a 4x change of camera distance, and a
  control closer than the finest level, where strokes do grow and the measure must see it;
- coherence: raising darkness by 1/64 never lightens a pixel by more than 1/255;
- insert / remove / undo / save / reload / append keep node links and images bit-exact; bad input.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import pytest

from helpers.blender import run_bpy
from helpers.render_scene import (
    SCENE_PRELUDE,
    blur,
    darkness,
    enlarged,
    read_png,
    stroke_spacing,
    stroke_width,
    tam_file,
)
from helpers.samples import COLOR_PALETTE
from helpers.snippets import snippet

pytestmark = pytest.mark.blender

EEVEE_PRELUDE = SCENE_PRELUDE + snippet("eevee/eevee_prelude")


def luma_darkness(path: str) -> np.ndarray:
    """1 - the display luma (Rec. 709) of a render: the tone a coloured surface shows."""
    return 1.0 - read_png(path)[..., :3].astype(np.float64) @ np.array([0.2126, 0.7152, 0.0722]) / 255.0


def tone_error(path: str, reference: str, mask: np.ndarray, of: Callable = darkness) -> float:
    """Mean |blurred darkness difference| over the mask; the blur is normalised by the blurred mask, so
    what lies off the surfaces (background, other engines' paper) does not leak in.  ``of``: the darkness
    of a render (default: of its channels' mean; luma_darkness for colours).
    """
    sigma = 0.015 * mask.shape[1]
    m = mask.astype(np.float64)
    norm = np.maximum(blur(m, sigma), 1e-6)
    a = blur(of(path) * m, sigma) / norm
    b = blur(of(reference) * m, sigma) / norm
    return float(np.abs(a - b)[mask].mean())


def stroke_correlation(path: str, reference: str, mask: np.ndarray, shift: int = 0) -> float:
    """Correlation over the mask of two renders' strokes: darkness less its blur of 2 px (the tone), the
    reference's moved `shift` px to the right (a control: the same strokes elsewhere).
    """
    a, b = darkness(path), np.roll(darkness(reference), shift, axis=1)
    a, b = a - blur(a, 2.0), b - blur(b, 2.0)
    a, b = a[mask] - a[mask].mean(), b[mask] - b[mask].mean()
    return float((a * b).sum() / np.sqrt((a * a).sum() * (b * b).sum()))


TONE = EEVEE_PRELUDE + snippet("eevee/tone")


@pytest.mark.slow
@pytest.mark.parametrize("palette", ["", COLOR_PALETTE], ids=["grey", "colour"])
def test_eevee_tone_matches_unhatched(palette, tmp_path, tmp_path_factory, blender_user_dirs):
    """256 px and a stipple TAM (grey, and colour: coloured ink on the paper): strokes keep their size on
    screen (2-3 px wide), so at 128 px a blur of 1.9 px leaves their texture in the measure; at 256 px the
    blur (3.8 px) averages dots, while the long strokes of the hatch style still leave about 0.046 (0.034
    at 384 px).
    """
    tam = tam_file(tmp_path_factory, style="stipple", palette=palette)
    run = run_bpy(TONE, args=[str(tam), str(tmp_path), "256"], user_dirs=blender_user_dirs)
    paths = run.result
    mask = read_png(paths["plain"])[..., 3] == 255
    assert mask.mean() > 0.3
    plain = tone_error(paths["hatched"], paths["plain"], mask)
    engine = tone_error(paths["hatched"], paths["engine"], mask)
    d_h, d_p, d_e = (float(darkness(paths[k])[mask].mean()) for k in ("hatched", "plain", "engine"))
    print(f"mean darkness: hatched EEVEE {d_h:.3f}, plain EEVEE {d_p:.3f}, TAM engine {d_e:.3f}")
    print(f"tone error after blur: vs plain EEVEE {plain:.4f}, vs TAM engine {engine:.4f}")
    assert plain <= 0.04
    # The same strokes in the same places as the engine's (same TAM, UVs and level of detail): the same
    # tone, and strokes that correlate, where the engine's moved by 3 px do not.
    strokes = stroke_correlation(paths["hatched"], paths["engine"], mask)
    moved = stroke_correlation(paths["hatched"], paths["engine"], mask, shift=3)
    print(f"stroke correlation with the engine's: {strokes:.3f}, moved 3 px {moved:.3f}")
    assert engine <= 0.03
    assert strokes >= 0.5 and moved <= 0.2
    # The hatching really is strokes, not a grey copy of the shading.
    assert np.abs(darkness(paths["hatched"]) - darkness(paths["plain"]))[mask].mean() > 0.1


@pytest.mark.slow
def test_eevee_tone_matches_unhatched_agx(tmp_path, tmp_path_factory, blender_user_dirs):
    """The same under AgX (the factory view transform): the group's tone and output go through the
    measured view curve, so paper stays white and the light and shade stay EEVEE's.
    """
    tam = tam_file(tmp_path_factory, style="stipple")
    run = run_bpy(TONE, args=[str(tam), str(tmp_path), "256", "AgX"], user_dirs=blender_user_dirs)
    paths = run.result
    mask = read_png(paths["plain"])[..., 3] == 255
    plain = tone_error(paths["hatched"], paths["plain"], mask)
    print(f"AgX: tone error after blur vs plain EEVEE {plain:.4f}")
    assert plain <= 0.045  # 0.034 measured
    # Paper is white under AgX too (AgX shows scene-linear 1.0 as grey).
    assert read_png(paths["hatched"])[..., :3][mask].max() == 255


SATURATED = EEVEE_PRELUDE + snippet("eevee/saturated")


@pytest.mark.slow
def test_eevee_saturated_colours_under_agx_read_the_colour_lookup(
    tmp_path, tmp_path_factory, blender_user_dirs
):
    """A red sphere on a green floor under AgX, which mixes the channels: the group adds the engine's
    colour lookup of the display luma to the grey curve per channel, so each object's tone is EEVEE's.
    """
    tam = tam_file(tmp_path_factory, style="stipple")
    run = run_bpy(SATURATED, args=[str(tam), str(tmp_path), "256"], user_dirs=blender_user_dirs)
    paths = run.result
    assert paths["lookup nodes"] == 2
    surface = read_png(paths["plain"])[..., 3] == 255
    sphere = read_png(paths["sphere"])[..., 3] == 255
    errors = {}
    for name in ("hatched", "without lookup"):
        errors[name] = [
            tone_error(paths[name], paths["plain"], m, of=luma_darkness) for m in (sphere, surface & ~sphere)
        ]
    print({k: [round(e, 4) for e in v] for k, v in errors.items()})
    # Measured: sphere 0.034, floor 0.030; the grey curve alone (the control) 0.078, 0.049.
    assert max(errors["hatched"]) <= 0.045
    assert max(errors["without lookup"]) > 0.06
    assert all(a < b for a, b in zip(errors["hatched"], errors["without lookup"], strict=True))


OBJECT_OFFSET = EEVEE_PRELUDE + snippet("eevee/object_offset")


@pytest.mark.slow
def test_eevee_object_tile_offset(tmp_path, tmp_path_factory, blender_user_dirs):
    """The node path starts each object's tiling at the engine's per-object offset: two objects with the
    same UVs and material show different parts of the tile, and the same with Break Repetition off.
    """
    tam = tam_file(tmp_path_factory)
    run = run_bpy(OBJECT_OFFSET, args=[str(tam), str(tmp_path)], user_dirs=blender_user_dirs)
    r = run.result
    assert np.allclose(r["stored_on"], r["expected"]) and not np.allclose(r["expected"][0], r["expected"][1])
    assert np.allclose(r["stored_off"], 0.0)

    def halves(path: str) -> float:
        d = darkness(path)
        a, b = d[4:-4, 4:124] - d[4:-4, 4:124].mean(), d[4:-4, 132:252] - d[4:-4, 132:252].mean()
        return float((a * b).sum() / np.sqrt((a * a).sum() * (b * b).sum()))

    on, off = halves(r["on"]), halves(r["off"])
    print(f"correlation of the two planes: {on:.3f} with object offsets, {off:.3f} without")
    assert off > 0.9  # the control: the same strokes on both
    assert abs(on) < 0.3


SPACING = EEVEE_PRELUDE + snippet("eevee/spacing")


@pytest.mark.slow
def test_eevee_constant_stroke_size(tmp_path, tmp_path_factory, blender_user_dirs):
    tam = tam_file(tmp_path_factory)
    run = run_bpy(SPACING, args=[str(tam), str(tmp_path)], user_dirs=blender_user_dirs)
    images = [darkness(p) for p in run.result]
    closest, near, far = (stroke_spacing(d) for d in images)
    print(f"stroke spacing: {closest:.2f} px at distance 0.25, {near:.2f} px at 1, {far:.2f} px at 4")
    w_closest, w_near, w_far = (stroke_width(d) for d in images)
    w_enlarged = stroke_width(enlarged(images[1]))
    print(
        f"stroke width: {w_closest:.2f} px at distance 0.25, {w_near:.2f} px at 1, {w_far:.2f} px at 4; "
        f"the distance-1 image enlarged 2x {w_enlarged:.2f} px"
    )
    # From 1 to 4 the camera-driven level of detail moves two levels coarser: strokes keep their size
    # (widths 1.21 and 1.24 px, spacing 3.9 and 4.2 px). Closer than 1 there is no finer level: the group
    # reads the finest at a finer octave, and strokes keep their size there too (before the octaves they
    # grew 4x on screen: the width read 4.1x, the spacing a bit over 2x).
    assert max(w_closest, w_near, w_far) / min(w_closest, w_near, w_far) < 1.4
    assert max(closest, near, far) / min(closest, near, far) < 1.5
    # Control for the width measure: a level of detail one level off draws the strokes 2x as wide, which it
    # reads as 2.0x, past its bound (the spacing measure reads it as about 1.5x).
    assert w_enlarged / w_near > 1.4 * 1.2


COHERENCE = EEVEE_PRELUDE + snippet("eevee/coherence")


@pytest.mark.slow
def test_eevee_coherence(tmp_path, tmp_path_factory, blender_user_dirs):
    tam = tam_file(tmp_path_factory)
    run = run_bpy(COHERENCE, args=[str(tam), str(tmp_path)], user_dirs=blender_user_dirs)
    worst = 0.0
    for before, after in run.result:
        d0, d1 = darkness(before), darkness(after)
        assert d1.mean() > d0.mean()  # the offset took effect
        worst = max(worst, float((d0 - d1).max()))
    print("largest lightening of a pixel:", worst * 255, "/ 255")
    assert worst <= 1.0 / 255.0 + 1e-9


ROUNDTRIP = EEVEE_PRELUDE + snippet("eevee/state") + snippet("eevee/roundtrip")

RELOAD = EEVEE_PRELUDE + snippet("eevee/state") + snippet("eevee/reload")


@pytest.mark.slow
@pytest.mark.smoke
def test_eevee_insert_remove_undo_save_append(tmp_path, tmp_path_factory, blender_user_dirs):
    tam = tam_file(tmp_path_factory)
    run = run_bpy(ROUNDTRIP, args=[str(tam), str(tmp_path)], user_dirs=blender_user_dirs)
    r = run.result
    print("reports:", r["reports"])
    before, hatched = r["before"], r["hatched"]
    assert before["plane_slots"] == 0 and hatched["plane_slots"] == 1
    assert "Sphere Material" in hatched["materials"] and len(hatched["materials"]) == 2
    assert hatched["materials"]["Sphere Material"] != before["materials"]["Sphere Material"]
    assert len(hatched["images"]) == 3 and all(p is not None for _, p in hatched["images"].values())
    # Remove restores the links exactly (and takes away the material it made); undo steps back exactly.
    assert r["removed"]["materials"] == before["materials"]
    assert r["removed"]["plane_slots"] == 0
    assert r["undo_remove"] == hatched
    assert r["undo_hatch"]["materials"] == before["materials"]
    assert r["hatched_again"]["materials"] == hatched["materials"]
    assert r["hatched_again"]["images"] == hatched["images"]

    run2 = run_bpy(RELOAD, args=[str(tmp_path / "hatched.blend")], user_dirs=blender_user_dirs)
    again = run2.result
    assert again["reloaded"]["materials"] == hatched["materials"]
    assert again["reloaded"]["images"] == hatched["images"]
    assert again["reloaded"]["groups"] == hatched["groups"]
    assert again["appended"]["materials"] == hatched["materials"]
    assert again["appended"]["images"] == hatched["images"]
    assert again["appended"]["groups"] == hatched["groups"]


BAD_INPUT = EEVEE_PRELUDE + snippet("eevee/bad_input")


@pytest.mark.slow
def test_eevee_bad_input(tmp_path, tmp_path_factory, blender_user_dirs):
    tam = tam_file(tmp_path_factory)
    other = tam_file(tmp_path_factory, seed=2)
    run = run_bpy(BAD_INPUT, args=[str(tam), str(tmp_path), str(other)], user_dirs=blender_user_dirs)
    r = run.result
    text = "\n".join(m for _, m in r["reports"])
    print(text)
    assert r["result"] == ["FINISHED"]
    assert "'No Output' has no Material Output" in text
    assert "'No Surface': nothing is connected to the Surface" in text
    assert "'Library Material' is linked from" in text
    assert "of several" in text
    assert "'Several Outputs' is shared with 'D', which has another TAM" in text and r["shared_group"]
    assert all(r["unchanged"].values()), r["unchanged"]
    assert (
        r["several_hatched"] and r["several_target"] == ["Material Output"] and r["second_output_untouched"]
    )
    assert "no material could be hatched" in r["none_hatchable"]
    lens_value, expected = r["footprint"]
    assert lens_value == pytest.approx(expected, rel=1e-5) and expected == pytest.approx(
        36 / 85 / 96, rel=1e-6
    )
    assert r["ortho"][0] == pytest.approx(r["ortho"][1], rel=1e-5) and r["ortho"][2] == 1.0
    relative, absolute = r["stroke_size"]["RELATIVE"], r["stroke_size"]["ABSOLUTE"]
    assert relative[0] == pytest.approx(relative[1], rel=1e-5) and absolute[0] == pytest.approx(
        absolute[1], rel=1e-5
    )
    assert absolute[0] == pytest.approx(36 / 85 / 1280, rel=1e-5) and relative[0] == pytest.approx(
        2 * absolute[0]
    )
    assert r["density"][1] == pytest.approx(r["density"][0] * 0.5, rel=1e-6)
    assert r["images_same_names"] and r["images_changed"]
    assert "was deleted" in r["status"] and r["images_kept"]
    covered = read_png(r["render"])[..., 3] == 255
    d = darkness(r["render"])[covered]
    print(f"TAM deleted: {covered.sum()} px of the cube, mean darkness {d.mean():.3f}")
    assert covered.sum() > 100
    # Still hatched: paper and ink, neither blank nor a flat fill.
    assert 0.1 < d.mean() < 0.9 and (d < 0.05).mean() > 0.05 and (d > 0.5).mean() > 0.05


NO_CAMERA = EEVEE_PRELUDE + snippet("eevee/no_camera")


@pytest.mark.slow
def test_eevee_drivers_without_a_camera(tmp_path_factory, blender_user_dirs):
    """A scene without a camera hatches without an error from the drivers on every frame."""
    run = run_bpy(NO_CAMERA, args=[str(tam_file(tmp_path_factory))], user_dirs=blender_user_dirs)
    r = run.result
    assert "Error in Driver" not in run.stderr + run.stdout
    assert r["no_camera"] == 0.0
    value, expected = r["camera"]
    assert expected > 0 and value == pytest.approx(expected, rel=1e-5)


SETTINGS = EEVEE_PRELUDE + snippet("eevee/settings")


@pytest.mark.slow
def test_eevee_group_takes_rotation_tone_curve_and_level_bias_from_the_object(
    tmp_path, tmp_path_factory, blender_user_dirs
):
    run = run_bpy(
        SETTINGS, args=[str(tam_file(tmp_path_factory)), str(tmp_path)], user_dirs=blender_user_dirs
    )
    r = run.result
    assert r["inputs"] == pytest.approx(
        {"Rotation": 1.1, "Tone Gamma": 0.6, "Tone Contrast": 1.4, "Tone Offset": 0.1, "Level Bias": -1.0}
    )
    mask = np.ones(darkness(r["set"]).shape, bool)
    same = stroke_correlation(r["set"], r["engine"], mask)
    other = stroke_correlation(r["defaults"], r["engine"], mask)
    tones = {k: float(darkness(r[k]).mean()) for k in ("set", "engine", "defaults")}
    print(
        f"stroke correlation with the engine's: {same:.3f} with the settings, {other:.3f} without; "
        f"mean darkness {tones}"
    )
    # With the object's settings the group draws the engine's strokes (rotated, at the biased level);
    # with the defaults, other strokes.
    assert same >= 0.5 and other <= 0.2
    # Its tone goes through the object's tone curve (lib_tone.glsl tone_curve): darkness 0.3 to 0.170.
    d = 1.0 - (1.0 - 0.3) ** 0.6
    curved = float(np.clip((d - 0.5) * 1.4 + 0.5 + 0.1, 0.0, 1.0))
    assert tones["set"] == pytest.approx(curved, abs=0.03)
    assert tones["defaults"] == pytest.approx(0.3, abs=0.03)
