"""Strokes: polylines in tile coordinates with per-point width and opacity.

Coordinates are in tile units (u, v), the tile being the unit square with v up; a TAM image of size s maps
(u, v) to pixel column u * s and row (1 - v) * s, so row 0 is the top (as in a PNG). Width is in texels and
stays the same at every resolution level, which is what keeps on-screen stroke size constant; length, being
in tile units, scales with the level.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np


@dataclass(frozen=True)
class Stroke:
    points: np.ndarray  # (n, 2) float64, tile units
    widths: np.ndarray  # (n,) texels
    opacity: np.ndarray  # (n,) in [0, 1]
    color: np.ndarray = field(default_factory=lambda: np.zeros(3))  # ink RGB in [0, 1]
    order: int = 0

    def __post_init__(self) -> None:
        pts = np.asarray(self.points, dtype=np.float64).reshape(-1, 2)
        n = len(pts)
        widths = np.broadcast_to(np.asarray(self.widths, dtype=np.float64), (n,)).copy()
        opacity = np.broadcast_to(np.asarray(self.opacity, dtype=np.float64), (n,)).copy()
        color = np.broadcast_to(np.asarray(self.color, dtype=np.float64), (3,)).copy()
        object.__setattr__(self, "points", pts)
        object.__setattr__(self, "widths", widths)
        object.__setattr__(self, "opacity", opacity)
        object.__setattr__(self, "color", color)
        validate(self)

    @classmethod
    def unchecked(
        cls, points: np.ndarray, widths: np.ndarray, opacity: np.ndarray, color: np.ndarray, order: int
    ) -> Stroke:
        """A stroke from float64 arrays of the right shapes whose values are known to be valid (the
        generator's own candidates), without the constructor's copies and checks: those cost more than
        drawing a short stroke.
        """
        stroke = object.__new__(cls)
        for name, value in (
            ("points", points),
            ("widths", widths),
            ("opacity", opacity),
            ("color", color),
            ("order", order),
        ):
            object.__setattr__(stroke, name, value)
        return stroke

    @property
    def length(self) -> float:
        return float(np.linalg.norm(np.diff(self.points, axis=0), axis=1).sum())


def validate(stroke: Stroke) -> None:
    """Raise ValueError for a stroke that cannot be drawn."""
    if len(stroke.points) == 0:
        raise ValueError(f"stroke {stroke.order}: no points")
    for name in ("points", "widths", "opacity", "color"):
        if not np.all(np.isfinite(getattr(stroke, name))):
            raise ValueError(f"stroke {stroke.order}: {name} contain NaN or infinity")
    if np.any(stroke.widths < 0):
        raise ValueError(f"stroke {stroke.order}: negative width")
    if np.any((stroke.opacity < 0) | (stroke.opacity > 1)):
        raise ValueError(f"stroke {stroke.order}: opacity outside [0, 1]")
    if np.any((stroke.color < 0) | (stroke.color > 1)):
        raise ValueError(f"stroke {stroke.order}: colour outside [0, 1]")


@dataclass(frozen=True)
class StrokeArrays:
    """A stroke list as flat arrays, the form the file format stores."""

    offsets: np.ndarray  # (n + 1,) int64 start of each stroke's points
    points: np.ndarray  # (P, 2) float64
    widths: np.ndarray  # (P,) float64
    opacity: np.ndarray  # (P,) float64
    colors: np.ndarray  # (n, 3) float64
    # (n,) int64 or None: for a stroke drawn on (a longer prefix of the same path, see generate.py), the
    # index of the prefix it continues; -1 for a stroke of its own. Drawn on, a stroke adds only the ink
    # its longer path has beyond the shorter one's (raster.drawn_on).
    extends: np.ndarray | None = None

    @staticmethod
    def from_strokes(strokes: Sequence[Stroke], extends: Sequence[int] | None = None) -> StrokeArrays:
        counts = [len(s.points) for s in strokes]
        offsets = np.concatenate([[0], np.cumsum(counts)]).astype(np.int64)

        def cat(name: str, shape: tuple[int, ...]) -> np.ndarray:
            parts = [getattr(s, name) for s in strokes]
            return np.concatenate(parts) if parts else np.zeros(shape)

        return StrokeArrays(
            offsets=offsets,
            points=cat("points", (0, 2)),
            widths=cat("widths", (0,)),
            opacity=cat("opacity", (0,)),
            colors=np.array([s.color for s in strokes]).reshape(-1, 3),
            extends=None if extends is None else np.asarray(extends, np.int64).reshape(len(strokes)),
        )

    def to_strokes(self) -> list[Stroke]:
        out = []
        for i in range(len(self.offsets) - 1):
            a, b = self.offsets[i], self.offsets[i + 1]
            out.append(Stroke(self.points[a:b], self.widths[a:b], self.opacity[a:b], self.colors[i], order=i))
        return out
