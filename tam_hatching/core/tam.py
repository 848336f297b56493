"""The tonal art map: images per resolution level and tone, and the strokes they are made of."""

from __future__ import annotations

import itertools
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .raster import luma
from .strokes import StrokeArrays

MAX_TONES = 255
MAX_SIZE = 1024
MIN_SIZE = 8


def tone_tolerance(size: int) -> float:
    """How close a level's mean darkness must come to its target: one stroke of a 32x32 level is a
    larger step than one of a 256x256 level.
    """
    return 0.01 if size >= 64 else 0.02


def default_tones(n: int) -> np.ndarray:
    """N evenly spaced darkness targets j / (n + 1): neither blank paper nor solid ink.

    With n = 2^k - 1 these are the paper's tones: 127 gives 1/128 ... 127/128, which the `paper` volume
    layout splits into 64 tones at the finest level, 32 at the next, and so on.
    """
    return np.arange(1, n + 1, dtype=np.float64) / (n + 1)


def check_tones(tones: int | Sequence[float] | np.ndarray) -> np.ndarray:
    if isinstance(tones, (int, np.integer)):
        if not 1 <= tones <= MAX_TONES:
            raise ValueError(f"tone count must be between 1 and {MAX_TONES}, got {tones}")
        return default_tones(int(tones))
    arr = np.asarray(tones, dtype=np.float64).ravel()
    if len(arr) == 0:
        raise ValueError("no tones given")
    if len(arr) > MAX_TONES:
        raise ValueError(f"at most {MAX_TONES} tones, got {len(arr)}")
    if not np.all(np.isfinite(arr)) or arr.min() <= 0 or arr.max() > 1:
        raise ValueError("tones must be darkness values in (0, 1]")
    if np.any(np.diff(arr) <= 0):
        raise ValueError("tones must be strictly increasing")
    return arr


def check_sizes(sizes: Sequence[int]) -> tuple[int, ...]:
    sizes = tuple(int(s) for s in sizes)
    if not sizes:
        raise ValueError("no level sizes given")
    for s in sizes:
        if s < MIN_SIZE or s > MAX_SIZE or s & (s - 1):
            raise ValueError(f"level sizes must be powers of two from {MIN_SIZE} to {MAX_SIZE}, got {s}")
    if any(b >= a for a, b in itertools.pairwise(sizes)):
        raise ValueError(f"level sizes must decrease from the finest, got {list(sizes)}")
    return sizes


def darkness(images: np.ndarray, color: bool) -> np.ndarray:
    """Mean darkness of uint8 images (..., s, s) grey or (..., s, s, 3) colour: 0 = paper, 1 = ink."""
    axes = (-3, -2) if color else (-2, -1)
    n = images.shape[axes[0]] * images.shape[axes[1]]
    # Integer sums: exact, and no float copy of the images (64 MB per 512 px level of 64 tones).
    mean = images.sum(axis=axes, dtype=np.uint64) / (255.0 * n)
    return 1.0 - (luma(mean) if color else mean)


@dataclass
class Tam:
    sizes: tuple[int, ...]  # finest first
    tones: np.ndarray  # (T,) target darkness of each column
    images: list[np.ndarray]  # per level: (T, s, s) grey or (T, s, s, 3) RGB, uint8, 255 = paper
    style: str = "custom"
    params: dict[str, Any] = field(default_factory=dict)
    seed: int = 0
    palette: list[list[float]] | None = None
    strokes: StrokeArrays | None = None
    # (n, L) int16: the first column in which stroke k appears at level l (levels from the finest, 0), or
    # T where it never does. Stroke k is in image (l, t) iff stroke_columns[k, l] <= t, so nesting in tone
    # is built in, and nesting in scale is stroke_columns[k, l] >= stroke_columns[k, l - 1].
    stroke_columns: np.ndarray | None = None
    name: str = ""

    def __post_init__(self) -> None:
        if len(self.images) != len(self.sizes):
            raise ValueError("one image stack per level size is needed")
        for s, img in zip(self.sizes, self.images, strict=True):
            if img.dtype != np.uint8 or img.shape[:3] != (len(self.tones), s, s) or img.ndim not in (3, 4):
                raise ValueError(
                    f"level {s}: images must be uint8 of shape ({len(self.tones)}, {s}, {s}[, 3])"
                )

    @property
    def is_color(self) -> bool:
        return self.images[0].ndim == 4

    @property
    def stroke_count(self) -> int:
        """Strokes in the stroke list, a growing stroke once (its prefixes are entries of their own)."""
        if self.strokes is None or self.stroke_columns is None:
            return 0
        ext = self.strokes.extends
        return len(self.stroke_columns) - (0 if ext is None else int((ext >= 0).sum()))

    @property
    def achieved(self) -> np.ndarray:
        """(L, T) mean darkness of every stored image."""
        return np.stack([darkness(img, self.is_color) for img in self.images])

    @property
    def reached(self) -> np.ndarray:
        """(L, T) bool: the image is within tolerance of its target tone."""
        tol = np.array([tone_tolerance(s) for s in self.sizes])[:, None]
        return np.abs(self.achieved - self.tones[None, :]) <= tol
