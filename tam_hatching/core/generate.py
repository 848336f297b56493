"""Automatic TAM generation after Praun et al. 2001, with the dense tone axis of Webb et al. 2002.

Columns are filled from light to dark. Each new stroke is the best of N random candidates, scored at every
level still short of the column's tone by how much of it lands on paper and by how light the level is
around it (its darkness blurred over a few texels), so strokes go into the gaps and spacing comes out even;
it goes into the coarsest such level and every finer one, so image (level, tone) holds all strokes of
(level, lighter tones) and of (coarser levels, same tone). Strokes are only ever added: nesting holds by
construction. Each pass scores several groups of candidates at once (each around its own hole) and takes
the best of them that lie too far apart to change each other's scores much, so a pass adds up to a few
dozen strokes where the finest levels alone are short of the tone. A stroke too long for what a level
still needs goes in as a prefix of its path and grows in the following columns (see growing.py): each
prefix is a stroke of its own, inside the longer ones.

The stages: blurred.py (the blurred darkness scoring reads), candidates.py (placing, cutting and scoring
candidates, and which are taken together), levels.py (the levels' canvases, committing a stroke),
growing.py (strokes drawn on across columns), polyline.py (sampling along paths).
"""

from __future__ import annotations

import hashlib
from collections import deque
from collections.abc import Callable, Sequence
from functools import cache
from pathlib import Path
from typing import Any

import numpy as np

from .blurred import _Blurred
from .candidates import _apart, _centres, _fit, _nearest_tone, _score
from .growing import _GROW_SLACK, _begin, _draw_on, _Growing
from .levels import _STEP_MEAN, _Canvases, _commit
from .palette import palette_color, parse_palette
from .raster import Canvas, coverages, stroke_image
from .strokes import Stroke, StrokeArrays
from .styles import StyleParams, propose, stroke_grain, style_params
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
# Within _LAST of its recent strokes' darkness of its tone, the coarsest level's next stroke is, where the
# best would overshoot, the one of the best _LAST_CHOICE whose exact ink brings it nearest (more choice
# spaces the last strokes less evenly).
_LAST = 1.5
_LAST_CHOICE = 8

Progress = Callable[[float], bool | None]

# The modules whose code decides a generated TAM's bytes (the generator's stages, strokes, rasterization,
# styles, file format).
_GENERATOR_MODULES = (
    "generate",
    "blurred",
    "candidates",
    "growing",
    "levels",
    "polyline",
    "palette",
    "raster",
    "strokes",
    "styles",
    "tam",
    "tamfile",
)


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


def _first_columns(levels: list[int], columns: list[int], n_lev: int, n_tones: int) -> np.ndarray:
    """A stroke added in column j with coarsest level L is in every level <= L from column j on."""
    lv = np.arange(n_lev)[None, :]
    first = np.where(lv <= np.array(levels, np.int64)[:, None], np.array(columns, np.int64)[:, None], n_tones)
    return first.reshape(-1, n_lev).astype(np.int16)
