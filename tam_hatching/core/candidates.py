"""The generator's candidate strokes: where they start (in the lightest places and the largest holes),
how they are cut to the gap they run through and scored, and which of them are taken together.
"""

from __future__ import annotations

from collections.abc import Sequence
from functools import cache

import numpy as np

from .blurred import _SIGMAS, _Blurred, _level_sum
from .levels import _Canvases
from .polyline import _along, _between, _resampler
from .raster import coverages
from .strokes import Stroke
from .styles import Candidates, StyleParams, width_profile

# Texels beyond a stroke's edge that scoring looks at (further, and the gaps of the dark tones look inked).
_NEAR = 1.0
_FLIP = np.array([1.0, -1.0])  # tile offsets (u, v) to texel offsets (column, row)
_GAP_WEIGHT = 10.0  # weight of the blurred darkness around a candidate against its ink on paper
_CENTRE_POOL = 4  # candidates start at the lightest of this many random points per candidate
_HOLE = 0.5  # share of the candidates that start in the largest hole (see _centres)
_HOLE_CELLS = 64  # the hole is looked for on at most this many cells across (the cost is per stroke)
_FIT_SAMPLES = 33  # samples along a candidate where _fit looks for the ends of its gap
_FIT_MIN = 0.15  # the shortest a candidate is cut to, as a fraction of its length
_STEP = 3.0  # texels between scoring samples along a candidate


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


_width_profile = cache(width_profile)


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
