"""Automatic TAM generation after Praun et al. 2001, with the dense tone axis of Webb et al. 2002.

Columns are filled from light to dark. Each new stroke is the best of N random candidates, scored at every
level still short of the column's tone by how much of it lands on paper and by how light the level is
around it (its darkness blurred over a few texels), so strokes go into the gaps and spacing comes out even;
it goes into the coarsest such level and every finer one, so image (level, tone) holds all strokes of
(level, lighter tones) and of (coarser levels, same tone). Strokes are only ever added: nesting holds by
construction. Each pass scores several groups of candidates at once (each around its own hole) and takes
the best of them that lie too far apart to change each other's scores much, so a pass adds up to a few
dozen strokes where the finest levels alone are short of the tone. A stroke too long for what a level
still needs goes in as a prefix of its path and grows in the following columns (see _GROW_OVER): each
prefix is a stroke of its own, inside the longer ones.
"""

from __future__ import annotations

import hashlib
from collections import deque
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from functools import cache
from pathlib import Path
from typing import Any

import numpy as np

from .palette import palette_color, parse_palette
from .raster import Canvas, Patch, alpha_at, coverages, drawn_on, stroke_image
from .strokes import Stroke, StrokeArrays
from .styles import Candidates, StyleParams, propose, stroke_grain, style_params, width_profile
from .tam import Tam, check_sizes, check_tones

# Strokes are sized in texels and their lengths in tiles: a 512 px tile holds four 256 px tiles' worth of
# strokes, so at half the tile scale it draws strokes as wide on screen with half the repeats across a
# surface; down to the same 32 px level for surfaces small on screen.
DEFAULT_SIZES = (512, 256, 128, 64, 32)
DEFAULT_STROKE_SCALE = 2.0  # tiles per UV unit (Stroke Scale): as many texels per unit as 4 tiles of 256 px
DEFAULT_CANDIDATES = 24
MAX_CANDIDATES = 1000
# A level whose last strokes put less than this fraction of their ink on paper has stalled: the style
# cannot reach a darker tone there (solid black from hatching takes ever more, ever more wasted strokes).
# Before a level stalls its strokes get shorter, halving down to _MIN_SHRINK of the style's length: long
# strokes no longer fit the gaps left in the dark tones of the coarse levels, short ones still do.
_STALL_EFFICIENCY = 0.02
_STALL_WINDOW = 48
_MIN_SHRINK = 0.125
# Texels beyond a stroke's edge that scoring looks at (further, and the gaps of the dark tones look inked).
_NEAR = 1.0
# Texels: the blurs under which scoring looks for gaps between strokes. Gaps are as wide as the spacing,
# from a few texels in the dark tones to tens in the light ones, and each blur tells gaps of its own size
# (on 4-texel cells the finest mostly weights the cells a candidate crosses). A 16-texel blur as well
# spaced strokes less evenly at the 4-texel scale of the spacing measure (0.041 against 0.038).
_SIGMAS = (2.0, 4.0, 8.0)
_CELL = 4  # texels per cell of the blurred grid
_FLIP = np.array([1.0, -1.0])  # tile offsets (u, v) to texel offsets (column, row)
_GAP_WEIGHT = 10.0  # weight of the blurred darkness around a candidate against its ink on paper
_CENTRE_POOL = 4  # candidates start at the lightest of this many random points per candidate
_HOLE = 0.5  # share of the candidates that start in the largest hole (see _centres)
_HOLE_CELLS = 64  # the hole is looked for on at most this many cells across (the cost is per stroke)
_FIT_SAMPLES = 33  # samples along a candidate where _fit looks for the ends of its gap
_FIT_MIN = 0.15  # the shortest a candidate is cut to, as a fraction of its length
_STEP = 3.0  # texels between scoring samples along a candidate
_MIN_LENGTH_SCALE = 0.25  # the shortest fill-in stroke, as a fraction of the style's length
# Several strokes per pass: groups of candidates (each around its own hole) scored together; of the best
# _PER_GROUP of each group, best first, every one that lies _REACH texels or more from each better one taken
# at the coarsest level it goes into (about what a stroke changes of the scores around it: its own texels
# and the bulk of the blurs), up to _TAKE per group. Strokes farther apart barely change each other's
# scores (only the tail of the widest blur reaches), and scores only fall as ink is added, so each is
# chosen nearly as if alone. The groups are as many as fit _FILL of the tile with such reaches, at most
# _MAX_GROUPS (see _groups).
_REACH = 16.0
_FILL = 0.5
_MAX_GROUPS = 24
_PER_GROUP = 3
_TAKE = 2.0
_STEP_MEAN = 0.2  # weight of the newest stroke in the running mean of the darkness strokes add
# Within _LAST of its recent strokes' darkness of its tone, the coarsest level's next stroke is, where the
# best would overshoot, the one of the best _LAST_CHOICE whose exact ink brings it nearest (more choice
# spaces the last strokes less evenly).
_LAST = 1.5
_LAST_CHOICE = 8
# Growing strokes (lines and arcs without a stroke image): where a whole stroke would take the coarsest level
# it goes into past its tone, a prefix of it goes in (its path up to the fraction that meets the tone, its
# far end tapered), and the following columns draw it on, longer, until it is whole. So strokes keep the
# style's length at the coarse levels, where one stroke is a large step in tone, and tone still comes in
# steps as fine as the columns'; the paper's volume mipmap instead halves the coarse levels' tones.
# A stroke more than _GROW_OVER of the level's need is grown; less than _GROW_MIN of it is not begun.
_GROW_OVER = 1.05
_GROW_MIN = 0.04
_GROW_STEPS = 3  # rasterizations to find the prefix that meets a level's need (see _part_meeting)
_GROW_SLACK = 0.25  # how far past its tone a finer level may go, in the column's tone steps (see _begin)

Progress = Callable[[float], bool | None]

# The modules whose code decides a generated TAM's bytes (strokes, rasterization, styles, file format).
_GENERATOR_MODULES = ("generate", "palette", "raster", "strokes", "styles", "tam", "tamfile")


@cache
def generator_fingerprint() -> str:
    """Hash of the generator's own source and numpy's version: part of every cache key of generated TAMs,
    so a cached TAM is never one an older generator made (no version number to forget to bump).
    """
    h = hashlib.blake2b(np.__version__.encode(), digest_size=8)
    here = Path(__file__).parent
    for name in _GENERATOR_MODULES:
        h.update((here / f"{name}.py").read_bytes())
    return h.hexdigest()


class Cancelled(Exception):  # noqa: N818 (the user stopped the work: a signal, not an error)
    """Raised when a progress callback returns False."""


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


def _length_scale(p: StyleParams, canvases: Sequence[Canvas], active: Sequence[int], target: float) -> float:
    """Shorter strokes when a level the stroke goes into is less than a stroke short of its tone: a long
    stroke at a coarse level is a large step in tone, and the column would miss its target there.
    """
    if p.shape == "dot" or p.length[1] <= 0:
        return 1.0
    scale = 1.0
    for c in canvases[: active[-1] + 1]:  # the coarsest active level and every finer one
        need = max(target - c.darkness, 0.0) * c.size**2  # texels of ink still missing
        stroke = 0.5 * (p.length[0] + p.length[1]) * c.size * p.width
        scale = min(scale, need / stroke)
    return float(np.clip(scale, _MIN_LENGTH_SCALE, 1.0))


def _centres(
    rng: np.random.Generator, n: int, groups: int, blurred: _Blurred, active: Sequence[int], reach: float
) -> np.ndarray:
    """Candidate centres, n per group: the lightest of _CENTRE_POOL * n random points per candidate
    (blurred darkness summed over the active levels), dealt out to the groups by rank, so candidates
    start in the gaps rather than anywhere; a share _HOLE of each group's start within a cell of one of
    the lightest holes of the finest active level's grid (at most _HOLE_CELLS across; that sum sampled at
    its cells), the groups' holes at least `reach` apart, so the largest holes are always tried.
    """
    total = n * groups
    pts = rng.random((total * _CENTRE_POOL, 2))
    if n == 1 or _CENTRE_POOL == 1:
        return pts[:total]
    dark = _level_sum(blurred.sample(active, pts))
    out = pts[np.argsort(dark, kind="stable")[:total]].reshape(n, groups, 2).transpose(1, 0, 2).copy()
    cells = min(int(blurred.n[active[0]]), _HOLE_CELLS)
    grid = _level_sum([blurred.at_cells(lv, cells) for lv in active])
    holes = _holes(grid.reshape(cells, cells), groups, reach)
    h = max(1, round(_HOLE * n))
    jitter = (rng.random((len(holes), h, 2)) - 0.5) / cells
    out[: len(holes), :h] = (holes[:, None, :] + jitter) % 1.0
    return out.reshape(total, 2)


def _holes(grid: np.ndarray, count: int, apart: float) -> np.ndarray:
    """Up to `count` tile points (u, v) at cell centres of a wrapped darkness grid: the lightest cell,
    then the lightest local minima at least `apart` (tile units) from those already taken.
    """
    cells = len(grid)
    if count == 1:
        flat = np.array([int(np.argmin(grid))])
    else:
        low = np.ones(grid.shape, bool)
        for dy, dx in ((0, 1), (1, 0), (1, 1), (1, -1)):
            shifted = np.roll(grid, (dy, dx), axis=(0, 1))
            low &= grid <= shifted
            low &= grid <= np.roll(grid, (-dy, -dx), axis=(0, 1))
        minima = np.flatnonzero(low)
        flat = minima[np.argsort(grid.ravel()[minima], kind="stable")[: 4 * count]]
    row, col = np.divmod(flat, cells)
    pts = np.stack([(col + 0.5) / cells, 1.0 - (row + 0.5) / cells], axis=-1)
    if len(pts) <= 1:
        return pts
    d = pts[:, None, :] - pts[None, :, :]
    d -= np.rint(d)
    near = (d * d).sum(axis=-1) < apart * apart
    taken: list[int] = []
    free = np.ones(len(pts), bool)
    for i in range(len(pts)):
        if free[i]:
            taken.append(i)
            if len(taken) == count:
                break
            free &= ~near[i]
    return pts[taken]


def _groups(
    p: StyleParams, canvases: _Canvases, active: Sequence[int], target: float, span: float, step: np.ndarray
) -> tuple[int, float]:
    """How many groups of candidates this pass, and the reach (tile units) that keeps their winners apart
    (see _REACH), for strokes about `span` long (tile units). Every stroke taken goes into every active
    level, so the groups take in all (_TAKE each) no more strokes than any active level still needs, at
    `step` (per level, the darkness its recent strokes added); within a few strokes of its tone a level
    gets one at a time (grown, see _begin, or shortened to fit, _length_scale).
    """
    reach = (_REACH + 2.0 * p.width) / float(canvases.size[active[-1]])
    area = 2.0 * reach * (span + 2.0 * reach)
    need = min(max(target - canvases[lv].darkness, 0.0) / max(step[lv], 1e-9) for lv in active)
    k = min(_FILL / area, _MAX_GROUPS, np.floor(need / _TAKE))
    return max(int(k), 1), reach


def _apart(points: np.ndarray, reach: float) -> list[int]:
    """Of polylines (k, m, 2) in tile units, taken in order, those that lie at least about `reach` from
    every one taken before on the wrapped tile: their samples, every reach / 2 along them, in cells of
    reach / 2, none within two cells of a taken one's.
    """
    k, m, _ = points.shape
    if k == 1:
        return [0]
    cells = max(int(2.0 / reach), 1)
    if m == 1:
        line = points
    else:
        length = np.linalg.norm(np.diff(points, axis=1), axis=-1).sum(axis=1).max()
        line = _resampler(m, int(np.clip(np.ceil(length * cells) + 1, 2, 512)))[0] @ points
    cr = np.floor(line * cells).astype(np.int64) % cells
    flat = cr[..., 1] * cells + cr[..., 0]  # (k, samples)
    dy, dx = np.divmod(np.arange(25), 5)
    ring = ((cr[..., 1, None] + dy - 2) % cells) * cells + (cr[..., 0, None] + dx - 2) % cells
    ring = ring.reshape(k, -1)
    taken = np.zeros(cells * cells, bool)
    out = []
    for g in range(k):
        if not taken[ring[g]].any():
            out.append(g)
            taken[flat[g]] = True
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


_width_profile = cache(width_profile)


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


@dataclass(eq=False)
class _Growing:
    """A stroke drawn on across columns: its whole path, the fraction of it drawn so far, the coarsest level
    it is in, its ink colour and the darkness its prefixes have added there.
    """

    points: np.ndarray
    widths: np.ndarray
    opacity: np.ndarray
    color: np.ndarray
    level: int
    frac: float
    gain: float = 0.0
    whole: list[Patch] | None = None  # the whole stroke's coverage at each level down to `level`
    drawn: list[Patch] | None = None  # the coverage of the prefix drawn so far, likewise
    entry: int = -1  # that prefix's index in the stroke list
    # What the blurred grids hold of the part still to draw (so candidates leave it room), per level.
    reserved: list[tuple[np.ndarray, np.ndarray]] | None = None

    def reserve(self, blurred: _Blurred, drawn: list[Patch] | None) -> None:
        """The blurred grids told of the part still to draw after `drawn` (None: nothing is left)."""
        for lv, (index, dark) in enumerate(self.reserved or []):
            blurred.add(lv, index, -dark)
        self.reserved = None
        if drawn is None or self.whole is None:
            return
        self.reserved = []
        for lv in range(self.level + 1):
            whole = self.whole[lv]
            dark = np.maximum(whole.alpha - alpha_at(drawn[lv], whole.index), 0.0).astype(np.float64)
            self.reserved.append((whole.index, dark))
            blurred.add(lv, whole.index, dark)


def _prefix(
    p: StyleParams, points: np.ndarray, widths: np.ndarray, opacity: np.ndarray, frac: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The stroke's path up to `frac` of it (as many points), with its own widths there and its far end
    tapered as the style tapers ends; the whole stroke for frac >= 1. Every prefix lies inside the longer
    ones, so a stroke drawn on keeps its earlier images' ink.
    """
    if frac >= 1.0:
        return points, widths, opacity
    m = len(points)
    rows = np.concatenate([points, widths[:, None], opacity[:, None]], axis=1)[None]
    cut = _between(rows, np.zeros(1), np.array([frac * (m - 1)]))[0]
    pts, w, op = cut[:, :2], cut[:, 2], cut[:, 3]
    if p.taper_length > 0:
        e = np.clip((frac - frac * _unit(m)) / p.taper_length, 0.0, 1.0)
        w = w * (p.taper + (1.0 - p.taper) * e * (2.0 - e))
    return pts, w, op


def _begin(
    p: StyleParams,
    stroke: Stroke,
    patches: list[Patch],
    canvases: _Canvases,
    lv: int,
    target: float,
    slack: float,
    grain: float,
    trials: dict[int, tuple],
) -> tuple[Stroke | None, list[Patch], _Growing | None]:
    """The stroke as it goes in: whole, or, where it would take level lv well past the target, the prefix
    that meets it, with the whole stroke to draw on in later columns. The finer levels take the prefix
    too: where one of them has less room left (`slack` past the target) than lv needs, the prefix that
    misses both by as much. None where no prefix worth drawing is left: lv is done for this column.
    The whole stroke's trials (Canvas.trial per level) go into `trials`, for _commit.
    """
    c = canvases[lv]
    ink = stroke.color[: c.values.shape[-1]]

    def gain_at(k: int) -> float:
        trials[k] = (patches[k], *canvases[k].trial(patches[k], ink))
        return float(trials[k][1])

    gain = gain_at(lv)
    need = target - c.darkness
    if need < _GROW_MIN * gain:
        return stroke, patches, None  # _commit leaves it out: the level is near enough its tone
    frac = 1.0 if gain <= _GROW_OVER * need else need / gain
    for k in range(lv):
        room = target + slack - canvases[k].darkness
        # A stroke's darkness goes as 1 / size: a level with room for twice that needs no trial.
        if room > 2.0 * gain * float(canvases.size[lv] / canvases.size[k]):
            continue
        finer = gain_at(k)
        if finer > room:
            frac = min(frac, max((need + room) / (gain + finer), 0.0))
    if frac >= 1.0:
        return stroke, patches, None
    if frac < _GROW_MIN:
        return None, patches, None
    g = _Growing(stroke.points, stroke.widths, stroke.opacity, stroke.color, lv, 0.0)
    part, patches, _, g.frac = _part_meeting(p, g, canvases, frac * gain, frac, grain, stroke.order)
    return part, patches, g


def _part_meeting(
    p: StyleParams,
    g: _Growing,
    canvases: _Canvases,
    need: float,
    frac: float,
    grain: float,
    order: int,
) -> tuple[Stroke, list[Patch], list[Patch], float]:
    """The prefix of growing stroke g that adds about `need` darkness at its level, from a first guess of
    its fraction (secant steps on the exact gain: ends taper, and a stroke's path crosses ink and paper
    unevenly): the prefix, its coverage per level, what composites it over the part already drawn
    (raster.drawn_on), and its fraction.
    """
    c = canvases[g.level]
    sizes = [int(s) for s in canvases.size[: g.level + 1]]
    for attempt in range(_GROW_STEPS):
        pts, w, op = _prefix(p, g.points, g.widths, g.opacity, frac)
        part = Stroke.unchecked(pts, w, op, g.color, order)
        cover = coverages([part], sizes, grain)[0]
        ink = (
            cover
            if g.drawn is None
            else [drawn_on(a, b, c.mode) for a, b in zip(cover, g.drawn[: len(cover)], strict=True)]
        )
        gain = c.trial(ink[g.level], g.color[: c.values.shape[-1]])[0]
        if attempt == _GROW_STEPS - 1 or gain <= 0 or abs(gain - need) <= 0.1 * need:
            break
        nxt = float(min(1.0, g.frac + (frac - g.frac) * need / gain))
        if nxt == frac:
            break
        frac = nxt
    return part, cover, ink, frac


def _draw_on(
    p: StyleParams,
    growing: list[_Growing],
    canvases: _Canvases,
    done: np.ndarray,
    stalled: np.ndarray,
    target: float,
    recent: list[deque],
    step: np.ndarray,
    blurred: _Blurred,
    grain: float,
    order: int,
) -> list[tuple[Stroke, int, int]]:
    """The growing strokes drawn on at the start of a column, each at the coarsest level it is in by as
    much as that level needs (the rest of it at most); the strokes that are whole leave `growing`.
    Returns the new prefixes, each with that level and the index of the prefix it continues (new ones
    are numbered from `order`).
    """
    out: list[tuple[Stroke, int, int]] = []
    inked: list[list[tuple[np.ndarray, np.ndarray]]] = [[] for _ in canvases]
    for g in list(growing):
        lv, c = g.level, canvases[g.level]
        if stalled[lv]:
            g.reserve(blurred, None)
            growing.remove(g)
            continue
        need = target - c.darkness
        if need <= 0 or done[lv]:
            continue
        guess = min(1.0, g.frac + need * g.frac / max(g.gain, 1e-12))
        part, cover, ink, frac = _part_meeting(p, g, canvases, need, guess, grain, order + len(out))
        before = c.darkness
        if _commit(ink, g.color, canvases, [lv], done, target, recent, inked, step) is None:
            done[lv] = False  # not this column: the level is near enough its tone
            continue
        g.gain += c.darkness - before
        g.frac = frac
        out.append((part, lv, g.entry))
        g.drawn, g.entry = cover, order + len(out) - 1
        g.reserve(blurred, cover if frac < 1.0 else None)
        if frac >= 1.0:
            growing.remove(g)
    blurred.add_inked(inked)
    return out


def _fit(
    p: StyleParams, cand: Candidates, blurred: _Blurred, active: Sequence[int], target: float
) -> Candidates:
    """Each candidate cut back to the stretch around its centre that runs through a gap: it ends where the
    blurred darkness along it (the mean over the active levels) first passes the target on either side,
    and keeps at least _FIT_MIN of its length. A stroke that runs on into a clump darkens the clump and
    leaves the hole at its own end; cut there, strokes end at their neighbours, as a hand's do. The
    shortened stroke keeps its path and gets its tapered ends and pressure curve anew.
    """
    pts = cand.points
    m = pts.shape[1]
    if m == 1:
        return cand
    k = _FIT_SAMPLES
    s = _along(m, k)[0]
    line = _resampler(m, k)[0] @ pts
    # The blurred grid sums len(_SIGMAS) blurs that each keep the mean: this is local darkness.
    local = blurred.sample(active, line).sum(axis=0) / (len(active) * len(_SIGMAS))
    blocked = local > target
    mid = k // 2
    keep = max(1, round(_FIT_MIN * mid))
    right, left = blocked[:, mid:], blocked[:, mid::-1]
    hi = mid + np.where(right.any(axis=1), right.argmax(axis=1), k - mid) - 1
    lo = mid - np.where(left.any(axis=1), left.argmax(axis=1), mid + 1) + 1
    lo = np.clip(np.minimum(lo, mid - keep), 0, k - 1)
    hi = np.clip(np.maximum(hi, mid + keep), 0, k - 1)
    cut = _between(pts, s[lo], s[hi])
    profile = _width_profile(p, m)
    full = cand.widths[:, m // 2] / profile[m // 2]
    return Candidates(cut, full[:, None] * profile[None, :], cand.opacity)


def _score(
    cand: Candidates,
    canvases: _Canvases,
    blurred: _Blurred,
    active: Sequence[int],
    target: float,
) -> np.ndarray:
    """Per candidate, summed over the active levels: the fraction of its centre line and of the paper just
    beyond its edges that is still paper, less the blurred darkness around it (relative to the target).

    A cheap estimate from samples along the stroke, every _STEP texels at the finest active level and as
    many texels apart at the coarser ones (fewer samples there); the chosen stroke's real gain is
    measured exactly afterwards.
    """
    pts = cand.points
    n, m, _ = pts.shape
    finest = int(canvases.size[active[0]])
    if m == 1:
        ring = np.array([[1.0, 0.0], [-1.0, 0.0], [0.0, 1.0], [0.0, -1.0]])
        w = cand.widths[:, :, None, None]
        across = np.concatenate([np.zeros_like(w) * ring[None, None, :1], 0.3 * w * ring], axis=2)
        offsets = np.concatenate([across, (0.5 * w + _NEAR) * ring], axis=2) * _FLIP  # (n, 1, 9, 2)
        centre = pts
    else:
        d = np.diff(pts, axis=1)
        seg = np.linalg.norm(d, axis=-1)
        k = int(np.clip(np.ceil(seg.sum(axis=1).max() * finest / _STEP), 4, 48))
        lerp, pick = _resampler(m, k)
        centre = lerp @ pts
        # The unit normal (-dv, du) per segment, at the samples, in texel offsets (column, row).
        normal = pick @ (-d[..., ::-1] / np.maximum(seg[..., None], 1e-12))
        # Across the stroke: its own footprint, then a little beyond each edge, so that of two strokes
        # on paper the one farther from its neighbours wins.
        offsets = normal * (cand.widths @ (0.5 * lerp.T) + _NEAR)[..., None]
    # Column and row side by side in the last axis (v runs up, rows down): half the calls.
    # Single precision is plenty for texel positions of at most 1024 tiles across, and faster.
    q = np.stack([centre[..., 0], 1.0 - centre[..., 1]], axis=-1).astype(np.float32)
    offsets = offsets.astype(np.float32)
    total = np.zeros(n)
    for lv in active:
        size = int(canvases.size[lv])
        stride = max(1, min(finest // size, q.shape[1] // 4))
        # Offsets are a few texels: shifted by whole tiles the positions are positive, and truncation
        # is floor.
        at = q[:, ::stride] * np.float32(size) + np.float32(4 * size)
        if m == 1:
            xy = at[:, :, None, :] + offsets
        else:
            off = offsets[:, ::stride]
            xy = np.empty((*at.shape[:2], 3, 2), np.float32)
            xy[:, :, 0] = at
            np.add(at, off, out=xy[:, :, 1])
            np.subtract(at, off, out=xy[:, :, 2])
        cr = xy.astype(np.int64) & (size - 1)
        paper = canvases.light[int(canvases.base[lv]) + cr[..., 1] * size + cr[..., 0]]
        total += paper.reshape(n, -1).mean(axis=1)
        # Lighter surroundings win: among candidates that all land on paper, the one in the widest gap.
        gap = blurred.sample([lv], centre[:, :: 2 * stride])[0].reshape(n, -1).mean(axis=1)
        total -= _GAP_WEIGHT * gap / max(target, 0.05)
    return total


def _nearest_tone(
    cand: Candidates,
    order: np.ndarray,
    canvases: _Canvases,
    lv: int,
    target: float,
    color: np.ndarray,
    stroke_order: int,
    grain: float,
    image: np.ndarray | None,
) -> np.ndarray:
    """The first of the candidates `order` (as a 1-array), unless its exact ink takes level lv past
    `target`: then the one that takes it nearest (the first of equals).
    """
    c = canvases[lv]

    def gains(idx: np.ndarray) -> np.ndarray:
        strokes = [
            Stroke.unchecked(cand.points[i], cand.widths[i], cand.opacity[i], color, stroke_order)
            for i in idx
        ]
        patches = coverages(strokes, [c.size], grain, image)
        return np.array([c.trial(p[0], color[: c.values.shape[-1]])[0] for p in patches])

    first = gains(order[:1])
    if c.darkness + first[0] <= target:
        return order[:1]
    every = np.concatenate([first, gains(order[1:])])
    return order[[int(np.argmin(np.abs(c.darkness + every - target)))]]


class _Canvases(list[Canvas]):
    """The levels' canvases, their luma in one flat array (so that one call looks at several levels)."""

    def __init__(self, sizes: Sequence[int], channels: int, mode: str) -> None:
        self.size = np.asarray(sizes, np.int64)
        self.base = np.cumsum(self.size**2) - self.size**2
        self.light = np.ones(int((self.size**2).sum()), np.float32)
        super().__init__(
            Canvas(s, channels, mode, light=self.light[b : b + s * s].reshape(s, s))
            for s, b in zip(sizes, self.base, strict=True)
        )

    def darknesses(self) -> list[float]:
        return [c.darkness for c in self]


def generate(
    style: str = "hatch",
    tones: int | Sequence[float] = 64,
    sizes: Sequence[int] = DEFAULT_SIZES,
    seed: int = 1,
    candidates: int = DEFAULT_CANDIDATES,
    palette: Sequence[Any] | None = None,
    max_strokes: int = 200_000,
    progress: Progress | None = None,
    **overrides: Any,
) -> Tam:
    """Generate a TAM in a style (see styles.PRESETS); overrides change single style parameters."""
    params = style_params(style, **overrides)
    tone_arr = check_tones(tones)
    size_t = check_sizes(sizes)
    if not 1 <= int(candidates) <= MAX_CANDIDATES:
        raise ValueError(f"candidates must be between 1 and {MAX_CANDIDATES}, got {candidates}")
    pal = parse_palette(palette)
    channels = 1 if pal is None else 3
    canvases = _Canvases(size_t, channels, params.compositing)
    blurred = _Blurred(size_t)
    image = stroke_image(params.image) if params.image else None
    n_lev, n_tones = len(size_t), len(tone_arr)
    images = [np.empty((n_tones, s, s) + ((3,) if pal is not None else ()), np.uint8) for s in size_t]
    rng = np.random.default_rng(seed)
    strokes: list[Stroke] = []
    extends: list[int] = []  # per stroke, the prefix it draws on (-1: none)
    levels: list[int] = []
    columns: list[int] = []
    stalled = np.zeros(n_lev, bool)
    shrink = np.ones(n_lev)  # per level: length factor of its strokes from here on
    # Per level: darkness that a stroke adds, a running mean (the first guess: a whole stroke on paper).
    length = 0.0 if params.shape == "dot" else 0.5 * (params.length[0] + params.length[1])
    step = np.array([max(length * s, 1.0) * params.width / s**2 for s in size_t])
    span = length  # running mean length of the strokes taken (they are cut to their gaps)
    grow = params.shape != "dot" and image is None  # a stroke image is stretched over the whole stroke
    growing: list[_Growing] = []

    for j, target in enumerate(tone_arr):
        color = np.zeros(3) if pal is None else palette_color(pal, target)
        done = stalled.copy()
        recent: list[deque[float]] = [deque(maxlen=_STALL_WINDOW) for _ in range(n_lev)]
        grain = stroke_grain(params, target)
        slack = _GROW_SLACK * (target - (tone_arr[j - 1] if j else 0.0))
        if growing:
            for stroke, lv, prior in _draw_on(
                params, growing, canvases, done, stalled, target, recent, step, blurred, grain, len(strokes)
            ):
                strokes.append(stroke)
                extends.append(prior)
                levels.append(lv)
                columns.append(j)
        while len(strokes) < max_strokes:
            active = [lv for lv in range(n_lev) if not done[lv] and canvases[lv].darkness < target]
            if not active:
                break
            n = int(candidates)
            fill = 1.0 if grow else _length_scale(params, canvases, active, target)
            scale = fill * shrink[active[-1]]
            groups, reach = _groups(params, canvases, active, target, min(span, scale * length), step)
            centres = _centres(rng, n, groups, blurred, active, reach)
            cand = propose(params, rng, n * groups, target, centres, scale, groups=groups)
            cand = _fit(params, cand, blurred, active, target)
            score = _score(cand, canvases, blurred, active, target).reshape(groups, n)
            coarsest = active[-1]
            last = target - canvases[coarsest].darkness < _LAST * step[coarsest]
            if not grow and groups == 1 and n > 1 and last:
                # The last stroke of the coarsest level: where the best would overshoot its tone, of the
                # best few the one whose exact ink comes nearest (a fill-in length is only an estimate).
                few = np.argsort(-score[0], kind="stable")[:_LAST_CHOICE]
                win = _nearest_tone(cand, few, canvases, coarsest, target, color, len(strokes), grain, image)
            else:
                # The best few of each group, best first; of those, the ones apart from every better one.
                top = (
                    np.argsort(-score, axis=1, kind="stable")[:, :_PER_GROUP] + n * np.arange(groups)[:, None]
                )
                ranked = top.ravel()[np.argsort(-score.ravel()[top.ravel()], kind="stable")]
                win = ranked[_apart(cand.points[ranked], reach)[: int(np.ceil(_TAKE * groups))]]
            win = win[: max_strokes - len(strokes)]
            pts, widths, opacity = cand.points[win], cand.widths[win], cand.opacity[win]
            batch = [
                Stroke.unchecked(pts[q], widths[q], opacity[q], color, len(strokes) + q)
                for q in range(len(win))
            ]
            patches = coverages(batch, [c.size for c in canvases[: active[-1] + 1]], grain, image)
            inked: list[list[tuple[np.ndarray, np.ndarray]]] = [[] for _ in range(n_lev)]
            for stroke, patch in zip(batch, patches, strict=True):
                # The winners go in one by one, each to the levels still short of the tone after the
                # ones before it.
                now = [lv for lv in active if not done[lv] and canvases[lv].darkness < target]
                if not now:
                    break  # every level of the pass is done
                growth = None
                known: dict[int, tuple] = {}
                if grow:
                    whole = patch
                    part, patch, growth = _begin(
                        params, stroke, patch, canvases, max(now), target, slack, grain, known
                    )
                    if part is None:
                        done[max(now)] = True
                        continue
                    if growth is not None:
                        known = {}  # trials of the whole stroke, not of its prefix
                    stroke = part
                before = canvases.darknesses() if growth is not None else []
                start = _commit(patch, color, canvases, now, done, target, recent, inked, step, known)
                if start is None:
                    break
                if growth is not None:
                    growth.level = start
                    growth.gain = canvases[start].darkness - before[start]
                    growth.whole, growth.drawn, growth.entry = whole, patch, len(strokes)
                    growth.reserve(blurred, patch)
                    growing.append(growth)
                strokes.append(stroke)
                extends.append(-1)
                levels.append(start)
                columns.append(j)
                for lv in now:
                    r = recent[lv]
                    if len(r) == _STALL_WINDOW and np.mean(r) < _STALL_EFFICIENCY:
                        if shrink[lv] > _MIN_SHRINK and params.shape != "dot":
                            shrink[lv] *= 0.5
                            r.clear()
                        else:
                            stalled[lv] = done[lv] = True
            if batch and params.shape != "dot":
                taken = np.mean([b.length for b in batch])
                span += _STEP_MEAN * (float(taken) - span)
            blurred.add_inked(inked)
        else:
            stalled[:] = True  # stroke budget spent: nothing darker can be reached
        for lv, c in enumerate(canvases):
            images[lv][j] = c.snapshot()
        if progress is not None and progress((j + 1) / n_tones) is False:
            raise Cancelled()

    return Tam(
        sizes=size_t,
        tones=tone_arr,
        images=images,
        style=style,
        params={**params.to_json(), "candidates": int(candidates)},
        seed=int(seed),
        palette=None if pal is None else pal.tolist(),
        strokes=StrokeArrays.from_strokes(strokes, extends if grow else None),
        stroke_columns=_first_columns(levels, columns, n_lev, n_tones),
    )


def _commit(
    patches: list[Patch],
    color: np.ndarray,
    canvases: _Canvases,
    active: list[int],
    done: np.ndarray,
    target: float,
    recent: list[deque],
    inked: list[list[tuple[np.ndarray, np.ndarray]]],
    step: np.ndarray,
    trials: dict[int, tuple] | None = None,
) -> int | None:
    """Add a stroke (its patches at every level down to the coarsest active one) to the coarsest active
    level that it does not overshoot, and every finer one; the darkness it adds goes to `inked` per level
    (for the blurred grids, brought up to date once per pass: scoring does not look at them in between).

    Returns that coarsest level, or None when every active level is better off without the stroke
    (those levels are then marked done for this column). `trials`: the patches' Canvas.trial results
    for some levels, where known.
    """
    trials = {} if trials is None else trials

    def trial(lv: int) -> tuple:
        if lv not in trials:
            patch = patches[lv]
            trials[lv] = (patch, *canvases[lv].trial(patch, color[: canvases[lv].values.shape[-1]]))
        return trials[lv]

    remaining = list(active)
    while remaining:
        start = max(remaining)
        c = canvases[start]
        gain = trial(start)[1]
        if c.darkness + gain - target > target - c.darkness:
            done[start] = True  # closer to the target without it
            remaining.remove(start)
            continue
        for lv in range(start + 1):
            patch, gain, new, new_light = trial(lv)
            area = float(patch.alpha.sum())
            if lv in active and area > 0:
                recent[lv].append(gain * canvases[lv].size ** 2 / area)
            step[lv] += _STEP_MEAN * (gain - step[lv])
            inked[lv].append((patch.index, canvases[lv].light.reshape(-1)[patch.index] - new_light))
            canvases[lv].commit(patch, new, new_light, gain)
        return start
    return None


def _first_columns(levels: list[int], columns: list[int], n_lev: int, n_tones: int) -> np.ndarray:
    """A stroke added in column j with coarsest level L is in every level <= L from column j on."""
    lv = np.arange(n_lev)[None, :]
    first = np.where(lv <= np.array(levels, np.int64)[:, None], np.array(columns, np.int64)[:, None], n_tones)
    return first.reshape(-1, n_lev).astype(np.int16)
