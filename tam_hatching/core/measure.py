"""Measurements of a TAM (nesting, tone table, spacing, crispness, threshold reconstruction, memory) and of
rendered images (mid-grey share, repetition, stroke width).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from . import pack
from .tam import Tam, tone_tolerance

# The paper's figures (Webb et al. 2002, Section 5), for the memory table.
PAPER_BYTES = {
    "six-tone": 800_000,
    "volume": 15_000_000,
    "volume with alpha": 20_000_000,
    "thresholds": 1_800_000,
}


def tone_nesting_violations(tam: Tam) -> list[tuple[int, int]]:
    """(level, column) pairs where some pixel is lighter than in the previous (lighter) column."""
    bad = []
    for lv, img in enumerate(tam.images):
        lighter = (img[1:].astype(np.int16) - img[:-1]) > 0
        for j in np.nonzero(lighter.reshape(len(img) - 1, -1).any(axis=1))[0]:
            bad.append((lv, int(j) + 1))
    return bad


def scale_nesting_violations(tam: Tam) -> list[int]:
    """Coarser levels holding a stroke before the next finer level does (at a lighter tone)."""
    if tam.stroke_columns is None:
        return []
    cols = np.asarray(tam.stroke_columns)
    early = cols[:, 1:] < cols[:, :-1]
    return [int(lv) + 1 for lv in np.nonzero(early.any(axis=0))[0]]


SPACING_SIGMA = 4.0  # texels
SPACING_TONES = (0.1, 0.9)
SOLID = 0.85  # darkness from which a texel counts as solid ink; 0.15 to this is grey


def blurred(img: np.ndarray, sigma: float) -> np.ndarray:
    """Darkness (0 = paper) of a grey uint8 tile under a Gaussian blur of `sigma` texels, wrapped as the
    tile repeats.
    """
    d = 1.0 - img.astype(np.float64) / 255.0
    fy = np.fft.fftfreq(d.shape[0])[:, None]
    fx = np.fft.fftfreq(d.shape[1])[None, :]
    return np.fft.ifft2(np.fft.fft2(d) * np.exp(-2 * np.pi**2 * sigma**2 * (fx**2 + fy**2))).real


def spacing_unevenness(
    tam: Tam, level: int = 0, sigma: float = SPACING_SIGMA, tones: tuple[float, float] = SPACING_TONES
) -> float:
    """How unevenly strokes are spaced: the standard deviation of darkness after a blur of `sigma` texels,
    averaged over the columns whose target tone lies in `tones`. Evenly spaced strokes blur to a flat grey;
    clumps and holes do not. 0 is flat.
    """
    grey = pack.grey_stack(tam, level)
    cols = np.nonzero((tam.tones >= tones[0]) & (tam.tones <= tones[1]))[0]
    if len(cols) == 0:
        raise ValueError(f"no tone of this TAM lies in {tones[0]}-{tones[1]}")
    return float(np.mean([blurred(grey[j], sigma).std() for j in cols]))


def solid_share(tam: Tam, tone: float = 0.12, level: int = 0) -> float:
    """Of the inked texels (darkness > 0.02) of the column nearest `tone`, the share that is solid ink
    (darkness >= SOLID): pen strokes are solid with anti-aliased edges, so this is well above a half for
    strokes a few texels wide.
    """
    j = int(np.abs(tam.tones - tone).argmin())
    d = 1.0 - pack.grey_stack(tam, level)[j].astype(np.float64) / 255.0
    inked = d > 0.02
    return float((d[inked] >= SOLID).mean()) if inked.any() else 0.0


def mid_grey_share(light: np.ndarray) -> float:
    """Of the inked pixels of an image (lightness in [0, 1] or uint8; darkness > 0.05), the share that is
    mid-grey (darkness 0.15 to SOLID): pen and ink has solid strokes with grey only at their edges; a
    blend of whole images greys whole strokes.
    """
    d = 1.0 - (light.astype(np.float64) / 255.0 if light.dtype == np.uint8 else light.astype(np.float64))
    inked = d > 0.05
    mid = (d >= 1.0 - SOLID) & (d <= SOLID)
    return float(mid.sum() / max(inked.sum(), 1))


def autocorrelation(img: np.ndarray, mask: np.ndarray | None = None) -> np.ndarray:
    """Normalized autocorrelation of an image (any real values), mean removed, over the pixels of `mask`
    (all by default): entry [dy, dx] (negative lags wrap to the end) is the correlation of the image with
    itself shifted by (dy, dx), over the pixels where both lie in the mask; 1 at lag 0. Zero-padded, so
    the image is not taken to repeat.
    """
    a = np.asarray(img, dtype=np.float64)
    m = np.ones(a.shape) if mask is None else np.asarray(mask, dtype=np.float64)
    if a.ndim != 2 or m.shape != a.shape:
        raise ValueError(f"a 2D image and a mask of its shape are needed, got {a.shape} and {m.shape}")
    if m.sum() < 2:
        raise ValueError("the mask holds fewer than 2 pixels")
    d = (a - (a * m).sum() / m.sum()) * m
    shape = (2 * a.shape[0], 2 * a.shape[1])

    def corr(x: np.ndarray) -> np.ndarray:
        f = np.fft.rfft2(x, shape)
        return np.fft.irfft2(f * np.conj(f), shape)

    count = np.maximum(np.rint(corr(m)), 0.0)
    cov = np.where(count > 0.5, corr(d) / np.maximum(count, 1.0), 0.0)
    if cov[0, 0] <= 1e-12:
        return np.zeros(shape)  # a flat image: nothing repeats
    return cov / cov[0, 0]


def repetition(img: np.ndarray, period: float, mask: np.ndarray | None = None, search: float = 0.05) -> float:
    """How much an image repeats like wallpaper at a known tile period (pixels) along the image axes: the
    autocorrelation peak (``autocorrelation``) at a lag of one period along x and along y, the larger of
    the two. The peak is looked for within `search` x period (at least 1 pixel) of the period, which
    absorbs rounding and slight perspective. A tiled pattern gives about 1, noise about 0.
    """
    if period < 2 or 2 * period >= min(np.shape(img)):
        raise ValueError(f"a period of {period} px does not fit twice in an image of {np.shape(img)}")
    ac = autocorrelation(img, mask)
    r = max(1, int(np.ceil(search * period)))
    lags = np.arange(int(np.floor(period)) - r, int(np.ceil(period)) + r + 1)
    # Along x: rows -1..1 around lag 0 in y (the tile axes may be a pixel off the image axes).
    near = np.array([-1, 0, 1])
    along_x = ac[np.ix_(near, lags)].max()
    along_y = ac[np.ix_(lags, near)].max()
    return float(max(along_x, along_y))


class StrokeWidths(NamedTuple):
    """Per-block stroke widths of an image (``stroke_widths``): one entry per block that holds strokes."""

    widths: np.ndarray  # (N,) median width across the block's strokes, pixels
    centres: np.ndarray  # (N, 2) the block's centre, (row, column) in pixels
    coherence: np.ndarray  # (N,) how one-directional its strokes are: 1 parallel lines, 0 no direction


def _runs(
    d: np.ndarray, ok: np.ndarray, ink_from: float, block: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Ink runs along the rows of `d` within each block-wide segment of a row: (mass, block row, block
    column) of each run that has paper in `ok` on both sides (a run cut by a segment's end or by the mask
    is not measured).
    """
    h, w = d.shape
    seg = d.reshape(h, w // block, block)
    good = ok.reshape(h, w // block, block)
    ink = (seg > ink_from) & good
    paper = ~ink & good
    pad = np.zeros((h, w // block, 1), bool)
    edges = np.diff(np.concatenate([pad, ink, pad], axis=2).astype(np.int8), axis=2)
    r, c, start = np.nonzero(edges == 1)
    end = np.nonzero(edges == -1)[2]  # one past the run; nonzero orders both alike
    padded = np.concatenate([pad, paper, pad], axis=2)
    closed = padded[r, c, start] & padded[r, c, end + 1]
    cum = np.concatenate([np.zeros((h, w // block, 1)), np.cumsum(seg, axis=2)], axis=2)
    mass = cum[r, c, end] - cum[r, c, start]
    return mass[closed], r[closed] // block, c[closed]


def _gradient(a: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(d/dy, d/dx) by Scharr's kernels, whose direction is nearly unbiased (central differences turn
    the gradient of an anti-aliased line toward the diagonals by up to 10 degrees).
    """
    p = np.pad(a, 1, mode="edge")
    smooth_x = 3 * p[:, :-2] + 10 * p[:, 1:-1] + 3 * p[:, 2:]
    smooth_y = 3 * p[:-2] + 10 * p[1:-1] + 3 * p[2:]
    return (smooth_x[2:] - smooth_x[:-2]) / 32, (smooth_y[:, 2:] - smooth_y[:, :-2]) / 32


def stroke_widths(
    d: np.ndarray,
    mask: np.ndarray | None = None,
    block: int = 32,
    ink_from: float = 0.05,
    min_runs: int = 4,
) -> StrokeWidths:
    """Stroke width on screen, in blocks of `block` x `block` pixels: in each block, the median over its
    ink runs (pixels darker than `ink_from`) of the ink across the run, measured perpendicular to the
    block's dominant stroke direction (from the structure tensor of the darkness). A run's width is its
    ink mass (the sum of darkness) along the image axis nearest that perpendicular, times the cosine
    between the two, so an anti-aliased line narrower than a pixel reads its width (a 0.5 px line 0.5, not
    the 1 or 2 px it greys), and the width does not depend on where a line falls between pixels.

    `d` is darkness (H x W, 0 paper .. 1 ink); `mask` (H x W bool) limits the pixels measured: runs that
    touch its edge, or a block's, are left out. Blocks with fewer than `min_runs` measured runs are left
    out. Where strokes touch, their runs merge (crossed strokes, the darkest tones), and the median reads
    wider.
    """
    a = np.asarray(d, dtype=np.float64)
    if a.ndim != 2:
        raise ValueError(f"a 2D darkness image is needed, got shape {a.shape}")
    if block < 4:
        raise ValueError(f"blocks of {block} px are too small to hold a stroke")
    m = np.ones(a.shape, bool) if mask is None else np.asarray(mask, dtype=bool)
    if m.shape != a.shape:
        raise ValueError(f"the mask's shape {m.shape} is not the image's {a.shape}")
    bh, bw = a.shape[0] // block, a.shape[1] // block
    if bh == 0 or bw == 0:
        raise ValueError(f"an image of {a.shape} holds no block of {block} px")
    a, m = a[: bh * block, : bw * block], m[: bh * block, : bw * block]
    gy, gx = _gradient(a)
    inside = m.copy()  # gradients across the mask's edge are not the strokes'
    inside[1:-1, 1:-1] &= m[:-2, 1:-1] & m[2:, 1:-1] & m[1:-1, :-2] & m[1:-1, 2:]

    def per_block(x: np.ndarray) -> np.ndarray:
        return (x * inside).reshape(bh, block, bw, block).sum(axis=(1, 3))

    jxx, jyy, jxy = per_block(gx * gx), per_block(gy * gy), per_block(gx * gy)
    # The gradient's dominant direction: across the strokes.
    theta = 0.5 * np.arctan2(2 * jxy, jxx - jyy)
    trace = jxx + jyy
    coherence = np.hypot(jxx - jyy, 2 * jxy) / np.maximum(trace, 1e-12)
    across_x = np.abs(np.cos(theta)) >= np.abs(np.sin(theta))  # rows cross the strokes most squarely

    mass_r, br_r, bc_r = _runs(a, m, ink_from, block)
    mass_c, bc_c, br_c = _runs(a.T, m.T, ink_from, block)  # rows of the transpose: columns
    keep_r = across_x[br_r, bc_r]
    keep_c = ~across_x[br_c, bc_c]
    br = np.concatenate([br_r[keep_r], br_c[keep_c]])
    bc = np.concatenate([bc_r[keep_r], bc_c[keep_c]])
    cos = np.where(across_x, np.abs(np.cos(theta)), np.abs(np.sin(theta)))
    width = np.concatenate([mass_r[keep_r], mass_c[keep_c]]) * cos[br, bc]

    ids = br * bw + bc
    order = np.argsort(ids, kind="stable")
    ids, width = ids[order], width[order]
    uniq, first, counts = np.unique(ids, return_index=True, return_counts=True)
    full = counts >= min_runs
    medians = np.array([np.median(width[f : f + n]) for f, n in zip(first[full], counts[full], strict=True)])
    uniq = uniq[full]
    rows, cols = uniq // bw, uniq % bw
    centres = np.stack([(rows + 0.5) * block, (cols + 0.5) * block], axis=1).astype(np.float64)
    return StrokeWidths(
        widths=medians.reshape(-1), centres=centres.reshape(-1, 2), coherence=coherence[rows, cols]
    )


def threshold_errors(tam: Tam, tp: pack.ThresholdPack | None = None) -> np.ndarray:
    """(L, T) mean |threshold transfer function - volume| at each column's measured tone."""
    tp = tp or pack.thresholds(tam)
    out = np.zeros((len(tam.sizes), len(tam.tones)))
    for lv in range(len(tam.sizes)):
        grey = pack.grey_stack(tam, lv)
        dark = 1.0 - grey.astype(np.float32) / 255.0
        for j, t in enumerate(pack.level_tones(255 - grey.astype(np.int16))):
            out[lv, j] = np.abs(pack.evaluate_thresholds(tp.levels[lv], t) - dark[j]).mean()
    return out


def _mb(n: int) -> str:
    return f"{n / 1e6:8.2f} MB"


def _spacing_text(tam: Tam) -> str:
    try:
        return f"{spacing_unevenness(tam):.4f}"
    except ValueError:
        return "no tones in that range"


def report(tam: Tam) -> str:
    ach = tam.achieved
    lines = [
        f"TAM {tam.name or '(unnamed)'}: style {tam.style}, {len(tam.tones)} tones, levels "
        f"{'/'.join(map(str, tam.sizes))}, {'colour' if tam.is_color else 'grey'}, seed {tam.seed}",
        "",
        "Tone table: target vs achieved darkness (0 = paper, 1 = ink); * = off by more than the tolerance",
        "  tone  target " + "".join(f"{s:>10}" for s in tam.sizes),
    ]
    reached = tam.reached
    for j, t in enumerate(tam.tones):
        cells = "".join(f"{ach[lv, j]:9.4f}{' ' if reached[lv, j] else '*'}" for lv in range(len(tam.sizes)))
        lines.append(f"  {j:4d}  {t:6.4f} {cells}")
    err = np.abs(ach - tam.tones[None])
    lines.append(
        "  max |error|     "
        + "".join(f"{e:10.4f}" for e in err.max(axis=1))
        + "   (tolerance "
        + ", ".join(f"{tone_tolerance(s)}" for s in tam.sizes)
        + ")"
    )
    if not reached.all():
        lv, j = np.argwhere(~reached)[0]
        lines.append(
            f"  NOTE: the style cannot reach every tone: first miss at level {tam.sizes[lv]}, tone {j} "
            f"(target {tam.tones[j]:.4f}, reached {ach[lv, j]:.4f})"
        )
    lines += [
        "",
        f"Spacing (finest level): std of darkness blurred by {SPACING_SIGMA:g} texels, tones "
        f"{SPACING_TONES[0]}-{SPACING_TONES[1]}: {_spacing_text(tam)} (0 = even; lower is more even)",
        f"Crispness (finest level, tone 0.12): {solid_share(tam):.0%} of inked texels are solid ink "
        f"(darkness >= {SOLID})",
    ]
    tone_bad = tone_nesting_violations(tam)
    scale_bad = scale_nesting_violations(tam)
    lines += [
        "",
        "Nesting: "
        + (
            "tone OK (no pixel lightens toward darker tones)"
            if not tone_bad
            else f"tone BROKEN at {tone_bad[:5]}"
        )
        + "; "
        + (
            "scale: no stroke list"
            if tam.stroke_columns is None
            else "scale OK (each level's strokes include every coarser level's)"
            if not scale_bad
            else f"scale BROKEN at levels {scale_bad}"
        ),
    ]
    if not tone_bad:
        tp = pack.thresholds(tam)
        terr = threshold_errors(tam, tp)
        lines += ["", "Thresholds vs volume: mean |difference| per texel at each column's tone"]
        for lv, s in enumerate(tam.sizes):
            lines.append(f"  {s:5d}: mean {terr[lv].mean():.4f}, worst tone {terr[lv].max():.4f}")
    lines += ["", "GPU memory (one texture per level, no mip chains):"]
    for name, n in pack.memory_table(tam):
        lines.append(f"  {name:22s}{_mb(n)}")
    lines.append(
        "  paper (2002): six-tone 0.80 MB, volume 15.00 MB (20.00 MB with alpha), thresholds 1.80 MB"
    )
    return "\n".join(lines)
