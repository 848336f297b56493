"""Colour paths through the colour cube, parameterized by tone (Webb et al. 2002, Section 3.3)."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np


def _one(c: Any) -> list[float]:
    if isinstance(c, str):
        h = c.strip().lstrip("#")
        if len(h) != 6 or any(ch not in "0123456789abcdefABCDEF" for ch in h):
            raise ValueError(f"colour {c!r} is not #rrggbb")
        return [int(h[i : i + 2], 16) / 255.0 for i in (0, 2, 4)]
    rgb = [float(v) for v in c]
    if len(rgb) != 3 or not all(np.isfinite(rgb)) or min(rgb) < 0 or max(rgb) > 1:
        raise ValueError(f"colour {c!r} must be three numbers in [0, 1]")
    return rgb


def parse_palette(palette: Sequence[Any] | str | None) -> np.ndarray | None:
    """(K, 3) colours from '#rrggbb' strings (or one comma-separated string) or RGB triples; None = grey."""
    if palette is None:
        return None
    if isinstance(palette, str):
        palette = [p for p in palette.split(",") if p.strip()]
    if len(palette) == 0:
        raise ValueError("a palette needs at least one colour")
    return np.array([_one(c) for c in palette], np.float64)


def palette_color(palette: np.ndarray, tone: float) -> np.ndarray:
    """Ink colour for strokes of a tone: the palette's colours spread evenly over tones 0..1, interpolated."""
    if len(palette) == 1:
        return palette[0].copy()
    pos = np.linspace(0.0, 1.0, len(palette))
    return np.array([np.interp(tone, pos, palette[:, c]) for c in range(3)])
