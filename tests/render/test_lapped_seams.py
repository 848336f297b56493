"""Seams of Unwrap for Hatching's lapped patches in the engine, on real headless renders of a torus and
Suzanne seen close: along the borders where the dominant patch changes (found per face from the mesh's
attributes and ray-cast to the pixels), the tone (darkness blurred over a few px), the strokes' direction
(structure tensor) and the share of stroke ends change within a stated factor of what they do inside
patches, and the mean tone there is the hard switch's.  The control writes the patches back with a hard
switch (weight 1 on each face's dominant slot, 0 elsewhere), which cuts every stroke crossing a border on
one line.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from helpers import form
from helpers.blender import run_bpy
from helpers.render_scene import SCENE_PRELUDE, blur, darkness, tam_file
from helpers.snippets import snippet

pytestmark = pytest.mark.blender

RES = 384
STEP = 2  # px between the grid pixels whose patch is found
# Close views (camera target, orthographic scale), where a patch border's blend spans some pixels.
VIEWS = {"torus": ((0.0, -1.0, 0.0), 1.2), "monkey": ((0.0, 0.0, 0.0), 1.6)}

SEAMS = SCENE_PRELUDE + snippet("lapped_seams/seams")


def _near(labels: np.ndarray, radius: int) -> tuple[np.ndarray, np.ndarray]:
    """Grid pixels on the surface with another patch within `radius` cells (the border band), and those
    with none within it.
    """
    on = labels >= 0
    other = np.zeros_like(on)
    for dy in range(-radius, radius + 1):
        for dx in range(-radius, radius + 1):
            if dy * dy + dx * dx > radius * radius:
                continue
            moved = np.roll(np.roll(labels, dy, axis=0), dx, axis=1)
            other |= (moved >= 0) & (moved != labels)
    return on & other, on & ~other


def change_maps(d: np.ndarray, sigma: float = 2.5, offset: int = 3) -> tuple[np.ndarray, np.ndarray]:
    """Per pixel: how much the tone (darkness blurred by sigma px) and the strokes' direction (structure
    tensor, degrees) change over `offset` px, the mean over the four neighbours that far along x and y.
    """
    tone = blur(d, sigma)
    z = np.exp(2j * np.radians(form.stroke_angles(d)))
    dt = np.zeros_like(d)
    da = np.zeros_like(d)
    for axis in (0, 1):
        for s in (-offset, offset):
            dt += np.abs(np.roll(tone, s, axis=axis) - tone) / 4
            da += np.degrees(0.5 * np.abs(np.angle(np.roll(z, s, axis=axis) * np.conj(z)))) / 4
    return dt, da


@pytest.mark.slow
def test_lapped_patch_borders_show_no_seam(tmp_path, tmp_path_factory, blender_user_dirs):
    tam = tam_file(tmp_path_factory)
    args = [str(tam), str(tmp_path), str(RES), str(STEP), json.dumps(VIEWS)]
    r = run_bpy(SEAMS, args=args, user_dirs=blender_user_dirs).result
    ratios = {}
    for shape in ("torus", "monkey"):
        assert r[f"{shape} unwrap"] == ["FINISHED"]
        labels = np.array(r[f"{shape} patches"])
        inside = form.interior(labels >= 0, cells=4)
        inside[:6] = inside[-6:] = inside[:, :6] = inside[:, -6:] = False  # the shifts wrap at the frame
        # Border: grid pixels with another patch within 2 px (a hard switch cuts strokes right there),
        # interior: none within 12 px.
        border = _near(labels, 1)[0]
        interior = _near(labels, 6)[1]
        hard_tone = blur(darkness(r[f"{shape} hard"]), 2.5)
        for variant in ("blend", "hard"):
            d = darkness(r[f"{shape} {variant}"])
            hatch = form.grid(form.hatched(d), STEP, labels.shape) & inside
            b, i = border & hatch, interior & hatch
            assert b.sum() > 500 and i.sum() > 2000, (shape, b.sum(), i.sum())
            dt, da = (form.grid(m, STEP, labels.shape) for m in change_maps(d))
            along, across = (form.grid(m, STEP, labels.shape) for m in form.stroke_end_maps(d))
            ratios[f"{shape} {variant}"] = {
                "tone": dt[b].mean() / dt[i].mean(),
                "direction": da[b].mean() / da[i].mean(),
                "stroke ends": (along[b].mean() / across[b].mean()) / (along[i].mean() / across[i].mean()),
                # Mean tone on the border against the hard switch's, which draws every pixel with one slot
                # at its own tone (a blend that darkened or lightened its band would show here).
                "tone offset": form.grid(blur(d, 2.5) - hard_tone, STEP, labels.shape)[b].mean(),
            }
    for name, f in ratios.items():
        print(name, "border / interior:", {k: round(float(v), 3) for k, v in f.items()})
    for shape in ("torus", "monkey"):
        f = ratios[f"{shape} blend"]
        # The tone changes across borders about as much as inside patches (measured 1.08 on the torus,
        # 1.27 on Suzanne); the direction a little more (1.12; Suzanne 1.27). A hard switch gives about the
        # same (0.94 and 1.23; 1.51 and 1.22): these bound the blend, the stroke ends below tell it from a
        # cut.
        assert f["tone"] <= 1.5, shape
        assert f["direction"] <= 2.0, shape
        # The band keeps the tone: its mean within 0.02 of the hard switch's (measured 0.008 and 0.005;
        # the engine broken to draw each slot at the whole tone, multiplied: 0.167 and 0.130).
        assert abs(f["tone offset"]) <= 0.02, shape
    # Stroke ends: on the torus borders hold 1.30 x the interior's share (the blend band is a few px wide
    # at this scale), where the hard switch ends every crossing stroke on the border (1.93). On Suzanne,
    # whose strokes turn with the form everywhere, neither stands out (1.20, hard 1.20).
    assert ratios["torus blend"]["stroke ends"] <= 1.6
    assert ratios["torus hard"]["stroke ends"] > 1.6  # the control: the measure sees a seam
    assert ratios["monkey blend"]["stroke ends"] <= 1.3
