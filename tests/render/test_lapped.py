"""Unwrap for Hatching's lapped patches on real headless renders: strokes along the form of a torus (the
angle between the strokes' local direction and the nearer principal curvature direction, computed from
the torus itself and projected to the screen) and orientation disorder on the torus and Suzanne, against
the Smart UV Project method; tone kept where patches overlap; bad input refused with nothing changed.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from helpers.blender import run_bpy
from helpers.form import (
    RIGGED_TUBE,
    TORUS_VIEW,
    angle_error,
    disorder_map,
    grid,
    hatched,
    interior,
    stroke_angles,
    tube_file,
    tube_inside,
)
from helpers.render_scene import SCENE_PRELUDE, darkness, tam_file
from helpers.snippets import snippet

pytestmark = pytest.mark.blender

RES = 480
STEP = 4  # px between the grid pixels measured

FORM = SCENE_PRELUDE + snippet("lapped/form_head") + TORUS_VIEW + snippet("lapped/form")


def test_lapped_strokes_follow_the_form(tmp_path, tmp_path_factory, blender_user_dirs):
    tam = tam_file(tmp_path_factory)
    r = run_bpy(FORM, args=[str(tam), str(tmp_path), str(RES), str(STEP)], user_dirs=blender_user_dirs).result
    unwraps = ("torus lapped", "torus smart", "monkey lapped", "monkey form only", "monkey smart")
    for key in (f"{name} unwrap" for name in unwraps):
        assert r[key] == ["FINISHED"]
    assert r["torus lapped attributes after smart"] == []  # the Smart UV method replaces the patches

    directions = np.array(r["directions"])
    inside = {
        "torus": interior(np.isfinite(directions[0])),
        "monkey": interior(np.isfinite(np.array(r["monkey hits"]))),
    }
    figures = {}
    for name in (
        "torus lapped",
        "torus smart",
        "torus box",
        "monkey lapped",
        "monkey form only",
        "monkey smart",
    ):
        d = darkness(r[name])
        shape = name.split()[0]
        mask = inside[shape] & grid(hatched(d), STEP, inside[shape].shape)
        figures[name] = {
            "disorder": float(grid(disorder_map(d), STEP, mask.shape)[mask].mean()),
            "samples": int(mask.sum()),
        }
        if shape == "torus":
            figures[name]["median angle"] = float(np.median(angle_error(d, directions, mask, STEP)))
    for name, f in figures.items():
        print(name, {k: round(v, 3) for k, v in f.items()})
    assert figures["torus lapped"]["samples"] > 1500 and figures["monkey lapped"]["samples"] > 1500
    # Along the form: the strokes within 15 degrees of a principal direction (median), where the Smart UV
    # map's islands and the box projection turn them every way (measured 6.9 against 26.3 and 25.2).
    assert figures["torus lapped"]["median angle"] <= 15.0
    assert figures["torus smart"]["median angle"] > 20.0 and figures["torus box"]["median angle"] > 20.0
    # Orientation disorder: 0.03 or less on the torus and below both others (measured 0.026, Smart UV
    # 0.075, box 0.042). On Suzanne the default guide, rings about the object's Z where the head is round,
    # against the curvature alone (control) and Smart UV: 0.166 against 0.21 and 0.266.
    assert figures["torus lapped"]["disorder"] <= 0.03
    assert figures["torus lapped"]["disorder"] < min(
        figures["torus smart"]["disorder"], figures["torus box"]["disorder"]
    )
    assert figures["monkey lapped"]["disorder"] < figures["monkey form only"]["disorder"] - 0.02
    assert figures["monkey form only"]["disorder"] < figures["monkey smart"]["disorder"]


TONE = SCENE_PRELUDE + snippet("lapped/tone")


@pytest.mark.parametrize("scheme", ["VOLUME", "THRESHOLD", "BLEND6"])
def test_lapped_overlap_keeps_tone(scheme, tmp_path, tmp_path_factory, blender_user_dirs):
    res = 384
    tam = tam_file(tmp_path_factory)
    args = [str(tam), str(tmp_path), str(res), scheme]
    r = run_bpy(TONE, args=args, user_dirs=blender_user_dirs).result
    assert r["unwrap"] == ["FINISHED"]
    cells = np.array(r["cells"])
    # Pixel -> cell (nearest centre on the 48 x 48 grid); overlap: a cell where at every corner no slot
    # holds more than 0.8 of the weight.
    x = (np.arange(res) + 0.5) / res * 2.0 - 1.0
    col = np.clip(((x + 1.0) / 2.0 * 48).astype(int), 0, 47)
    index = np.full((48, 48), -1)
    cx = np.clip(((cells[:, 0] + 1.0) / 2.0 * 48).astype(int), 0, 47)
    cy = np.clip(((cells[:, 1] + 1.0) / 2.0 * 48).astype(int), 0, 47)
    index[cy, cx] = np.arange(len(cells))
    cell_of = index[col[::-1][:, None], col[None, :]]  # image rows run down, y up
    overlap = cells[cell_of, 2] < 0.8
    print("overlap share of the plane:", round(float(overlap.mean()), 3))
    assert 0.1 < overlap.mean() < 0.9
    for target in (0.3, 0.6):
        box, lapped = darkness(r[f"box {target}"]), darkness(r[f"lapped {target}"])
        figures = {
            "box": box.mean(),
            "lapped": lapped.mean(),
            "lapped overlap": lapped[overlap].mean(),
            "lapped single": lapped[~overlap].mean(),
        }
        print(target, {k: round(float(v), 4) for k, v in figures.items()})
        # The box projection on a plane is one projection: the TAM's own tone, the reference.
        for key in ("lapped", "lapped overlap", "lapped single"):
            assert abs(figures[key] - figures["box"]) <= 0.02, key


BAD_INPUT = SCENE_PRELUDE + snippet("lapped/bad_input")


def test_lapped_bad_input(tmp_path, blender_user_dirs):
    from helpers import meshes

    p, t, _ = meshes.untidy_mesh()
    mesh_file = tmp_path / "untidy.json"
    mesh_file.write_text(json.dumps({"positions": p.tolist(), "triangles": t.tolist()}))
    run = run_bpy(BAD_INPUT, args=[str(tmp_path), str(mesh_file)], user_dirs=blender_user_dirs)
    r = run.result
    print({k: v for k, v in r.items() if "seconds" in k or k in ("nan", "big", "linked")})

    assert r["messy"] == ["FINISHED"] and r["messy finite"]
    lo, hi = r["messy weight sums"]
    assert abs(lo - 1.0) < 1e-5 and abs(hi - 1.0) < 1e-5
    assert r["messy uv kept"] and r["messy uv layers"] == ["UVMap"]  # no map added either
    reports = run.stdout.split("-- cylinder")
    assert "wider than a patch" not in reports[0]  # the messy torus: no face wider than a patch
    assert r["cylinder"] == ["FINISHED"] and "2 faces are wider than a patch" in reports[1]

    assert "'nan'" in r["nan"] and "NaN" in r["nan"] and "nothing was changed" in r["nan"]
    assert r["nan unchanged"]
    assert f"at most {r['limit']}" in r["big"] and "Smart UV" in r["big"] and r["big unchanged"]
    assert r["big seconds"] < 5.0
    assert "linked mesh" in r["linked"] and r["linked unchanged"]


ARMATURE = SCENE_PRELUDE + RIGGED_TUBE + snippet("lapped/armature")


def test_lapped_strokes_stick_to_a_deforming_mesh(tmp_path, tmp_path_factory, blender_user_dirs):
    res, shift = 320, 30
    tam = tam_file(tmp_path_factory)
    args = [str(tam), str(tmp_path), str(res), str(tube_file(tmp_path))]
    r = run_bpy(ARMATURE, args=args, user_dirs=blender_user_dirs).result
    assert r["unwrap"] == ["FINISHED"]
    mask = tube_inside(res)  # pixels inside the tube in both frames, 4 px from its outline
    residual = {}
    for method in ("BOX", "LAPPED"):
        rest = darkness(r[f"{method} rest"])
        carried = np.roll(rest, shift, axis=1)  # the first frame carried along by the motion
        for motion in ("bone", "shape key", "lattice", "located"):
            residual[f"{method} {motion}"] = float(
                np.abs(darkness(r[f"{method} {motion}"]) - carried)[mask].mean()
            )
    print({k: round(v, 4) for k, v in residual.items()})
    assert residual["BOX located"] < 0.01  # the measure: an exact shift where nothing swims
    for motion in ("bone", "shape key", "lattice"):
        # The box projection reads the deformed positions: strokes swim; the lapped patches are carried.
        assert residual[f"BOX {motion}"] > 0.1, motion
        assert residual[f"LAPPED {motion}"] <= 0.02, motion
    assert residual["LAPPED located"] <= 0.02


GUIDES = SCENE_PRELUDE + snippet("lapped/guides")


def test_a_painted_guide_turns_the_strokes(tmp_path, tmp_path_factory, blender_user_dirs):
    res = 240
    tam = tam_file(tmp_path_factory)
    run = run_bpy(GUIDES, args=[str(tam), str(tmp_path), str(res)], user_dirs=blender_user_dirs)
    r = run.result
    # The object's default guide is the one the core's callers assume (stroke_guide.DEFAULT_GUIDE).
    assert r["defaults"] == ["AROUND_Z", 2.0, ["AROUND_Z", 2.0, ""]]
    yy, xx = np.mgrid[:res, :res]
    front = np.hypot(xx - res / 2, yy - res / 2) < 0.3 * res  # the sphere's radius is 0.42 res

    def across_share(name):
        """Share of the front's hatched pixels whose strokes run within 30 degrees of horizontal."""
        d = darkness(r[name])
        a = stroke_angles(d) % 180.0
        mask = front & hatched(d)
        return float((np.minimum(a, 180.0 - a)[mask] < 30.0).mean())

    shares = {name: across_share(name) for name in ("across", "upward", "missing", "operator upward png")}
    print(shares)
    # A vector attribute along X: strokes across the view; a colour painted blue (up): strokes upright.
    assert shares["across"] > 0.6 and shares["upward"] < 0.25
    assert shares["operator upward png"] < 0.25  # Unwrap for Hatching reads it as render does
    # A missing attribute: a note, and the curvature alone (none on a sphere: the +Z fallback, upright).
    assert "no attribute 'missing'" in run.stdout.split("-- missing")[1]
    assert "no attribute 'missing'" in r["operator"] and "nothing was changed" in r["operator"]
    assert r["unchanged"] and r["operator upward"] == ["FINISHED"]
