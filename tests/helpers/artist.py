"""Shared helpers of the artist tests (tests/authoring, tests/nodes).

ARTIST_PRELUDE is prepended to snippets (helpers/snippets/) that run in a child Blender (run_bpy): it enables
the add-on from the checkout the way a developer does (``addon_utils.enable``) and defines helpers that play
an artist on a Grease Pencil canvas, writing strokes through the drawing's attributes as a brush would.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

ARTIST_PRELUDE = (Path(__file__).parent / "snippets" / "artist_prelude.py").read_text()


def read_png(path: str | Path) -> np.ndarray:
    from PIL import Image

    with Image.open(path) as im:
        return np.asarray(im.convert("RGBA"))
