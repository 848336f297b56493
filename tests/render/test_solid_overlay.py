"""Solid-mode preview (solid_overlay.py), headless: its draw function, called inside an offscreen that
stands in for Blender's overlay framebuffer, must show what F12 renders where Blender draws nothing
else, be occluded by Blender's depth, re-read nothing on a plain redraw; registration must leave no
draw handler behind.
"""

from __future__ import annotations

import pytest

from helpers.blender import run_bpy
from helpers.render_scene import SCENE_PRELUDE
from helpers.snippets import snippet

pytestmark = pytest.mark.blender

RES = 128

PREVIEW = SCENE_PRELUDE + snippet("solid_overlay/preview")


def test_preview_matches_render_and_is_occluded(tmp_path, blender_user_dirs):
    r = run_bpy(PREVIEW, args=[str(tmp_path), str(RES)], user_dirs=blender_user_dirs).result
    print(dict(r.items()))
    assert r["stale_drawn"] == 0  # nothing drawn before a refresh
    assert r["drawn"] == 1  # the sphere: the cube has no TAM of its own
    assert r["state_after"] == ["NONE", False, "NONE"]  # GL state as it was
    # Where Blender drew nothing else, the F12 image (shadows included: the cube casts too).
    assert r["max_diff"] <= 3.0 / 255.0
    # Blender's depth occludes the hatching: the cube stays red, also in front of the sphere ...
    assert r["red"] > 100 and r["red_on_sphere"] > 50
    # ... and the hatching wins over Blender's drawing of the sphere itself (no z-fighting).
    assert r["sphere"] > 2000 and r["green"] == 0
    assert r["redraw_same"]  # a redraw re-reads and rebuilds nothing
    assert r["handler_refreshed"]  # the depsgraph handler refreshed it, before any redraw
    assert r["moved_same_arrays"] == {"Sphere": True, "Cube": True}
    assert r["moved_same_batches"] == {"Sphere": True, "Cube": True}
    assert r["edited_same_arrays"] == {"Sphere": False, "Cube": True}
    assert r["edit_mode_drawn"] == 0
    assert r["should_draw_off"] is False
    assert r["should_draw"] == {"SOLID": True, "MATERIAL": True, "RENDERED": False, "WIREFRAME": False}
    assert r["should_draw_xray"] is False


REGISTRATION = snippet("solid_overlay/registration")


@pytest.mark.smoke
def test_register_unregister_leaves_no_handler(blender_user_dirs):
    r = run_bpy(REGISTRATION, user_dirs=blender_user_dirs).result
    assert r["before"] == {"handle": 0, "app": [False, False, False]}
    k = r["depth_pull"]
    for name, expected in (("persp", k * 10.0), ("ortho", k * 10.0)):  # distance 10; ortho width 10
        p = r["pulls"][name]
        assert p["rows_kept"] and p["closer"], (name, p)
        assert abs(p["pull"] - expected) < 0.05 * expected, (name, p, expected)
    for cycle in r["cycles"]:
        assert cycle["on"] == {
            "handle": 1,
            "app": [True, True, True],
            "default": True,
            "items": 0,
            "arrays": 0,
            "default_tams": 0,
            "timer_refreshed": True,
        }
        assert cycle["off"] == {
            "handle": 0,
            "app": [False, False, False],
            "handle_still_there": False,
            "states": 0,
        }
