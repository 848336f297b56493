"""Anti-aliased stroke coverage on a toroidal canvas, and the two compositing modes.

A stroke's outline is the union of its segments' tapered capsules, the polyline first split into pieces of
at most `_PIECE` texels (linear in width and opacity, so the outline does not change). Only pixels in the
pieces' bounding boxes are looked at, so the cost follows the stroke's area, not its bounding box's.
Coverage is the exact area of the pixel square inside the stroke's edges, taken as straight lines across
the pixel (and the round ends as their tangent lines): exact for straight strokes of constant width, and
within a few percent of a pixel at ends and joints. Opacity, and a stroke image where given (stretched
along the stroke: its x axis along the path, its y axis across the width), are taken at the pixel centre.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from functools import lru_cache
from itertools import pairwise
from pathlib import Path

import numpy as np

from .strokes import Stroke

_PIECE = 16.0  # texels: longest piece of a stroke's polyline looked at on its own
LUMA = np.array([0.2126, 0.7152, 0.0722])
MODES = ("ink", "chalk")
_IMAGE_ROWS = 8  # a stroke image is box-filtered to this many rows: strokes are a few texels wide


@dataclass(frozen=True)
class Patch:
    """Coverage of one stroke at one resolution: alpha at flat pixel indices (row * size + col), already
    wrapped into the tile, each pixel once.
    """

    index: np.ndarray  # (P,) int64, increasing
    alpha: np.ndarray  # (P,) float32 in [0, 1]
    size: int

    def tile(self) -> np.ndarray:
        """The coverage as a dense (size, size) image."""
        out = np.zeros(self.size * self.size, np.float32)
        out[self.index] = self.alpha
        return out.reshape(self.size, self.size)


@lru_cache(maxsize=8)
def stroke_image(path: str) -> np.ndarray:
    """A grey image of a mark as ink coverage in [0, 1] (rows across the stroke, columns along it).

    Dark pixels are ink; an alpha channel, where present, multiplies the coverage.
    """
    try:
        from PIL import Image
    except ImportError as exc:  # Blender without the bundled wheel
        raise RuntimeError("Pillow is needed to read a stroke image") from exc
    p = Path(path)
    if not p.is_file():
        raise ValueError(f"stroke image {path!r} does not exist")
    try:
        with Image.open(p) as im:
            im.load()
            rgba = np.asarray(im.convert("LA"), np.float32) / 255.0
    except OSError as exc:
        raise ValueError(f"stroke image {path!r} is not an image Pillow can read ({exc})") from None
    ink = (1.0 - rgba[..., 0]) * rgba[..., 1]
    if ink.shape[0] < 2 or ink.shape[1] < 2 or ink.max() <= 0:
        raise ValueError(f"stroke image {path!r} is smaller than 2x2 pixels or holds no ink")
    rows = min(_IMAGE_ROWS, ink.shape[0])
    edges = np.linspace(0, ink.shape[0], rows + 1).astype(int)
    ink = np.stack([ink[a:b].mean(axis=0) for a, b in pairwise(edges)])
    return np.ascontiguousarray(ink)


def outlines(
    strokes: Sequence[Stroke], sizes: Sequence[int]
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Strokes of one point count in pixel coordinates at each size, stroke by stroke and size by size, one
    after the other: points (n, 2) as (x right, y down), half widths, opacity and arc-length fraction (0 at
    the start, 1 at the end), split into pieces of <= _PIECE texels; and the number of points of each
    (stroke, size) instance.
    """
    n_inst = len(strokes) * len(sizes)
    size = np.tile(np.asarray(sizes, np.float64), len(strokes))[:, None]
    # Wrap each stroke so it starts inside the tile.
    pts = np.stack([s.points - np.floor(s.points[0]) for s in strokes])
    m = pts.shape[1]
    pts = np.repeat(pts, len(sizes), axis=0)
    xy = np.stack([pts[..., 0] * size, (1.0 - pts[..., 1]) * size], axis=-1)  # (instances, m, 2)
    hw = np.repeat(np.stack([s.widths for s in strokes]) * 0.5, len(sizes), axis=0).ravel()
    op = np.repeat(np.stack([s.opacity for s in strokes]), len(sizes), axis=0).ravel()
    if m == 1:
        return xy.reshape(-1, 2), hw, op, np.zeros(n_inst), np.ones(n_inst, np.int64)
    seg = np.linalg.norm(np.diff(xy, axis=1), axis=2)
    pieces = np.maximum(np.ceil(seg / _PIECE).astype(np.int64), 1)
    # Parameter of every point: segment i, fraction f in [0, 1); and a last one per instance, at f = 1 on
    # its last segment.
    ends = np.ones((n_inst, 1), np.int64)
    per = np.concatenate([pieces, ends], axis=1).ravel()
    start = np.concatenate([np.arange(m - 1), [m - 2]])[None, :] + m * np.arange(n_inst)[:, None]
    i = np.repeat(start.ravel(), per)
    f = (np.arange(len(i)) - np.repeat(np.cumsum(per) - per, per)) / np.repeat(per, per)
    f[np.cumsum(pieces.sum(axis=1) + 1) - 1] = 1.0

    def lerp(a: np.ndarray) -> np.ndarray:
        fa = f.reshape((-1,) + (1,) * (a.ndim - 1))
        return a[i] + fa * (a[i + 1] - a[i])

    counts = pieces.sum(axis=1) + 1
    arc = np.concatenate([np.zeros((n_inst, 1)), np.cumsum(seg, axis=1)], axis=1)
    total = np.repeat(arc[:, -1], counts)
    along = lerp(arc.ravel()) / np.where(total > 0, total, 1.0)
    if not np.all(total > 0):  # a stroke of no length: the fraction by point
        by_point = np.concatenate([np.linspace(0.0, 1.0, c) for c in counts])
        along = np.where(total > 0, along, by_point)
    return lerp(xy.reshape(-1, 2)), lerp(hw), lerp(op), along, counts


def _pairs(
    xy: np.ndarray, hw: np.ndarray, sa: np.ndarray, sb: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(pixel, segment) pairs that hold every pixel a segment can reach: those in the segment's box, grown
    by the half width and a pixel, whose centre lies nearer the segment's line than the half width and
    half a pixel's diagonal (see _segment_field), found row by row. Segment j runs from point sa[j] to
    sb[j] (the same point for a dot). Returns segment index, pixel x, pixel y.
    """
    a, b = xy[sa], xy[sb]
    r = np.maximum(hw[sa], hw[sb]) + 1.0
    lo = np.floor(np.minimum(a, b) - r[:, None]).astype(np.int64)
    hi = np.ceil(np.maximum(a, b) + r[:, None]).astype(np.int64)
    rows = hi[:, 1] - lo[:, 1]
    sr = np.repeat(np.arange(len(a)), rows)  # (segment, row) pairs
    y = lo[sr, 1] + np.arange(len(sr)) - np.repeat(np.cumsum(rows) - rows, rows)
    # The band |n.(p - a)| < reach about the segment's line, on the row's pixel centres: an interval in x
    # (a hundredth of a pixel wider, against rounding).
    reach = (r - 1.0 + 0.72)[sr]
    d = b - a
    ln = np.hypot(d[:, 0], d[:, 1])
    nx = -d[:, 1] / np.where(ln > 0, ln, 1.0)
    ny = d[:, 0] / np.where(ln > 0, ln, 1.0)
    slanted = np.abs(nx[sr]) > 1e-6
    nxs = np.where(slanted, nx[sr], 1.0)
    mid = (nx * a[:, 0] + ny * a[:, 1])[sr] - ny[sr] * (y + 0.5)  # nx * x of the line's point on the row
    e1, e2 = (mid - reach) / nxs, (mid + reach) / nxs
    x0 = np.where(slanted, np.maximum(lo[sr, 0], np.ceil(np.minimum(e1, e2) - 0.51)), lo[sr, 0])
    x1 = np.where(slanted, np.minimum(hi[sr, 0], np.floor(np.maximum(e1, e2) - 0.49) + 1), hi[sr, 0])
    x0 = x0.astype(np.int64)
    cols = np.maximum(x1.astype(np.int64) - x0, 0)
    seg = np.repeat(sr, cols)
    px = np.repeat(x0, cols) + np.arange(len(seg)) - np.repeat(np.cumsum(cols) - cols, cols)
    return seg, px, np.repeat(y, cols)


def _area(u: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Area of the unit pixel square on the side n.x <= u of a line through it (x from the pixel centre),
    where a >= b are the absolute components of the unit normal n.
    """
    h, e = 0.5 * (a + b), 0.5 * (a - b)
    au = np.abs(u)
    lin = 0.5 + u / a
    q = np.square(np.maximum(h - au, 0.0)) / np.maximum(2.0 * a * b, 1e-12)
    corner = np.where(u > 0, 1.0 - q, q)
    return np.where(au <= e, lin, np.where(au >= h, (u > 0).astype(u.dtype), corner))


def _segment_field(
    x: np.ndarray,
    y: np.ndarray,
    xy: np.ndarray,
    hw: np.ndarray,
    op: np.ndarray,
    along: np.ndarray,
    sa: np.ndarray,
    sb: np.ndarray,
    seg: np.ndarray,
    image: np.ndarray | None,
) -> tuple[np.ndarray, np.ndarray]:
    """The ink that segment `seg` (from point sa[seg] to sb[seg]) leaves in the pixel centred at (x, y):
    coverage times opacity (times the stroke image where given). Returns the pairs that get any (a boolean
    mask) and their ink; the others get none.
    """
    d = xy[sb] - xy[sa]
    l2 = (d * d).sum(axis=1)
    ln = np.sqrt(np.where(l2 > 0, l2, 1.0))
    sx, sy, sl2 = d[seg, 0], d[seg, 1], l2[seg]
    ia, ib = sa[seg], sb[seg]
    rx, ry = x - xy[ia, 0], y - xy[ia, 1]
    tr = (rx * sx + ry * sy) / np.where(sl2 > 0, sl2, 1.0)
    t = np.clip(tr, 0.0, 1.0)
    ex, ey = rx - t * sx, ry - t * sy
    dist = np.hypot(ex, ey)
    h = hw[ia] + t * (hw[ib] - hw[ia])
    near = dist < h + 0.71  # farther than half a pixel's diagonal beyond the edge: no ink
    # From here on only the pairs near the stroke (most of the boxes' pixels are not).
    keep = np.flatnonzero(near)
    seg, ia, ib, sx, sy, sl2, tr, t, ex, ey, dist, h = (
        v[keep] for v in (seg, ia, ib, sx, sy, sl2, tr, t, ex, ey, dist, h)
    )
    cov = np.zeros_like(dist)
    inner = (sl2 > 0) & (tr > 0) & (tr < 1)
    cap = ~inner
    if inner.any():
        # Inside the segment the edges are the two lines at +-h along its normal.
        nx, ny = -d[:, 1] / ln, d[:, 0] / ln
        a, b = np.maximum(np.abs(nx), np.abs(ny)), np.minimum(np.abs(nx), np.abs(ny))
        si = seg[inner]
        c = nx[si] * ex[inner] + ny[si] * ey[inner]
        hi = h[inner]
        cov[inner] = _area(hi - c, a[si], b[si]) - _area(-hi - c, a[si], b[si])
    if cap.any():
        # Past its ends, the round cap's tangent line; a cap is a disc, so never more ink than its area
        # (thin tapered ends fit inside one pixel).
        dc = np.maximum(dist[cap], 1e-9)
        ax, ay = np.abs(ex[cap]) / dc, np.abs(ey[cap]) / dc
        hc = h[cap]
        cov[cap] = np.minimum(_area(hc - dist[cap], np.maximum(ax, ay), np.minimum(ax, ay)), np.pi * hc * hc)
    ink = cov * (op[ia] + t * (op[ib] - op[ia]))
    if image is not None:
        u = along[ia] + t * (along[ib] - along[ia])
        side = np.where(inner, (sx * ey - sy * ex) / ln[seg], 0.0)  # image rows run across the path
        ink = ink * _bilinear(image, u, 0.5 + 0.5 * side / np.maximum(h, 1e-6))
    return near, ink


def _bilinear(img: np.ndarray, u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Img sampled at u (columns, 0..1) and v (rows, 0..1), clamped at the borders."""
    hgt, wid = img.shape
    x = np.clip(u * (wid - 1), 0, wid - 1)
    y = np.clip(v * (hgt - 1), 0, hgt - 1)
    x0 = np.minimum(x.astype(np.int64), wid - 2)
    y0 = np.minimum(y.astype(np.int64), hgt - 2)
    fx, fy = x - x0, y - y0
    top = img[y0, x0] * (1 - fx) + img[y0, x0 + 1] * fx
    bot = img[y0 + 1, x0] * (1 - fx) + img[y0 + 1, x0 + 1] * fx
    return top * (1 - fy) + bot * fy


def _grain(index: np.ndarray, seed: int) -> np.ndarray:
    """A per-stroke, per-texel hash in [0, 1): chalk's broken texture, the same wherever the tile repeats."""
    h = index.astype(np.uint64) * np.uint64(2654435761) ^ np.uint64((seed * 83492791) & 0xFFFFFFFF)
    h &= np.uint64(0xFFFFFFFF)
    h ^= h >> np.uint64(15)
    h = (h * np.uint64(2246822519)) & np.uint64(0xFFFFFFFF)
    h ^= h >> np.uint64(13)
    return (h.astype(np.float64) / 2.0**32).astype(np.float32)


def coverage(stroke: Stroke, size: int, grain: float = 0.0, image: np.ndarray | None = None) -> Patch:
    """Anti-aliased coverage of a stroke on a size x size toroidal tile (`image`: see stroke_image)."""
    return coverages([stroke], (size,), grain, image)[0][0]


def coverages(
    strokes: Sequence[Stroke], sizes: Sequence[int], grain: float = 0.0, image: np.ndarray | None = None
) -> list[list[Patch]]:
    """coverage() of several strokes at several sizes (per stroke, per size), in one pass over all their
    pixels (the cost of a stroke is mostly per call, not per pixel). Every stroke's patches are the same
    as coverage() gives it alone: the work is elementwise, each (stroke, size) kept apart.
    """
    if not strokes:
        return []
    if len({len(s.points) for s in strokes}) > 1:
        # One point count per pass (the generator's strokes all have the same).
        return [coverages([s], sizes, grain, image)[0] for s in strokes]
    xy, hw, op, along, counts = outlines(strokes, sizes)
    n_inst = len(counts)
    first = np.cumsum(counts) - counts  # each instance's first point in the joined arrays
    if len(strokes[0].points) == 1:  # dots: one point and one "segment" each
        sa = sb = first
        inst = np.arange(n_inst)
    else:
        sa = np.delete(np.arange(int(counts.sum())), first + counts - 1)  # every point but each last
        sb = sa + 1
        inst = np.repeat(np.arange(n_inst), counts - 1)
    seg, px, py = _pairs(xy, hw, sa, sb)
    near, ink = _segment_field(px + 0.5, py + 0.5, xy, hw, op, along, sa, sb, seg, image)
    seg, px, py = seg[near], px[near], py[near]
    # Pairs to pixels of the tile: each pixel as dark as its darkest segment; strokes that overlap
    # themselves through the wrap meet in the same pixel. Instances are kept apart by an offset each.
    size = np.tile(np.asarray(sizes, np.int64), len(strokes))
    base = np.cumsum(size * size) - size * size
    lv = inst[seg]
    sz = size[lv]
    flat = (py % sz) * sz + (px % sz) + base[lv]
    order = np.argsort(flat, kind="stable")
    flat = flat[order]
    starts = np.flatnonzero(np.r_[True, flat[1:] != flat[:-1]])
    alpha = np.maximum.reduceat(ink[order], starts).astype(np.float32)
    flat = flat[starts]
    cut = np.searchsorted(flat, base[1:])
    out: list[list[Patch]] = [[] for _ in strokes]
    parts = zip(size, base, np.split(flat, cut), np.split(alpha, cut), strict=True)
    for k, (s, b, idx, a) in enumerate(parts):
        stroke = strokes[k // len(sizes)]
        index = idx - b
        if grain > 0:
            # A Python float, whatever the caller passed: a numpy float64 would promote the product to
            # double precision and round differently (the images must not depend on the caller).
            a = a * (1.0 - float(grain) * _grain(index, stroke.order + 1))
        nz = a > 0
        out[k // len(sizes)].append(Patch(index[nz], a[nz], int(s)))
    return out


def composite(values: np.ndarray, alpha: np.ndarray, ink: np.ndarray, mode: str) -> np.ndarray:
    """New pixel values after one stroke; values (..., C) with 1 = paper, ink (C,).

    `ink`: overlapping strokes darken (multiply, 1 - (1 - a)(1 - b) for black ink). `chalk`: overlap does
    not darken beyond the darker stroke (min, i.e. max of darkness). Both never lighten a pixel, which is
    what makes the tone sequence nest.
    """
    stroke = 1.0 - alpha[..., None] * (1.0 - ink)
    if mode == "ink":
        return values * stroke
    if mode == "chalk":
        return np.minimum(values, stroke)
    raise ValueError(f"unknown compositing mode {mode!r} (choose from {', '.join(MODES)})")


def alpha_at(patch: Patch, index: np.ndarray) -> np.ndarray:
    """The patch's coverage at flat pixel indices, 0 where it has none (its indices are increasing)."""
    if len(patch.index) == 0:
        return np.zeros(len(index), np.float32)
    pos = np.minimum(np.searchsorted(patch.index, index), len(patch.index) - 1)
    return np.where(patch.index[pos] == index, patch.alpha[pos], np.float32(0.0))


def drawn_on(longer: Patch, shorter: Patch, mode: str) -> Patch:
    """The coverage that draws a stroke on from `shorter` (its earlier prefix, already composited) to
    `longer`: composited after the shorter one, it leaves what the longer alone would, so the strokes'
    edges are not inked twice (exactly for black ink; for ink colours approximately; chalk does not
    darken overlaps, so there it is the longer coverage itself).
    """
    if mode == "chalk":
        return longer
    before = alpha_at(shorter, longer.index)
    alpha = np.where(before < 1.0, (longer.alpha - before) / np.maximum(1.0 - before, 1e-12), 0.0)
    return Patch(longer.index, np.clip(alpha, 0.0, 1.0).astype(np.float32), longer.size)


def luma(values: np.ndarray) -> np.ndarray:
    """Lightness of (..., C) values: the value itself for grey, Rec. 709 weights for RGB."""
    if values.shape[-1] == 1:
        return values[..., 0]
    return values @ LUMA.astype(values.dtype)


class Canvas:
    """One resolution level of a TAM under construction (float values, 1 = paper)."""

    def __init__(self, size: int, channels: int, mode: str, light: np.ndarray | None = None) -> None:
        """`light`: a (size, size) float32 array of ones to keep the luma in (a view into a larger one)."""
        if mode not in MODES:
            raise ValueError(f"unknown compositing mode {mode!r} (choose from {', '.join(MODES)})")
        self.size = size
        self.mode = mode
        self.values = np.ones((size, size, channels), np.float32)
        # Luma, kept in step for scoring.
        self.light = np.ones((size, size), np.float32) if light is None else light
        self.darkness_sum = 0.0

    @property
    def darkness(self) -> float:
        return self.darkness_sum / (self.size * self.size)

    def trial(self, patch: Patch, ink: np.ndarray) -> tuple[float, np.ndarray, np.ndarray]:
        """Darkness the stroke would add, with the new values and luma of its patch."""
        new = composite(
            self.values.reshape(-1, self.values.shape[-1])[patch.index], patch.alpha, ink, self.mode
        )
        new_light = luma(new)
        gain = float((self.light.reshape(-1)[patch.index] - new_light).sum()) / (self.size * self.size)
        return gain, new, new_light

    def commit(self, patch: Patch, new: np.ndarray, new_light: np.ndarray, gain: float) -> None:
        self.values.reshape(-1, self.values.shape[-1])[patch.index] = new
        self.light.reshape(-1)[patch.index] = new_light
        self.darkness_sum += gain * self.size * self.size

    def snapshot(self) -> np.ndarray:
        """The level as stored: uint8, 255 = paper; (s, s) grey or (s, s, 3) RGB."""
        img = np.clip(self.values, 0, 1)
        img *= 255  # in place: at 1024 px a level is a million values, snapshotted once per column
        img = np.rint(img, out=img).astype(np.uint8)
        return img[..., 0] if img.shape[-1] == 1 else img
