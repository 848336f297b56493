"""EEVEE averages a pixel's render samples in scene-linear light: under AgX, where white paper is
scene-linear 16.6, a pixel partly paper averages to nearly white, so the hatching group's strokes fade at
many samples (measured on a factory-like scene: a 12 m plane under a sphere, sun 4).  Hatch Materials
warns when the scene renders that way; at one sample the group keeps EEVEE's tone.
"""

from __future__ import annotations

import numpy as np
import pytest

from helpers.blender import run_bpy
from helpers.render_scene import read_png
from helpers.snippets import snippet

pytestmark = pytest.mark.blender

SCENE = snippet("eevee_samples/scene")


def _mean_luminance(path: str, mask: np.ndarray) -> float:
    a = read_png(path).astype(np.float64) / 255.0
    return float((a[..., :3] @ np.array([0.2126, 0.7152, 0.0722]))[mask].mean())


@pytest.mark.slow
def test_many_samples_under_agx_fade_the_strokes_and_the_operator_says_so(tmp_path, blender_user_dirs):
    run = run_bpy(SCENE, args=[str(tmp_path)], user_dirs=blender_user_dirs)
    r = run.result
    assert r["hatch"] == ["FINISHED"]
    mask = read_png(r["plain 8"])[..., 3] == 255
    assert mask.mean() > 0.5
    plain8, plain1 = _mean_luminance(r["plain 8"], mask), _mean_luminance(r["plain 1"], mask)
    hatched8, hatched1 = _mean_luminance(r["hatched 8"], mask), _mean_luminance(r["hatched 1"], mask)
    print(f"EEVEE {plain8:.3f} (8 samples) {plain1:.3f} (1); hatched {hatched8:.3f} (8) {hatched1:.3f} (1)")
    # One sample: the group's tone is EEVEE's (no scene-linear averaging of paper and ink).
    assert abs(hatched1 - plain1) <= 0.03
    # Eight: paper at 16.6 outweighs the ink it is averaged with; the unhatched frame barely changes.
    assert abs(plain8 - plain1) <= 0.01
    assert hatched8 - plain8 >= 0.06
    assert r["note AgX 8"] and "8 render samples" in r["note AgX 8"]
    assert r["note AgX 1"] is None and r["note Standard 8"] is None
