"""Draw a TAM's images again from its stroke list and the membership rule.

This is the independent check of nesting: the stored images must equal images made only from the strokes
that `stroke_columns` puts in them, so each image holds its lighter neighbour's strokes and each level the
coarser level's.
"""

from __future__ import annotations

import numpy as np

from .raster import Canvas, Patch, coverage, drawn_on, stroke_image
from .styles import StyleParams, stroke_grain
from .tam import Tam


def rebuild_images(tam: Tam) -> list[np.ndarray]:
    if tam.strokes is None or tam.stroke_columns is None:
        raise ValueError("this TAM carries no stroke list")
    params = StyleParams.from_json(tam.params) if tam.params else StyleParams()
    strokes = tam.strokes.to_strokes()
    first = np.asarray(tam.stroke_columns)
    extends = tam.strokes.extends
    extended = set() if extends is None else {int(e) for e in extends if e >= 0}
    channels = 3 if tam.is_color else 1
    image = stroke_image(params.image) if params.image else None
    out = []
    for lv, size in enumerate(tam.sizes):
        canvas = Canvas(size, channels, params.compositing)
        stack = np.empty_like(tam.images[lv])
        order = np.argsort(first[:, lv], kind="stable")
        k = 0

        def cover(i: int, size: int = size) -> Patch:
            grain = stroke_grain(params, float(tam.tones[first[i, 0]])) if params.grain else 0.0
            return coverage(strokes[i], size, grain, image)

        # The coverage of each prefix a later entry draws on, kept from its own drawing until then.
        prefixes: dict[int, Patch] = {}
        for j in range(len(tam.tones)):
            while k < len(order) and first[order[k], lv] <= j:
                i = int(order[k])
                s = strokes[i]
                patch = cover(i)
                if i in extended:
                    prefixes[i] = patch
                if extends is not None and extends[i] >= 0:  # drawn on from an earlier prefix
                    prior = int(extends[i])
                    shorter = prefixes.pop(prior) if prior in prefixes else cover(prior)
                    patch = drawn_on(patch, shorter, params.compositing)
                gain, new, light = canvas.trial(patch, s.color[:channels])
                canvas.commit(patch, new, light, gain)
                k += 1
            stack[j] = canvas.snapshot()
        out.append(stack)
    return out
