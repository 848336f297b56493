"""A file saved before the defaults changed (Stroke Scale 4, a 256 px default TAM of 4 levels) renders as
it did, and keeps what its user set; a file saved now, or one that never used TAM Hatching, draws with the
current defaults.

A file from before is made the way the earlier version wrote one: the add-on's properties left at their
defaults are not stored, and its scenes carry no defaults stamp (the add-on is unregistered while it
saves). Its render before saving, with the earlier defaults set by hand, is the reference.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from helpers.blender import UserDirs, run_bpy
from helpers.render_scene import SCENE_PRELUDE, read_png
from helpers.snippets import snippet

pytestmark = pytest.mark.blender

SNIPPET = SCENE_PRELUDE + snippet("versioning/snippet")


@pytest.mark.slow
@pytest.mark.smoke
def test_files_from_before_keep_their_look_and_new_ones_get_the_new_defaults(
    tmp_path: Path, blender_user_dirs: UserDirs
) -> None:
    r = run_bpy(SNIPPET, args=[str(tmp_path)], user_dirs=blender_user_dirs).result
    # Stamped in memory as soon as it is opened (so an auto-save carries the stamp too).
    current_defaults = {
        "stroke_scale": [2.0, False],
        "size": [512, 5],
        "stamp": [3, True],
        "kept": None,
        "lapped": [True, False],
    }
    assert r["new_scene"] == current_defaults
    # Opened: the earlier defaults written where the file left them unset (the sphere's Stroke Scale, the
    # default TAM's size), what the user set kept (3 levels; the other object's Stroke Scale 3 and level
    # bias), stamped; saved and opened again, nothing more to do.
    assert r["earlier"] == {
        "stroke_scale": [4.0, True],
        "size": [256, 3],
        "stamp": [3, True],
        "kept": [3.0, -1.0],
        "lapped": [False, True],  # meshes without a UV map keep the box projection
    }
    assert r["earlier_saved_again"] == r["earlier"]
    assert r["now"] == current_defaults
    assert r["other"] == current_defaults
    assert r["enabled_over"] == r["earlier"]
    # Saved by version 2: only what changed since (Lapped Patches on Render) is written.
    assert r["version2"] == {**current_defaults, "lapped": [False, True]}

    earlier, opened = read_png(tmp_path / "earlier.png"), read_png(tmp_path / "earlier_opened.png")
    current, now = read_png(tmp_path / "current.png"), read_png(tmp_path / "now_opened.png")
    ink = earlier[..., :3].min(axis=2) < 128
    assert 100 < ink.sum() < ink.size // 2  # hatching on the sphere
    assert np.array_equal(earlier, opened)
    assert np.array_equal(current, now)
    assert np.abs(earlier.astype(int) - current.astype(int)).max() > 128  # the defaults draw other strokes
