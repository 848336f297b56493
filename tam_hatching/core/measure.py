"""Measurements of a TAM: nesting, tone table, threshold reconstruction, memory."""

from __future__ import annotations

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


def threshold_errors(tam: Tam, tp: pack.ThresholdPack | None = None) -> np.ndarray:
    """(L, T) mean |threshold transfer function - volume| at each column's tone."""
    tp = tp or pack.thresholds(tam)
    out = np.zeros((len(tam.sizes), len(tam.tones)))
    for lv in range(len(tam.sizes)):
        dark = 1.0 - pack.grey_stack(tam, lv).astype(np.float32) / 255.0
        for j, t in enumerate(tam.tones):
            out[lv, j] = np.abs(pack.evaluate_thresholds(tp.levels[lv], t) - dark[j]).mean()
    return out


def _mb(n: int) -> str:
    return f"{n / 1e6:8.2f} MB"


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
