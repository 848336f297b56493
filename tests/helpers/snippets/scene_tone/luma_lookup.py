"""Blender snippet of tests/render/test_scene_tone.py (LUMA_LOOKUP)."""

from typing import TYPE_CHECKING

import numpy as np

import tam_hatching
from tam_hatching.core import display_curve
from tam_hatching.render import color_management

if TYPE_CHECKING:
    from ..child import bpy, emit


tam_hatching.register()
scene = bpy.context.scene
rows: dict[str, dict[str, float] | None] = {}
for view in ("Standard", "Filmic", "AgX"):
    scene.view_settings.view_transform = view
    lut = color_management.luma_correction(scene)
    if lut is None:
        rows[view] = None
        continue
    n = display_curve.LUT_N
    p = display_curve.lut_points()
    i = int(np.argmin(np.abs(p - 4.0)))  # bright: scene-linear 4
    j = 0  # the darkest sample, 2^-10
    rows[view] = {
        "greys": float(np.abs(lut[np.arange(n), np.arange(n), np.arange(n)]).max()),
        "red": float(lut[j, j, i]),
        "green": float(lut[j, i, j]),
    }
emit(rows)
