"""The Rendered-mode viewport path, headless: viewport.draw_view from a camera's matrices must show what
F12 renders, and the cache must re-read geometry only for objects whose geometry changed.
"""

from __future__ import annotations

import pytest

from helpers.blender import run_bpy
from helpers.render_scene import SCENE_PRELUDE
from helpers.snippets import snippet

pytestmark = pytest.mark.blender

VIEWPORT = SCENE_PRELUDE + snippet("rendered_viewport/viewport")


@pytest.mark.slow
def test_viewport_matches_render_and_caches(tmp_path, blender_user_dirs):
    r = run_bpy(VIEWPORT, args=[str(tmp_path)], user_dirs=blender_user_dirs).result
    print(r)
    assert r["max_diff"] <= 1.0 / 255.0
    assert r["max_diff_960"] <= 1.0 / 255.0 and r["absolute_against_relative"] > 0.5  # strokes differ
    assert r["frame_heights"] == pytest.approx([960.0, 480.0, 700.0], abs=0.01)
    assert r["lines_96"] <= 1.0 / 255.0 and r["lines_960"] <= 1.0 / 255.0, (r["lines_96"], r["lines_960"])
    assert r["moved_same_arrays"] == {"Sphere": True, "Cube": True}  # a move re-reads nothing
    assert r["moved_same_batches"] == {"Sphere": True, "Cube": True}
    assert sorted(r["moved_x"]) == [0.3, 1.5]
    assert r["edited_same_arrays"] == {"Sphere": False, "Cube": True}  # only the edited mesh
