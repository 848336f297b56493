"""Sampling along polylines (candidates' and strokes' paths) for the generator: positions evenly spaced
along a path, as products with cached matrices, and stretches of a path.
"""

from __future__ import annotations

from functools import cache

import numpy as np


@cache
def _along(m: int, k: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Positions evenly spaced along a polyline of m points (k of them, in points), with the segment each
    lies in and the fraction (1, k, 1) along it.
    """
    s = np.linspace(0.0, m - 1, k)
    i = np.minimum(s.astype(int), m - 2)
    out = s, i, (s - i)[None, :, None]
    for a in out:
        a.setflags(write=False)  # shared between calls
    return out


@cache
def _resampler(m: int, k: int) -> tuple[np.ndarray, np.ndarray]:
    """Matrices (k, m) and (k, m - 1) that take a polyline's m points to the k positions of _along, and
    its m - 1 segments to the segment each position lies in: a product instead of gathers along an axis
    (much the cheaper in numpy for many candidates at once).
    """
    _, i, f = _along(m, k)
    rows = np.arange(k)
    lerp = np.zeros((k, m))
    lerp[rows, i] = 1.0 - f[0, :, 0]
    lerp[rows, i + 1] += f[0, :, 0]
    pick = np.zeros((k, max(m - 1, 1)))
    pick[rows, i] = 1.0
    for a in (lerp, pick):
        a.setflags(write=False)
    return lerp, pick


@cache
def _unit(m: int) -> np.ndarray:
    u = np.linspace(0.0, 1.0, m)
    u.setflags(write=False)
    return u


def _between(values: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Per row of values (n, m, c), sampled along its m points at m positions evenly spaced from a to b
    (n,) (in points, 0 to m - 1), linearly between points: the stretch of a polyline from a to b.
    """
    n, m = values.shape[:2]
    u = a[:, None] + (b - a)[:, None] * _unit(m)[None, :]
    j = np.minimum(u.astype(int), m - 2)
    g = (u - j)[..., None]
    rows = np.arange(n)[:, None]
    return values[rows, j] + g * (values[rows, j + 1] - values[rows, j])
