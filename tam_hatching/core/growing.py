"""Growing strokes: where a whole stroke would take a level past its tone, the prefix of its path that
meets the tone goes in and the following columns draw it on until it is whole.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass

import numpy as np

from .blurred import _Blurred
from .levels import _Canvases, _commit
from .polyline import _between, _unit
from .raster import Patch, alpha_at, coverages, drawn_on
from .strokes import Stroke
from .styles import StyleParams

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
