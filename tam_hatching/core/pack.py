"""Packing a TAM for the three rendering schemes, and what each costs in GPU memory.

- volume (Webb et al. 2002, Section 3.1): per level a stack of tone slices, tone being the third texture
  axis. Layout `paper` interleaves tones across levels as the paper had to; `full` keeps every tone at
  every level, which 2002 hardware could not (mipmapping shrank the tone axis with the spatial ones).
- thresholds (Section 3.2): per texel a piecewise-constant transfer function, at most one transition per
  tone bin, in 4 RGBA8 textures per level.
- six-tone (Praun et al. 2001): six tones in the RGB channels of two textures per level.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from .raster import LUMA
from .tam import Tam, darkness

LAYOUTS = ("full", "paper")
MAX_BINS = 7
BIN_POWER = 1.5  # > 1: bins narrow toward the dark end, where strokes crowd
_FILL_ROUNDS = 4  # texels an empty bin's position is borrowed across
EDGE_SAMPLES = 33  # darkness samples of the lookup tones of magnified strokes (0, 1/32, ..., 1)
EDGE_POINTS = 1 << 14  # places in the tile those tones are measured at
EDGE_TAP = 0.35  # texels: the offset of the four taps a magnified lookup averages
EDGE_INK = 0.5  # the blend of the taps is cut to solid ink from this level


def grey_stack(tam: Tam, level: int) -> np.ndarray:
    """(T, s, s) uint8 lightness of a level; colour TAMs by Rec. 709 luma."""
    img = tam.images[level]
    if not tam.is_color:
        return img
    return np.rint(img.astype(np.float64) @ LUMA).clip(0, 255).astype(np.uint8)


@dataclass(frozen=True)
class VolumePack:
    layout: str
    levels: list[np.ndarray]  # per level (T_l, s, s, C) uint8, C = 1 grey or 3 RGB; 255 = paper
    tones: list[np.ndarray]  # per level (T_l,) target darkness of each slice
    achieved: list[np.ndarray]  # per level (T_l,) measured darkness of each slice

    @property
    def gpu_bytes(self) -> int:
        # RGB has no 8-bit three-channel GPU format: it sits as RGBA8.
        return sum(v.shape[0] * v.shape[1] * v.shape[2] * (1 if v.shape[3] == 1 else 4) for v in self.levels)


def paper_columns(n_tones: int, level: int) -> np.ndarray:
    """Column indices of the `paper` layout at a level: 1-based j with j = 2^level (mod 2^(level+1))."""
    j = np.arange(1, n_tones + 1)
    return np.nonzero(j % (2 ** (level + 1)) == 2**level)[0]


def paper_layout_error(n_tones: int, n_levels: int) -> str | None:
    """Why the `paper` layout cannot hold a TAM, or None. It interleaves tones across levels as a mip chain
    halves the tone axis: level l holds columns j = 2^l (mod 2^(l+1)), so only 2^k - 1 tones (k >= the
    level count) give every level its share and keep the darkest column (with k > L the columns that are
    multiples of 2^L would sit on levels beyond the coarsest, as in the paper's full mip chain).
    """
    k = (n_tones + 1).bit_length() - 1
    if n_tones + 1 != 1 << k or k < n_levels:
        need = 2**n_levels - 1
        return (
            f"the paper layout needs 2^k - 1 tones with k >= {n_levels} (the level count): {need}, "
            f"{2 * need + 1}, ...; this TAM has {n_tones}, and the layout would drop columns"
        )
    return None


def volume(tam: Tam, layout: str = "full") -> VolumePack:
    if layout not in LAYOUTS:
        raise ValueError(f"unknown volume layout {layout!r} (choose from {', '.join(LAYOUTS)})")
    achieved = tam.achieved
    levels, tones, ach = [], [], []
    if layout == "paper" and (why := paper_layout_error(len(tam.tones), len(tam.sizes))):
        raise ValueError(why)
    for lv, img in enumerate(tam.images):
        cols = np.arange(len(tam.tones)) if layout == "full" else paper_columns(len(tam.tones), lv)
        stack = img[cols]
        levels.append(np.ascontiguousarray(stack if tam.is_color else stack[..., None]))
        tones.append(tam.tones[cols])
        ach.append(achieved[lv, cols])
    return VolumePack(layout, levels, tones, ach)


@dataclass(frozen=True)
class ThresholdPack:
    levels: list[np.ndarray]  # per level (4, s, s, 4) uint8: x0-3 | x4-6, modulation | h0-3 | h4-6, splotch
    bin_edges: np.ndarray  # (bins + 1,) darkness
    edge_tones: np.ndarray  # (levels, EDGE_SAMPLES) float32: see edge_tones

    @property
    def gpu_bytes(self) -> int:
        return sum(v.size for v in self.levels)


def bin_edges(bins: int = MAX_BINS, power: float = BIN_POWER) -> np.ndarray:
    if not 1 <= bins <= MAX_BINS:
        raise ValueError(f"between 1 and {MAX_BINS} threshold bins, got {bins}")
    return 1.0 - (1.0 - np.linspace(0.0, 1.0, bins + 1)) ** power


def level_tones(dark: np.ndarray) -> np.ndarray:
    """(T,) measured darkness of a level's columns from (T, s, s) integer darkness 0-255 (never falling)."""
    return np.maximum.accumulate(dark.reshape(len(dark), -1).mean(axis=1) / 255.0)


def transition_tones(tones: np.ndarray) -> np.ndarray:
    """Where a texel takes column j's darkness: midway from the previous column's tone (0 before the first).

    At each column's own tone the transfer function then equals that column exactly.
    """
    return 0.5 * (np.concatenate([[0.0], tones[:-1]]) + tones)


def thresholds(tam: Tam, seed: int = 0, bins: int = MAX_BINS, power: float = BIN_POWER) -> ThresholdPack:
    """Per texel, at most one transition per tone bin: the bin's heights summed, its position one of its
    transitions, drawn at random (seeded) with odds proportional to height, so the larger step wins most
    often and bin boundaries come out rough rather than banded.
    """
    edges = bin_edges(bins, power)
    rng = np.random.default_rng(seed)
    levels = []
    for lv, size in enumerate(tam.sizes):
        dark = 255 - grey_stack(tam, lv).astype(np.int16)  # (T, s, s) integer darkness
        # Transitions sit between the columns' measured tones, as the volume's slices do, so both schemes
        # render a column at the same tone.
        mids = transition_tones(level_tones(dark))
        xq = np.clip(np.rint(mids * 255), 1, 255).astype(np.uint8)  # 0 would ink blank paper at tone 0
        col_bin = np.clip(np.searchsorted(edges, mids, side="right") - 1, 0, bins - 1)
        steps = dark.copy()  # >= 0: TAM images nest (np.diff's prepend would widen it to int64)
        steps[1:] -= dark[:-1]
        if steps.min() < 0:
            raise ValueError(f"level {size}: a texel gets lighter toward darker tones (TAM does not nest)")
        x = np.zeros((MAX_BINS, size, size), np.uint8)
        h = np.zeros((MAX_BINS, size, size), np.uint8)
        for b in range(bins):
            cols = np.nonzero(col_bin == b)[0]
            if len(cols) == 0:
                continue
            cum = np.cumsum(steps[cols], axis=0)  # (k, s, s)
            total = cum[-1]
            u = rng.random((size, size)) * total
            pick = np.argmax(cum > u[None], axis=0)  # first column whose running height passes u
            x[b] = np.where(total > 0, xq[cols][pick], 0)
            h[b] = total.astype(np.uint8)
        x = _fill_empty_positions(x, h > 0, edges)
        full = np.full((size, size), 255, np.uint8)  # modulation and splotch masks: everywhere
        tex = np.stack(
            [
                np.stack([x[0], x[1], x[2], x[3]], axis=-1),
                np.stack([x[4], x[5], x[6], full], axis=-1),
                np.stack([h[0], h[1], h[2], h[3]], axis=-1),
                np.stack([h[4], h[5], h[6], full], axis=-1),
            ]
        )
        levels.append(tex)
    return ThresholdPack(levels, edges, np.stack([edge_tones(lv, seed) for lv in levels]))


def _fill_empty_positions(x: np.ndarray, valid: np.ndarray, edges: np.ndarray) -> np.ndarray:
    """Give each empty bin (height 0) the mean position of its nearest non-empty neighbours in that bin.

    The texel itself is unchanged (its height is 0), but the GPU blends positions bilinearly before the
    comparison: blended with a neighbour's real transition, any stand-in far from it would pull that
    transition late and lighten the tone. The paper counts on blended positions differing by at most a bin
    width. Texels with no transition within reach get their bin's centre.
    """
    filled = np.where(valid, x, 0).astype(np.float64)
    have = valid.copy()
    for _ in range(_FILL_ROUNDS):
        acc = np.zeros_like(filled)
        cnt = np.zeros_like(filled)
        for dy in (-1, 0, 1):
            for dx in (-1, 0, 1):
                acc += np.roll(filled * have, (dy, dx), axis=(1, 2))
                cnt += np.roll(have, (dy, dx), axis=(1, 2))
        grow = ~have & (cnt > 0)
        filled = np.where(grow, acc / np.maximum(cnt, 1), filled)
        have |= grow
    centre = np.full(len(x), 255.0)  # bins beyond the bin count stay empty everywhere
    centre[: len(edges) - 1] = 255.0 * (edges[:-1] + edges[1:]) / 2.0
    filled = np.where(have, filled, centre[:, None, None])
    return np.where(valid, x, np.clip(np.rint(filled), 1, 255)).astype(np.uint8)


def _positions_heights(level: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(s, s, 7) float32 transition positions and heights of a packed level, in [0, 1]."""
    x = np.concatenate([level[0], level[1][..., :3]], axis=-1).astype(np.float32) / 255.0
    h = np.concatenate([level[2], level[3][..., :3]], axis=-1).astype(np.float32) / 255.0
    return x, h


def edge_tones(
    level: np.ndarray, seed: int = 0, samples: int = EDGE_SAMPLES, points: int = EDGE_POINTS
) -> np.ndarray:
    """(samples,) float32: for darkness d = k / (samples - 1), the darkness a level of a threshold pack is
    looked up at when it is magnified (texels larger than pixels), so that its strokes, cut at EDGE_INK,
    cover d's share of the tile (what one texel per pixel shows at d).

    Magnified, the GPU's bilinear blend of a thin stroke's texels is a soft grey ramp several pixels wide:
    the shader draws ink solid where the blend (`magnified_ink`) passes EDGE_INK, with a ramp of about a
    pixel (the outline of the stroke, as a pen line has).  Cut so, sparse strokes lose a little ink and
    dense ones close their gaps; looking up a slightly different tone puts it right.  A fixed cut and a
    lookup tone that rises with d keep ink rising with darkness, pixel by pixel, as the TAM does.
    Measured at `points` seeded random places in the tile.
    """
    x, h = _positions_heights(level)
    # A texel's heights add up to its darkest darkness, at most 1, so no sum below is clamped: a point's
    # blend rises step by step through its taps' transitions, and passes EDGE_INK at one of them.
    taps = [(_bilinear(x, q), _bilinear(h, q) / 4.0) for q in _tap_points(level.shape[1], seed, points)]
    xs = np.concatenate([t[0] for t in taps], axis=1)
    order = np.argsort(xs, axis=1)
    xs = np.take_along_axis(xs, order, axis=1)
    rise = np.cumsum(np.take_along_axis(np.concatenate([t[1] for t in taps], axis=1), order, axis=1), axis=1)
    passes = rise[:, -1] > EDGE_INK
    at = np.take_along_axis(xs, np.argmax(rise > EDGE_INK, axis=1)[:, None], axis=1)[passes, 0]
    cut = np.cumsum(np.bincount(_first_level(at), minlength=256)) / len(xs)
    share = np.cumsum(np.bincount(_first_level(x).ravel(), h.ravel(), 256)) / (x.shape[0] * x.shape[1])
    return _matching_tones(np.arange(256) / 255.0, cut, share, samples)


def tone_knots(tones: np.ndarray) -> np.ndarray:
    """(T + 1,) the darkness of a volume level's blank paper slice and of its T slices (measured: `tones`),
    as its tone lookup goes through them: never falling, strictly rising (equal neighbours would be
    ambiguous to interpolate between).
    """
    t = np.maximum.accumulate(np.clip(np.asarray(tones, np.float64), 0.0, 1.0))
    return np.concatenate([[0.0], t]) + np.arange(len(t) + 1) * 1e-9


def volume_edge_tones(
    light: np.ndarray, seed: int = 0, samples: int = EDGE_SAMPLES, points: int = EDGE_POINTS
) -> np.ndarray:
    """As `edge_tones`, for a level of a grey volume: (T, s, s) uint8 lightness slices, blended along the
    tone axis as the shader's tone lookup does (`tone_knots`, blank paper at darkness 0).

    TAMs nest, so a point's blend only rises along the tone axis: it is cut from the one place where it
    passes EDGE_INK (measured once per point, not at every lookup darkness).
    """
    texels = np.ascontiguousarray(np.moveaxis(light, 0, -1))  # (s, s, T) uint8: a texel's slices together
    light_at = sum(_bilinear(texels, q) for q in _tap_points(light.shape[1], seed, points)) / 4.0
    blend = np.concatenate([np.zeros((points, 1), np.float32), 1.0 - light_at / 255.0], axis=1)  # paper slice
    blend = np.maximum.accumulate(blend, axis=1)
    above = blend > EDGE_INK
    passes = above[:, -1]
    j = np.argmax(above, axis=1)[passes]
    b0, b1 = blend[passes, j - 1], blend[passes, j]
    crossings = np.sort(j - 1 + (EDGE_INK - b0) / (b1 - b0))  # in slices (0: paper)
    slice_dark = darkness(light, False)
    knots = tone_knots(slice_dark)
    grid = np.linspace(0.0, 1.0, 257)
    cut = np.searchsorted(crossings, np.interp(grid, knots, np.arange(len(knots)))) / points
    share = np.interp(grid, knots, np.concatenate([[0.0], slice_dark]))
    return _matching_tones(grid, cut, share, samples)


def _first_level(x: np.ndarray) -> np.ndarray:
    """The first of the darknesses 0, 1/255, ... 1 at which a transition at x has happened (x <= it)."""
    return np.clip(np.ceil(x * 255.0 - 1e-3), 0, 255).astype(np.int64)


def _matching_tones(grid: np.ndarray, cut: np.ndarray, share: np.ndarray, samples: int) -> np.ndarray:
    """For d = k / (samples - 1): the lookup darkness on `grid` whose cut share (rising with it) equals
    the share at d.
    """
    target = np.interp(np.linspace(0.0, 1.0, samples), grid, share)
    rising = np.maximum.accumulate(cut) + np.arange(len(cut)) * 1e-9
    return np.clip(np.interp(target, rising, grid), 0.0, 1.0).astype(np.float32)


def magnified_ink(level: np.ndarray, tone: float, points: np.ndarray) -> np.ndarray:
    """(n,) ink the threshold shader blends at (n, 2) points (x, y in texels, 0 at the first texel's
    centre) where the level is magnified: four bilinear lookups EDGE_TAP texels apart, diagonally,
    each compared with the tone and clamped, averaged: before the cut at EDGE_INK.
    """
    x, h = _positions_heights(level)
    p = np.asarray(points, np.float64)
    inks = [
        np.clip((_bilinear(h, p + o) * (_bilinear(x, p + o) <= tone)).sum(axis=-1), 0, 1)
        for o in _TAP_OFFSETS
    ]
    return np.mean(inks, axis=0)


_TAP_OFFSETS = [np.array(o) * EDGE_TAP for o in ((1, 1), (-1, -1), (1, -1), (-1, 1))]


def _tap_points(size: int, seed: int, points: int) -> list[np.ndarray]:
    """The four taps' (points, 2) texel coordinates around seeded random places in a size^2 tile."""
    p = np.random.default_rng(seed).random((points, 2)) * size - 0.5  # texel-centre coordinates (the GPU's)
    return [p + o for o in _TAP_OFFSETS]


def _bilinear(a: np.ndarray, p: np.ndarray) -> np.ndarray:
    """(n, C) values of an (s, s, C) tile blended as the GPU filters it at (n, 2) texel-centre points
    (x, y), wrapped.
    """
    s = a.shape[0]
    i0 = np.floor(p).astype(np.int64)
    f = (p - i0).astype(np.float32)
    i0 %= s
    i1 = (i0 + 1) % s
    fx, fy = f[:, :1], f[:, 1:]
    top = a[i0[:, 1], i0[:, 0]] * (1 - fx) + a[i0[:, 1], i1[:, 0]] * fx
    bottom = a[i1[:, 1], i0[:, 0]] * (1 - fx) + a[i1[:, 1], i1[:, 0]] * fx
    return top * (1 - fy) + bottom * fy


def evaluate_thresholds(level: np.ndarray, tone: float | np.ndarray) -> np.ndarray:
    """Darkness the threshold shader computes at texel centres: sum of heights whose position <= tone.

    `tone` is a scalar or an (s, s) array (per-pixel tone, as with a modulation texture).
    """
    x, h = _positions_heights(level)
    d = np.asarray(tone, np.float32)[..., None] if np.ndim(tone) else np.float32(tone)
    return (h * (d >= x)).sum(axis=-1)


@dataclass(frozen=True)
class SixPack:
    levels: list[np.ndarray]  # per level (2, s, s, 3) uint8, 255 = paper: tones 0-2 | tones 3-5
    tones: np.ndarray  # (6,) target darkness of the six columns
    columns: np.ndarray  # (6,) which TAM columns they are

    @property
    def gpu_bytes(self) -> int:
        return sum(v.shape[0] * v.shape[1] * v.shape[2] * 4 for v in self.levels)  # RGB sits as RGBA8


def six_tone(tam: Tam) -> SixPack:
    """Six columns spread evenly up to the darkest, as Praun et al. 2001 rendered (paper white below)."""
    n = len(tam.tones)
    if n < 6:
        raise ValueError(f"the six-tone scheme needs at least 6 tones, this TAM has {n}")
    wanted = tam.tones[-1] * np.arange(1, 7) / 6.0
    cols = np.abs(tam.tones[None, :] - wanted[:, None]).argmin(axis=1)
    for i in range(1, 6):  # keep them distinct and increasing when tones are sparse
        cols[i] = max(cols[i], cols[i - 1] + 1)
    cols = np.minimum(cols, n - 6 + np.arange(6))
    levels = []
    for lv in range(len(tam.sizes)):
        g = grey_stack(tam, lv)[cols]  # (6, s, s)
        levels.append(np.stack([np.moveaxis(g[0:3], 0, -1), np.moveaxis(g[3:6], 0, -1)]))
    return SixPack(levels, tam.tones[cols], cols)


def memory(sizes: Sequence[int], n_tones: int, color: bool = False) -> list[tuple[str, int]]:
    """Bytes each packing of a TAM of this shape takes on the GPU, one texture per level and no mip chains
    (the shaders choose levels themselves), as the packs' gpu_bytes count them: known before the TAM is
    generated, so a size can be chosen by its cost.
    """
    area = [int(s) * int(s) for s in sizes]
    texel = 4 if color else 1  # RGB sits as RGBA8
    rows = [("volume (full)", n_tones * sum(area) * texel)]
    if paper_layout_error(n_tones, len(sizes)) is None:
        slices = sum(len(paper_columns(n_tones, lv)) * a for lv, a in enumerate(area))
        rows.append(("volume (paper)", slices * texel))
    rows.append((f"thresholds ({MAX_BINS} bins)", 16 * sum(area)))  # four RGBA8 textures
    if n_tones >= 6:
        rows.append(("six-tone", 8 * sum(area)))  # two RGB images, as RGBA8
    return rows


def memory_table(tam: Tam) -> list[tuple[str, int]]:
    return memory(tam.sizes, len(tam.tones), tam.is_color)


def memory_text(sizes: Sequence[int], n_tones: int, color: bool = False) -> str:
    """One short line for the interface, the two schemes that take most: e.g. '5.6 MB volume, 1.4 MB
    thresholds'.
    """
    rows = dict(memory(sizes, n_tones, color))
    volume_mb, thresholds_mb = rows["volume (full)"] / 1e6, rows[f"thresholds ({MAX_BINS} bins)"] / 1e6
    return f"{volume_mb:.1f} MB volume, {thresholds_mb:.1f} MB thresholds"


@dataclass(frozen=True)
class AtlasLevel:
    """One level of the volume scheme as a 2D atlas, for renderers without 3D textures (shader nodes).

    Tile 0 is blank paper, tile k > 0 is slice k - 1 of the level; tile k sits at column k % cols and row
    k // cols counted from the bottom. Every tile has a one-texel wrapped border, so bilinear filtering
    inside a tile still wraps: a tile-space point t in [0, 1)^2 of tile k is at pixel
    (col * (size + 2) + 1 + t.x * size, row * (size + 2) + 1 + t.y * size).
    """

    size: int
    cols: int
    rows: int
    image: np.ndarray  # (rows * (size + 2), cols * (size + 2), C) uint8, row 0 = bottom (v = 0), 255 = paper
    tones: np.ndarray  # (T,) measured darkness of slices 1..T (tile 0, paper, has darkness 0)

    @property
    def tiles(self) -> int:
        return len(self.tones) + 1


def volume_atlas(tam: Tam, layout: str = "full") -> list[AtlasLevel]:
    """Per level an atlas of all tone slices (after ``volume``), with measured slice darkness."""
    vp = volume(tam, layout)
    out = []
    for stack in vp.levels:
        n, s = stack.shape[0] + 1, stack.shape[1]
        cols = int(np.ceil(np.sqrt(n)))
        rows = int(np.ceil(n / cols))
        tiles = np.concatenate([np.full((1, *stack.shape[1:]), 255, np.uint8), stack])
        # TAM row 0 is the top of the tile (v = 1); the atlas counts rows from the bottom.
        tiles = np.pad(tiles[:, ::-1], ((0, 0), (1, 1), (1, 1), (0, 0)), mode="wrap")
        p = s + 2
        image = np.full((rows * p, cols * p, stack.shape[3]), 255, np.uint8)
        for k in range(n):
            r, c = divmod(k, cols)
            image[r * p : (r + 1) * p, c * p : (c + 1) * p] = tiles[k]
        v = stack.astype(np.float64) / 255.0
        light = v[..., 0] if v.shape[-1] == 1 else v[..., :3] @ LUMA
        out.append(AtlasLevel(s, cols, rows, image, 1.0 - light.mean(axis=(1, 2))))
    return out
