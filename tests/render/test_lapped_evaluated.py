"""Lapped patches made on render through modifiers that change the topology: where they keep the mesh
still (a Mirror, a Subdivision Surface) made on the evaluated mesh, so strokes follow the form there too;
a Mirror before an Armature, made on the base mesh mirrored at rest, so strokes ride on the bent mesh; a
stack that may move the mesh otherwise (a Subdivision Surface and an Armature) keeps the box projection,
with a note.
"""

from __future__ import annotations

import numpy as np
import pytest

from helpers.blender import run_bpy
from helpers.form import grid, hatched, stroke_angles
from helpers.render_scene import SCENE_PRELUDE, darkness, tam_file
from helpers.snippets import snippet

pytestmark = pytest.mark.blender

RES = 400  # px wide, half as high: 5 m across
STEP = 4
TORI = SCENE_PRELUDE + snippet("lapped_evaluated/tori_prelude")
MIRRORED = TORI + snippet("lapped_evaluated/mirrored")


def _radial_error(
    d: np.ndarray, res: int, centres: tuple[float, float] = (-1.2, 1.2)
) -> tuple[float, float, int]:
    """The median angle (degrees) between the strokes and the direction around the tube, which seen from
    above runs radially from the nearer torus' centre (x at ``centres``, m), over the tori's tops (within
    0.18 m of the tube's centre line, 0.8 m from the centre) where strokes show, on a grid of every STEP px:
    on both tori, on the left one (the Mirror's copy), and the grid pixels counted.
    """
    h = res // 2
    x = ((np.arange(0, res, STEP) + 0.5) / res - 0.5)[None, :] * 5.0
    y = (0.5 - (np.arange(0, h, STEP) + 0.5) / h)[:, None] * 2.5
    cx = np.where(np.abs(x - centres[0]) < np.abs(x - centres[1]), centres[0], centres[1])
    radial = -np.degrees(np.arctan2(y, x - cx))  # image y runs down
    mask = (np.abs(np.hypot(x - cx, y) - 0.8) < 0.18) & grid(hatched(d), STEP, radial.shape)
    error = np.abs((grid(stroke_angles(d), STEP, radial.shape) - radial + 90.0) % 180.0 - 90.0)
    left = mask & (cx == centres[0])
    on_left = float(np.median(error[left])) if left.any() else float("nan")
    return float(np.median(error[mask])), on_left, int(mask.sum())


def test_a_mirrored_subdivided_mesh_gets_patches_made_on_its_evaluated_mesh(
    tmp_path, tmp_path_factory, blender_user_dirs
):
    tam = tam_file(tmp_path_factory)
    env = {"TAM_HATCHING_CACHE": str(tmp_path / "cache")}
    run = run_bpy(MIRRORED, args=[str(tam), str(tmp_path), str(RES)], user_dirs=blender_user_dirs, env=env)
    r = run.result
    figures = {name: _radial_error(darkness(r[name]), RES) for name in ("mirrored", "moving", "plain")}
    print("radial error (both, left, samples):", figures)
    assert figures["mirrored"][2] > 1000 and figures["plain"][2] > 500
    # Around the tube on both tori, the Mirror's copy too, as the torus alone without modifiers (measured
    # 20.1 and 18.9 degrees, alone 21.6: the light's tone contours pull the measure off the strokes a
    # little); the box projection (control) turns the strokes every way: 45.3.
    assert figures["mirrored"][0] <= min(30.0, figures["plain"][0] + 5.0)
    assert figures["mirrored"][1] <= 30.0
    assert figures["moving"][0] > 38.0
    assert "may move it: box projection" in run.stdout.split("-- moving")[1]
    assert "box projection" not in run.stdout.split("-- mirrored")[1].split("-- moving")[0]
    # Made once and cached: the second render draws the same pixels; the mesh is left as it was.
    assert np.array_equal(darkness(r["mirrored"]), darkness(r["again"]))
    assert r["unchanged"]
    assert r["still: subsurf"] is True
    for case in ("mirror object", "armature parent", "animated in a strip"):
        assert r[f"still: {case}"] is False, case


RIGGED_MIRROR = TORI + snippet("lapped_evaluated/rigged_mirror")


def test_a_mirrored_mesh_bent_by_an_armature_keeps_its_strokes(tmp_path, tmp_path_factory, blender_user_dirs):
    tam = tam_file(tmp_path_factory)
    env = {"TAM_HATCHING_CACHE": str(tmp_path / "cache")}
    run = run_bpy(
        RIGGED_MIRROR, args=[str(tam), str(tmp_path), str(RES)], user_dirs=blender_user_dirs, env=env
    )
    r = run.result
    shift = 24  # 0.3 m at 80 px per metre
    h = RES // 2
    x = (np.arange(RES) + 0.5) / RES * 5.0 - 2.5 - 0.15  # at rest; the tori's centres at -1.35 and 1.05
    y = (0.5 - (np.arange(h) + 0.5) / h)[:, None] * 2.5
    ring = np.minimum(np.abs(np.hypot(x + 1.35, y) - 0.8), np.abs(np.hypot(x - 1.05, y) - 0.8))
    on = ring < 0.22  # on the tori at rest, away from their outlines (tube radius 0.3)
    on_moved = np.roll(on, shift, axis=1)
    residual = {}
    for method in ("lapped", "box"):
        rest, moved = darkness(r[f"{method} 0.0"]), darkness(r[f"{method} 0.3"])
        carried = np.roll(rest, shift, axis=1)
        both = on_moved & (np.arange(RES) >= shift)[None, :]
        residual[method] = float(np.abs(moved - carried)[both].mean())
    print("residual against the first frame carried along:", residual)
    # Made on the mirrored base mesh at rest, the strokes ride on the bent mesh; the box projection reads
    # the moved positions, so its strokes swim (the control).
    assert residual["lapped"] <= 0.02
    assert residual["box"] > 0.1
    assert "box projection" not in run.stdout.split("-- lapped 0.0")[1].split("-- box 0.0")[0]
    _both, left, samples = _radial_error(darkness(r["lapped 0.0"]), RES, centres=(-1.35, 1.05))
    assert samples > 1000 and _both <= 30.0 and left <= 30.0  # around the tubes, the Mirror's copy too
