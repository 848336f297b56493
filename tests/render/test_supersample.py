"""Supersampling renders more pixels and filters them down: strokes must keep their size in the output."""

from __future__ import annotations

import numpy as np
import pytest

from helpers.blender import run_bpy
from helpers.render_scene import SCENE_PRELUDE, darkness, tam_file
from helpers.snippets import snippet

pytestmark = pytest.mark.blender

SCRIPT = SCENE_PRELUDE + snippet("supersample/script")


def _spacing(d: np.ndarray) -> float:
    """Mean distance between strokes along rows and columns: pixels per paper-to-ink transition."""
    ink = d > 0.5
    runs = np.count_nonzero(ink[:, 1:] & ~ink[:, :-1]) + np.count_nonzero(ink[1:] & ~ink[:-1])
    return 2 * ink.size / max(runs, 1)


def test_strokes_keep_their_spacing_at_every_supersampling(tmp_path, tmp_path_factory, blender_user_dirs):
    tam = tam_file(tmp_path_factory)
    files = run_bpy(SCRIPT, args=[str(tam), str(tmp_path)], user_dirs=blender_user_dirs).result
    d = {int(ss): darkness(p)[8:-8, 8:-8] for ss, p in files.items()}
    spacing = {ss: _spacing(img) for ss, img in d.items()}
    print("pixels between strokes:", {ss: round(v, 2) for ss, v in spacing.items()})
    for img in d.values():
        assert abs(img.mean() - 0.5) < 0.08  # the same tone
    assert max(spacing.values()) <= 1.2 * min(spacing.values())
