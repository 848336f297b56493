"""A view transform as a measured curve: scene-linear grey -> display value, and its inverse.

Blender's colour management (view transform, look, exposure, gamma, curves, display) is measured once per
view setting on a ramp of neutral greys (``sample_points``); this module holds the maths on the measured
values: interpolation in log2 of the input, a monotone inverse (display -> the smallest scene-linear value
that shows it), and an invertibility verdict.  The renderer uses the forward curve for tone (what EEVEE
would show) and the inverse to write paper and ink so that the saved image holds them exactly.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

# Sample positions: 0, then log-spaced from 2^LOG2_MIN to 2^LOG2_MAX (AgX reaches white near 16, and
# exposure -4 needs 16 times that).
LOG2_MIN = -14.0
LOG2_MAX = 10.0
SAMPLES = 2048

# Display luma weights (Rec. 709) on display values: the grey a pen-and-ink copy of a colour image shows.
LUMA = np.array([0.2126, 0.7152, 0.0722])


# The colour lookup of the display luma (render/color_management.luma_correction): LUT_N log-spaced
# samples per channel from 2^LUT_LOG2[0] to 2^LUT_LOG2[1].
LUT_N = 17
LUT_LOG2 = (-10.0, 6.0)


def lut_points() -> np.ndarray:
    return np.exp2(np.linspace(LUT_LOG2[0], LUT_LOG2[1], LUT_N))


def sample_points(n: int = SAMPLES) -> np.ndarray:
    """Scene-linear inputs of a measurement: 0 followed by n - 1 log-spaced values."""
    if n < 3:
        raise ValueError("a display curve needs at least 3 samples")
    return np.concatenate([[0.0], np.exp2(np.linspace(LOG2_MIN, LOG2_MAX, n - 1))])


def srgb_encode(x: np.ndarray | float) -> np.ndarray:
    """The 'Standard' view transform (sRGB display): scene-linear -> display, clipped to [0, 1]."""
    c = np.clip(np.asarray(x, dtype=np.float64), 0.0, 1.0)
    return np.where(c <= 0.0031308, c * 12.92, 1.055 * np.power(c, 1.0 / 2.4) - 0.055)


@dataclass
class DisplayCurve:
    """Measured display values ``y`` (in [0, 1]) of the neutral scene-linear inputs ``x`` (from
    ``sample_points``).  ``invertible`` is False where the measured curve falls anywhere by more than
    ``tolerance`` (False Color and the like) or does not span black to white.
    """

    x: np.ndarray
    y: np.ndarray
    tolerance: float = 2.0 / 255.0
    reason: str = field(default="", init=False)
    _half: np.ndarray | None = field(default=None, init=False, repr=False)

    def __post_init__(self) -> None:
        self.x = np.asarray(self.x, dtype=np.float64).ravel()
        self.y = np.asarray(self.y, dtype=np.float64).ravel()
        if self.x.shape != self.y.shape or len(self.x) < 3:
            raise ValueError("a display curve needs matching x and y of at least 3 samples")
        if not np.all(np.diff(self.x) > 0) or self.x[0] != 0.0:
            raise ValueError("display curve inputs must start at 0 and increase")
        if not np.all(np.isfinite(self.y)):
            raise ValueError("display curve values must be finite")
        self.y = np.clip(self.y, 0.0, 1.0)
        drop = float(np.max(np.maximum.accumulate(self.y) - self.y))
        if drop > self.tolerance:
            self.reason = f"falls by {drop:.3f} along the grey ramp"
        elif self.y[0] > 0.5 / 255.0:
            self.reason = f"black shows as {self.y[0] * 255:.1f}/255"
        elif self.y[-1] < 254.5 / 255.0:
            self.reason = f"white reaches only {self.y[-1] * 255:.1f}/255"
        # The monotone envelope, for the inverse: measurement noise never makes it run backwards.
        self._mono = np.maximum.accumulate(self.y)
        self._log_x = np.log2(np.maximum(self.x, 2.0**LOG2_MIN))

    @property
    def invertible(self) -> bool:
        return not self.reason

    def forward(self, x: np.ndarray | float) -> np.ndarray:
        """Display value of scene-linear grey x (linear between 0 and the first log sample, log2 above)."""
        x = np.asarray(x, dtype=np.float64)
        lx = np.log2(np.maximum(x, 2.0**LOG2_MIN))
        out = np.interp(lx, self._log_x[1:], self.y[1:])
        low = x < self.x[1]
        if np.any(low):
            t = np.clip(x / self.x[1], 0.0, 1.0)
            out = np.where(low, self.y[0] + (self.y[1] - self.y[0]) * t, out)
        return out

    def inverse(self, y: np.ndarray | float) -> np.ndarray:
        """The smallest scene-linear grey whose display value is y (clamped to what the curve reaches)."""
        y = np.asarray(y, dtype=np.float64)
        mono = self._mono
        # Keep the first sample of every run of equal values: the inverse of a flat stretch is its start.
        keep = np.concatenate([[True], np.diff(mono) > 0])
        ys, xs = mono[keep], self.x[keep]
        if len(ys) < 2:
            return np.full(y.shape, xs[0])
        lx = np.log2(np.maximum(xs, 2.0**LOG2_MIN))
        out = np.exp2(np.interp(y, ys[1:], lx[1:]))
        # Below the first log sample: linear back to x = 0.
        low = y < ys[1]
        if np.any(low):
            t = np.clip((y - ys[0]) / max(ys[1] - ys[0], 1e-12), 0.0, 1.0)
            out = np.where(low, xs[1] * t, out)
        return np.where(y <= ys[0], 0.0, out)

    def white(self) -> float:
        """The scene-linear grey that shows as full white (the top of the curve when it never gets there)."""
        return float(self.inverse(1.0))

    def half_table(self) -> np.ndarray:
        """(65536,) float32: the inverse at every float16 bit pattern (display values read back from a
        half-float framebuffer are exactly float16, so a table lookup is exact).  Computed once.
        """
        if self._half is None:
            h = np.arange(65536, dtype=np.uint32).astype(np.uint16).view(np.float16).astype(np.float64)
            h = np.nan_to_num(h, nan=0.0, posinf=1.0, neginf=0.0)
            self._half = self.inverse(np.clip(h, 0.0, 1.0)).astype(np.float32)
        return self._half

    def log_table(self, n: int) -> np.ndarray:
        """(n,) forward values at n points evenly spaced in log2 x over [LOG2_MIN, LOG2_MAX] (for the GPU)."""
        return self.forward(np.exp2(np.linspace(LOG2_MIN, LOG2_MAX, n)))

    def inverse_table(self, n: int) -> np.ndarray:
        """(n,) inverse values at n display values evenly spaced over [0, 1] (for the GPU)."""
        return self.inverse(np.linspace(0.0, 1.0, n))


def standard_curve(n: int = SAMPLES) -> DisplayCurve:
    """The 'Standard' view (sRGB display, exposure 0, gamma 1) computed rather than measured."""
    x = sample_points(n)
    return DisplayCurve(x, srgb_encode(x))


def display_luma(rgb: np.ndarray) -> np.ndarray:
    """Luma of display RGB (last axis), Rec. 709 weights: the grey of a colour image's pixel."""
    return np.asarray(rgb, dtype=np.float64)[..., :3] @ LUMA
