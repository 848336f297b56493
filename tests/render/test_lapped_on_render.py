"""Lapped patches made on render (lapped_on_render.py): a mesh with no UV map and no patches of its own is
drawn on its first F12 with strokes that follow the form, as Unwrap for Hatching would draw it, its data
left as it was; a second process reads the patches from the disk cache; a deforming mesh carries them; a
mesh whose modifiers change its topology keeps the box projection, with a note; patches do not wrap over a
flat-shaded cube's edges, so each face is hatched with straight strokes; a mesh whose UV map is stretched
over much of it (a map left from the cube a model was built from) is drawn through patches too, unless a
UV map is named in its settings.
"""

from __future__ import annotations

import numpy as np
import pytest

from helpers.blender import run_bpy
from helpers.form import (
    RIGGED_TUBE,
    TORUS_VIEW,
    angle_error,
    grid,
    hatched,
    interior,
    tube_file,
    tube_inside,
)
from helpers.render_scene import SCENE_PRELUDE, darkness, read_png, tam_file
from helpers.snippets import snippet

pytestmark = pytest.mark.blender

RES = 480
STEP = 4  # px between the grid pixels measured

TORUS = (
    SCENE_PRELUDE + snippet("lapped_on_render/torus_head") + TORUS_VIEW + snippet("lapped_on_render/torus")
)


@pytest.mark.slow
def test_a_mesh_without_uvs_gets_lapped_patches_on_its_first_render(
    tmp_path, tmp_path_factory, blender_user_dirs
):
    tam = tam_file(tmp_path_factory)
    cache = tmp_path / "cache"
    args = [str(tam), str(tmp_path), str(RES), str(STEP)]
    run = run_bpy(TORUS, args=args, user_dirs=blender_user_dirs, env={"TAM_HATCHING_CACHE": str(cache)})
    r = run.result
    assert r["setting"] is True  # on by default
    # Made on render only: the mesh's attributes and UV maps as they were, no patches written to it.
    assert r["unchanged"]
    assert r["unwrap"] == ["FINISHED"]
    directions = np.array(r["directions"])
    inside = interior(np.isfinite(directions[0]))
    figures = {}
    for name in ("first", "again", "box", "operator"):
        d = darkness(r[name])
        mask = inside & grid(hatched(d), STEP, inside.shape)
        figures[name] = float(np.median(angle_error(d, directions, mask, STEP)))
    seconds = {k: round(r[k], 2) for k in ("first seconds", "again seconds")}
    print({k: round(v, 2) for k, v in figures.items()}, seconds)
    # Along the form on the first render, where the box projection turns the strokes every way (the
    # figures of test_lapped: 7.0 against 25.2 degrees).
    assert figures["first"] <= 15.0 < 20.0 < figures["box"]
    # Exactly the strokes of Unwrap for Hatching's patches, and of the next frame (kept in memory).
    first = read_png(r["first"])
    assert np.array_equal(first, read_png(r["operator"]))
    assert np.array_equal(first, read_png(r["again"]))
    assert len(r["cache files"]) == 1
    assert "lapped patches for 'Torus' on render" in run.stdout
    # Modifiers that change the topology: the box projection, said once.
    assert np.array_equal(read_png(r["subsurf"]), read_png(r["subsurf box"]))
    assert "'Torus' has no UV map and modifiers that change its topology" in run.stdout


CACHED = SCENE_PRELUDE + snippet("lapped_on_render/cached")


def test_a_second_process_reads_the_patches_from_the_cache(tmp_path, tmp_path_factory, blender_user_dirs):
    tam = tam_file(tmp_path_factory)
    env = {"TAM_HATCHING_CACHE": str(tmp_path / "cache")}
    first = run_bpy(
        CACHED, args=[str(tam), str(tmp_path / "a"), "first"], user_dirs=blender_user_dirs, env=env
    )
    second = run_bpy(
        CACHED,
        args=[str(tam), str(tmp_path / "b"), "cached", "empty cache"],
        user_dirs=blender_user_dirs,
        env=env,
    )
    made = "lapped patches for 'Torus' on render"
    reports = second.stdout.split("-- empty cache")
    seconds = {k: round(v, 2) for run in (first, second) for k, v in run.result.items() if "seconds" in k}
    print(seconds)
    assert made in first.stdout  # the first process makes them
    assert made not in reports[0]  # the second reads them
    assert made in reports[1]  # the control: with an empty cache it makes them again
    a, b, c = (
        read_png(x) for x in (first.result["first"], second.result["cached"], second.result["empty cache"])
    )
    assert np.array_equal(a, b) and np.array_equal(a, c)
    assert darkness(first.result["first"]).mean() > 0.02  # the torus is drawn


DEFORMED = SCENE_PRELUDE + RIGGED_TUBE + snippet("lapped_on_render/deformed")


def test_patches_made_on_render_stick_to_a_deforming_mesh(tmp_path, tmp_path_factory, blender_user_dirs):
    res, shift = 320, 30
    tam = tam_file(tmp_path_factory)
    args = [str(tam), str(tmp_path), str(res), str(tube_file(tmp_path))]
    env = {"TAM_HATCHING_CACHE": str(tmp_path / "cache")}
    r = run_bpy(DEFORMED, args=args, user_dirs=blender_user_dirs, env=env).result
    mask = tube_inside(res)  # pixels inside the tube in both frames, 4 px from its outline
    residual = {}
    for on in (False, True):
        carried = np.roll(darkness(r[f"{on} rest"]), shift, axis=1)  # the first frame carried along
        for motion in ("shape key", "bone"):
            moved = darkness(r[f"{on} {motion}"])
            residual[f"{'lapped' if on else 'box'} {motion}"] = float(np.abs(moved - carried)[mask].mean())
    print({k: round(v, 4) for k, v in residual.items()})
    for motion in ("shape key", "bone"):
        assert residual[f"box {motion}"] > 0.1, motion  # the box projection swims
        assert residual[f"lapped {motion}"] <= 0.02, motion  # made from the base mesh: carried along


CUBE = SCENE_PRELUDE + snippet("lapped_on_render/cube")


def _face_coherence(d: np.ndarray, corners: list[list[float]]) -> float:
    """How parallel the strokes are over a face: the mean resultant length of their doubled angles over
    the face's hatched pixels, 3 px or more inside its outline (1: all parallel).
    """
    from PIL import Image, ImageDraw

    from helpers.form import stroke_angles

    img = Image.new("L", d.shape[::-1], 0)
    ImageDraw.Draw(img).polygon([tuple(c) for c in corners], fill=1)
    mask = np.asarray(img, bool)
    for axis in (0, 1):  # erode by 3 px
        for k in (-3, 3):
            mask &= np.roll(mask, k, axis=axis)
    mask &= hatched(d, 3.0)
    assert mask.sum() > 500
    a = np.radians(stroke_angles(d))[mask]
    return float(np.abs(np.exp(2j * a).mean()))


def test_patches_stop_at_a_flat_shaded_cubes_edges(tmp_path, tmp_path_factory, blender_user_dirs):
    tam = tam_file(tmp_path_factory)
    env = {"TAM_HATCHING_CACHE": str(tmp_path / "cache")}
    r = run_bpy(CUBE, args=[str(tam), str(tmp_path), "320"], user_dirs=blender_user_dirs, env=env).result
    assert len(r["faces"]) == 3
    cut = [_face_coherence(darkness(r["cut"]), f) for f in r["faces"]]
    wrapped = [_face_coherence(darkness(r["wrapped"]), f) for f in r["faces"]]
    print("coherence per face: cut", [round(c, 3) for c in cut], "wrapped", [round(c, 3) for c in wrapped])
    # Cut at its edges, each face is one straight hatching (0.972 to 0.986); wrapped over them, a patch's
    # coordinates fan out over a face (0.913 on the worst) and stretch its strokes.
    assert min(cut) >= 0.95
    assert min(wrapped) < 0.93


STRETCHED = (
    SCENE_PRELUDE
    + snippet("lapped_on_render/torus_head")
    + TORUS_VIEW
    + snippet("lapped_on_render/stretched")
)


def test_a_stretched_uv_map_is_drawn_through_lapped_patches(tmp_path, tmp_path_factory, blender_user_dirs):
    tam = tam_file(tmp_path_factory)
    env = {"TAM_HATCHING_CACHE": str(tmp_path / "cache")}
    args = [str(tam), str(tmp_path), str(RES), str(STEP)]
    run = run_bpy(STRETCHED, args=args, user_dirs=blender_user_dirs, env=env)
    directions = np.array(run.result["directions"])
    inside = interior(np.isfinite(directions[0]))
    figures = {}
    for name in ("stretched", "named"):
        d = darkness(run.result[name])
        mask = inside & grid(hatched(d), STEP, inside.shape)
        figures[name] = float(np.median(angle_error(d, directions, mask, STEP)))
    print({k: round(v, 2) for k, v in figures.items()})
    assert "'Torus': its UV map is stretched more than 8 to 1 over 100% of the surface" in run.stdout
    assert figures["stretched"] <= 15.0  # as the torus without a UV map (test above)
    # Drawn as the same torus without a UV map is: the same patches, pixel for pixel. The control, the
    # squashed map drawn (its strokes run out into lines around the tube), differs over 0.56 of the torus.
    stretched, no_map, named = (darkness(run.result[k]) for k in ("stretched", "no map", "named"))
    on = np.kron(inside, np.ones((STEP, STEP), bool))
    differ = {
        "no map": int((stretched != no_map).sum()),
        "named": float((np.abs(stretched - named) > 0.1)[on].mean()),
    }
    print("differing", differ)
    assert np.array_equal(stretched, no_map)
    assert differ["named"] > 0.3
