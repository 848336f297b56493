"""The scene's view transform as the node group samples it: scene-linear grey -> display value.

The measuring is ``render.color_management`` (Blender's own colour management on a grey ramp, cached per
view setting); here it is resampled for curve nodes, whose tables are uniform in their input: the group
feeds them x = (Y / y_max) ** (1 / POWER), fine steps where the display curve is steep (the darks), and
y_max is the smallest scene-linear grey that shows as white (where paper sits).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ..render import color_management

POWER = 3.0
SAMPLES = 256


@dataclass(frozen=True)
class ViewCurve:
    """Display value of scene-linear grey Y = y_max * x ** POWER at x = xs (uniform in [0, 1])."""

    xs: np.ndarray
    display: np.ndarray
    y_max: float
    key: tuple  # the view settings measured
    # The colour lookup of the display luma (color_management.luma_correction), where the view mixes
    # channels (AgX); None: the grey curve per channel is the luma.
    luma_lut: np.ndarray | None = None


def settings_key(scene: Any) -> tuple:
    return color_management.view_key(scene)


def measure(scene: Any) -> ViewCurve:
    curve = color_management.curve_for(scene)
    y_max = max(float(curve.white()), 1e-3)
    xs = np.linspace(0.0, 1.0, SAMPLES)
    display = np.maximum.accumulate(curve.forward(y_max * xs**POWER))
    return ViewCurve(xs, display, y_max, settings_key(scene), color_management.luma_correction(scene))
