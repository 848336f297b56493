"""The generator's blurred darkness: every level's darkness blurred at a few scales on a grid of cells,
kept up to date stroke by stroke; scoring reads it to find the gaps between strokes.
"""

from __future__ import annotations

from collections.abc import Sequence
from functools import cache

import numpy as np

# Texels: the blurs under which scoring looks for gaps between strokes. Gaps are as wide as the spacing,
# from a few texels in the dark tones to tens in the light ones, and each blur tells gaps of its own size
# (on 4-texel cells the finest mostly weights the cells a candidate crosses). A 16-texel blur as well
# spaced strokes less evenly at the 4-texel scale of the spacing measure (0.041 against 0.038).
_SIGMAS = (2.0, 4.0, 8.0)
_CELL = 4  # texels per cell of the blurred grid


class _Blurred:
    """Every level's darkness blurred at the scales of _SIGMAS (the sum of the blurred images), on a wrapped
    grid of _CELL-texel cells, kept up to date stroke by stroke (each stroke's darkness is splatted with
    the kernel).
    """

    def __init__(self, sizes: Sequence[int]) -> None:
        self.size = np.asarray(sizes, np.int64)
        self.cell = np.minimum(_CELL, self.size)
        self.n = self.size // self.cell
        cells = self.n * self.n
        self.grids = [np.zeros(int(c)) for c in cells]
        self.kernels = [self._kernel(int(c)) for c in self.cell]
        # Sizes are powers of two (check_sizes), so are the grids: wrapping is a bit mask.
        self.mask = self.n - 1

    @staticmethod
    def _kernel(cell: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        # Wider than the tile at the coarse levels: the kernel wraps, as the tile does.
        r = int(np.ceil(2.5 * max(_SIGMAS) / cell))
        k = np.arange(-r, r + 1)
        yy, xx = np.meshgrid(k, k, indexing="ij")
        d2 = (yy * yy + xx * xx) * float(cell) ** 2
        w = sum(np.exp(-0.5 * d2 / s**2) / (2 * np.pi * s**2) for s in _SIGMAS)  # per texel, each sums to 1
        keep = w > 1e-3 * w.max()
        return yy[keep], xx[keep], w[keep]

    def add(self, lv: int, index: np.ndarray, dark: np.ndarray) -> None:
        n, c, size = int(self.n[lv]), int(self.cell[lv]), int(self.size[lv])
        ky, kx, kw = self.kernels[lv]
        bits, cbits = size.bit_length() - 1, c.bit_length() - 1  # powers of two: shifts divide
        cells = ((index >> (bits + cbits)) << (bits - cbits)) | ((index & (size - 1)) >> cbits)
        # The cells the stroke touches and its darkness in each; then only the grid cells their kernels
        # reach are touched (at 1024 px the grid has 65,536 cells, a batch of strokes a few thousand).
        hit, which = np.unique(cells, return_inverse=True)
        per = np.bincount(which, weights=dark)
        rows = ((hit >> (bits - cbits))[:, None] + ky[None]) & (n - 1)
        cols = ((hit & (n - 1))[:, None] + kx[None]) & (n - 1)
        flat = ((rows << (bits - cbits)) | cols).ravel()
        np.add.at(self.grids[lv], flat, (per[:, None] * kw[None]).ravel())

    def add_inked(self, inked: Sequence[Sequence[tuple[np.ndarray, np.ndarray]]]) -> None:
        """add() of the darkness strokes added, per level (pixel indices and darkness, as _commit keeps
        them), each level's in one call.
        """
        for lv, parts in enumerate(inked):
            if parts:
                index, dark = (np.concatenate(a) for a in zip(*parts, strict=True))
                self.add(lv, index, dark)

    def at_cells(self, lv: int, n: int) -> np.ndarray:
        """Level lv's blurred darkness at the cell centres of an n x n grid (flat), as `sample` gives it."""
        if n == self.n[lv]:
            return self.grids[lv]
        index, weight = _bilinear_taps(int(self.n[lv]), n)
        return (self.grids[lv][index] * weight).sum(axis=0)

    def sample(self, levels: Sequence[int], pts: np.ndarray) -> np.ndarray:
        """Blurred darkness of each level at tile points (..., 2), bilinear between cell centres:
        (len(levels), ...).
        """
        # Single precision is plenty for positions on grids of at most 256 cells.
        u = pts[..., 0].astype(np.float32)
        v = np.float32(1.0) - pts[..., 1].astype(np.float32)
        out = np.empty((len(levels), *pts.shape[:-1]))
        for k, lv in enumerate(levels):
            n, mask, grid = int(self.n[lv]), int(self.mask[lv]), self.grids[lv]
            x = u * np.float32(n) - np.float32(0.5)
            y = v * np.float32(n) - np.float32(0.5)
            x0, y0 = np.floor(x), np.floor(y)
            fx, fy = x - x0, y - y0
            c0 = x0.astype(np.int64) & mask
            r0 = y0.astype(np.int64) & mask
            c1 = (c0 + 1) & mask
            r0, r1 = r0 * n, ((r0 + 1) & mask) * n
            top = grid[r0 + c0] * (1 - fx) + grid[r0 + c1] * fx
            bot = grid[r1 + c0] * (1 - fx) + grid[r1 + c1] * fx
            out[k] = top * (1 - fy) + bot * fy
        return out


def _level_sum(per_level: Sequence[np.ndarray] | np.ndarray) -> np.ndarray:
    """The sum over levels, added level by level in order (the same floats whatever the batching)."""
    total = per_level[0]
    for x in per_level[1:]:
        total = total + x
    return total


@cache
def _bilinear_taps(n_from: int, n_to: int) -> tuple[np.ndarray, np.ndarray]:
    """Flat cell indices and weights (4, n_to**2) of _Blurred.sample on an n_from grid at the cell centres
    of an n_to grid: the same bilinear taps, computed once per pair of grid sizes.
    """
    row, col = np.divmod(np.arange(n_to * n_to), n_to)
    x = (col + 0.5) / n_to * n_from - 0.5
    y = (row + 0.5) / n_to * n_from - 0.5
    x0, y0 = np.floor(x), np.floor(y)
    fx, fy = x - x0, y - y0
    c0, r0 = x0.astype(np.int64) % n_from, y0.astype(np.int64) % n_from
    c1, r1 = (c0 + 1) % n_from, (r0 + 1) % n_from
    index = np.stack([r0 * n_from + c0, r0 * n_from + c1, r1 * n_from + c0, r1 * n_from + c1])
    weight = np.stack([(1 - fx) * (1 - fy), fx * (1 - fy), (1 - fx) * fy, fx * fy])
    return index, weight
