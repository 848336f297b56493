"""The EEVEE node group on Unwrap for Hatching's lapped patches, on real headless EEVEE renders: on a
torus, strokes follow the form as the engine's do (the median angle between the strokes' structure-tensor
direction and the nearer principal curvature direction), where the same group without the patch path
(its Attribute nodes pointed at a name the mesh lacks: the Generated coordinates it drew before) does not;
the tone stays within the group's bound against plain EEVEE.
"""

from __future__ import annotations

import numpy as np
import pytest

from helpers import form
from helpers.blender import run_bpy
from helpers.render_scene import SCENE_PRELUDE, blur, darkness, read_png, tam_file
from helpers.snippets import snippet

pytestmark = pytest.mark.blender

RES = 384
STEP = 4  # px between the grid pixels measured

TORUS = SCENE_PRELUDE + snippet("eevee_lapped/torus_head") + form.TORUS_VIEW + snippet("eevee_lapped/torus")


def tone_error(path: str, reference: str, mask: np.ndarray) -> float:
    """Mean |blurred darkness difference| over the mask (test_eevee.py's measure: the blur normalised by
    the blurred mask).
    """
    sigma = 0.015 * mask.shape[1]
    m = mask.astype(np.float64)
    norm = np.maximum(blur(m, sigma), 1e-6)
    a = blur(darkness(path) * m, sigma) / norm
    b = blur(darkness(reference) * m, sigma) / norm
    return float(np.abs(a - b)[mask].mean())


def stroke_correlation(path: str, reference: str, mask: np.ndarray, shift: int = 0) -> float:
    """Correlation over the mask of two renders' strokes (darkness less its blur of 2 px), the reference's
    moved `shift` px to the right (test_eevee.py's measure).
    """
    a, b = darkness(path), np.roll(darkness(reference), shift, axis=1)
    a, b = a - blur(a, 2.0), b - blur(b, 2.0)
    a, b = a[mask] - a[mask].mean(), b[mask] - b[mask].mean()
    return float((a * b).sum() / np.sqrt((a * a).sum() * (b * b).sum()))


@pytest.mark.slow
def test_eevee_group_follows_lapped_patches(tmp_path, tmp_path_factory, blender_user_dirs):
    tam = tam_file(tmp_path_factory)
    args = [str(tam), str(tmp_path), str(RES), str(STEP)]
    r = run_bpy(TORUS, args=args, user_dirs=blender_user_dirs).result
    assert r["unwrap"] == ["FINISHED"]
    directions = np.array(r["directions"])
    inside = form.interior(np.isfinite(directions[0]))
    figures = {}
    for name in ("engine", "lapped", "no patches"):
        d = darkness(r[name])
        mask = inside & form.grid(form.hatched(d), STEP, inside.shape)
        figures[name] = {
            "median angle": float(np.median(form.angle_error(d, directions, mask, STEP))),
            "samples": int(mask.sum()),
        }
    surface = read_png(r["plain"])[..., 3] == 255
    for name in ("lapped", "no patches"):
        figures[name]["tone vs plain"] = tone_error(r[name], r["plain"], surface)
        figures[name]["tone vs engine"] = tone_error(r[name], r["engine"], surface)
    for name, f in figures.items():
        print(name, {k: round(v, 3) for k, v in f.items()})
    print("EEVEE render with the patches:", round(r["lapped seconds"], 2), "s")
    correlation = {
        (name, shift): stroke_correlation(r[name], r["engine"], surface, shift)
        for name in ("lapped", "no patches")
        for shift in (0, 3)
    }
    print(
        "stroke correlation with the engine's (render, moved px):",
        {k: round(v, 3) for k, v in correlation.items()},
    )
    assert min(f["samples"] for f in figures.values()) > 800
    # Along the form as the engine's strokes (measured 8.1 degrees, the engine 7.1), where the Generated
    # coordinates the group drew before turn them every way on the torus (24.0).
    assert figures["lapped"]["median angle"] <= 12.0
    assert abs(figures["lapped"]["median angle"] - figures["engine"]["median angle"]) <= 4.0
    assert figures["no patches"]["median angle"] > 20.0
    # The same strokes in the same places as the engine's (0.707; moved 3 px -0.079; without the patch
    # path 0.013).
    assert correlation[("lapped", 0)] >= 0.5 and correlation[("lapped", 3)] <= 0.2
    assert correlation[("no patches", 0)] <= 0.2
    # Tone: within the group's bounds (test_eevee.py) against plain EEVEE, 0.04 (measured 0.026 with the
    # patches and without), and against the engine, 0.03 (0.015; without the patch path 0.036).
    assert figures["lapped"]["tone vs plain"] <= 0.04
    assert figures["lapped"]["tone vs engine"] <= 0.03


MADE_ON_RENDER = (
    SCENE_PRELUDE
    + snippet("eevee_lapped/torus_head")
    + form.TORUS_VIEW
    + snippet("eevee_lapped/made_on_render")
)


@pytest.mark.slow
def test_hatch_materials_writes_the_patches_made_on_render(tmp_path, tmp_path_factory, blender_user_dirs):
    tam = tam_file(tmp_path_factory)
    args = [str(tam), str(tmp_path), str(RES), str(STEP)]
    env = {"TAM_HATCHING_CACHE": str(tmp_path / "cache")}
    run = run_bpy(MADE_ON_RENDER, args=args, user_dirs=blender_user_dirs, env=env)
    r = run.result
    directions = np.array(r["directions"])
    inside = form.interior(np.isfinite(directions[0]))
    angles = {}
    for name in ("engine", "written", "setting off"):
        d = darkness(r[name])
        mask = inside & form.grid(form.hatched(d), STEP, inside.shape)
        angles[name] = float(np.median(form.angle_error(d, directions, mask, STEP)))
    surface = read_png(r["engine"])[..., 3] == 255
    correlation = {
        name: stroke_correlation(r[name], r["engine"], surface) for name in ("written", "setting off")
    }
    print({k: round(v, 2) for k, v in angles.items()}, {k: round(v, 3) for k, v in correlation.items()})
    print(r["written reports"])
    # Written as F12 draws them (taken from the patches the render made: made once in the process).
    assert r["written lapped"] and r["written uv maps"] == 0
    assert run.stdout.count("lapped patches for 'Torus' on render") == 1
    assert any("wrote the lapped patches F12 draws to Torus" in m for m in r["written reports"])
    # EEVEE's strokes follow the form as the engine's, the same strokes (test above: 8.1 against 7.1
    # degrees, correlation 0.71); the control, nothing written, draws Generated coordinates (24.0).
    assert angles["written"] <= 12.0 and abs(angles["written"] - angles["engine"]) <= 4.0
    assert correlation["written"] >= 0.5
    assert not r["setting off lapped"] and angles["setting off"] > 20.0 and correlation["setting off"] <= 0.2
    assert not any("wrote the lapped patches" in m for m in r["setting off reports"])
    # Remove Hatching takes them away: the mesh as it was, byte for byte; undo steps back and forth.
    assert r["removed"] and r["undo remove"] and r["undo hatch"]
