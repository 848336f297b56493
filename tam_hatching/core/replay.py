"""Fine-level TAMs from an artist's stroke sequence (Webb et al. 2002, Section 4).

The artist draws strokes in order on one tile until satisfied with the range of tones. Replaying the
sequence at the finest level, the image of each target tone is the shortest prefix that reaches it. A
coarser level's image (l, t) holds the strokes of (l, t - 1) plus a subset of those of (l + 1 finer, t):
for grey TAMs a prefix of the same sequence (coarse strokes are relatively larger, so a shorter prefix
reaches the tone); for colour TAMs a constant fraction of randomly chosen strokes is dropped first at each
coarser level, then a prefix taken, so that the hue stays on its path instead of stopping early in it.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np

from .generate import Cancelled
from .raster import Canvas, coverage
from .strokes import Stroke, StrokeArrays
from .tam import Tam, check_sizes, check_tones, darkness

MAX_REPLAY_STROKES = 50_000
# Kept at each coarser level before the prefix: at 0.5 coarse colour levels ran short of their darkest
# tones (half of every hue gone); 0.6 reaches them and still keeps the hue on its path.
DEFAULT_COLOR_KEEP = 0.6

# An artist's strokes are sized in tile units (a stroke of radius r is 2 r x resolution texels wide), so
# the resolution sets how bold a drawing prints; 256 px keeps a drawing's look from earlier versions.
BAKE_SIZES = (256, 128, 64, 32)


def replay(
    strokes: Sequence[Stroke],
    tones: int | Sequence[float] = 64,
    sizes: Sequence[int] = BAKE_SIZES,
    compositing: str = "ink",
    color: bool | None = None,
    keep_fraction: float = DEFAULT_COLOR_KEEP,
    seed: int = 0,
    progress: Callable[[float], bool | None] | None = None,
    max_strokes: int = MAX_REPLAY_STROKES,
) -> Tam:
    """Build a TAM from strokes in drawing order. Tones the drawing never reaches stay at its darkest image:
    check `Tam.reached`, or `darkest_reached` beforehand to bake only what the drawing reaches.
    """
    if len(strokes) == 0:
        raise ValueError("the stroke list is empty: draw some strokes first")
    if len(strokes) > max_strokes:
        raise ValueError(
            f"{len(strokes)} strokes is more than the {max_strokes} a bake takes; simplify the drawing"
        )
    if not 0 < keep_fraction <= 1:
        raise ValueError(f"keep fraction must lie in (0, 1], got {keep_fraction}")
    tone_arr = check_tones(tones)
    size_t = check_sizes(sizes)
    if color is None:
        color = _has_colour(strokes)
    channels = 3 if color else 1
    n, n_lev, n_tones = len(strokes), len(size_t), len(tone_arr)
    first = np.full((n, n_lev), n_tones, np.int16)
    images = [np.empty((n_tones, s, s) + ((3,) if color else ()), np.uint8) for s in size_t]
    rng = np.random.default_rng(seed)
    kept = np.ones(n, bool)
    total_work = n * n_lev
    done_work = 0

    for lv, size in enumerate(size_t):
        if lv > 0 and color:
            kept &= rng.random(n) < keep_fraction
        # A coarser level may only use strokes the finer level already has at the same tone.
        cap = np.full(n_tones, n) if lv == 0 else _prefix_ends(first[:, lv - 1], n_tones)
        canvas = Canvas(size, channels, compositing)
        k = 0
        for j, target in enumerate(tone_arr):
            while k < cap[j] and canvas.darkness < target:
                if kept[k]:
                    s = strokes[k]
                    patch = coverage(s, size)
                    gain, new, light = canvas.trial(patch, s.color[:channels])
                    canvas.commit(patch, new, light, gain)
                    first[k, lv] = j
                k += 1
                done_work += 1
                if progress is not None and done_work % 64 == 0 and progress(done_work / total_work) is False:
                    raise Cancelled()
            images[lv][j] = canvas.snapshot()
        done_work = (lv + 1) * n
    return Tam(
        sizes=size_t,
        tones=tone_arr,
        images=images,
        style="drawn",
        params={"compositing": compositing, "keep_fraction": keep_fraction if color else 1.0},
        seed=seed,
        strokes=StrokeArrays.from_strokes(strokes),
        stroke_columns=first,
    )


def _prefix_ends(first_col: np.ndarray, n_tones: int) -> np.ndarray:
    """For each column j, one past the last stroke index present by column j at that level."""
    ends = np.zeros(n_tones, np.int64)
    for j in range(n_tones):
        idx = np.nonzero(first_col <= j)[0]
        ends[j] = idx[-1] + 1 if len(idx) else 0
    return ends


def _has_colour(strokes: Sequence[Stroke]) -> bool:
    """Black and grey inks make a grey TAM; any other ink colour a colour TAM."""
    return any(float(np.ptp(s.color)) > 1e-6 for s in strokes)


def darkest_reached(strokes: Sequence[Stroke], size: int, compositing: str = "ink") -> float:
    """Mean darkness of the whole drawing at one resolution: the darkest tone a bake can reach there."""
    if len(strokes) == 0:
        raise ValueError("the stroke list is empty: draw some strokes first")
    color = _has_colour(strokes)
    channels = 3 if color else 1
    canvas = Canvas(size, channels, compositing)
    for s in strokes:
        patch = coverage(s, size)
        gain, new, light = canvas.trial(patch, s.color[:channels])
        canvas.commit(patch, new, light, gain)
    return float(darkness(canvas.snapshot()[None], color)[0])
