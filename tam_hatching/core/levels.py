"""The generator's levels: their canvases (luma in one flat array) and committing a stroke to the
coarsest level it does not overshoot and every finer one.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Sequence

import numpy as np

from .raster import Canvas, Patch

_STEP_MEAN = 0.2  # weight of the newest stroke in the running mean of the darkness strokes add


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
