"""Objects of one frame share a shading where their materials and settings read the same, and only then.

``items.shared_shading`` reads the materials of the objects with the same slot materials (and the same
Tone from Material and modulation image settings) once a frame, and the drawer keys their ObjectData by
that one shading (``drawer._group_key``); objects of the same materials and flags share one tuple of slot
surfaces (``surfaces.SurfaceCache``).  Linked-duplicate cubes, some with their own (object-linked)
material, one with Tone from Material off, one casting no shadow: each item's shading and slot surfaces
must equal those read for its object alone, and each cube's pixels in the frame of all of them must equal
its pixels drawn alone.  The controls: a shading memo keyed by nothing but the settings (every object
served the first one's shading), and a slot memo keyed by the materials alone, are seen to fail the first
check.
"""

from __future__ import annotations

import pytest

from helpers.blender import run_bpy
from helpers.render_scene import SCENE_PRELUDE, tam_file
from helpers.snippets import snippet

pytestmark = pytest.mark.blender

SCENE = SCENE_PRELUDE + snippet("shared_shading/scene")


def test_objects_share_a_shading_only_where_their_materials_read_alike(tmp_path_factory, blender_user_dirs):
    tam = tam_file(tmp_path_factory)
    r = run_bpy(SCENE, args=[str(tam)], user_dirs=blender_user_dirs).result
    assert r["shared_wrong"] == []
    # The control: served the first object's shading, the cubes of other materials read wrong.
    assert r["stale_wrong"] == ["cube 2", "cube 3", "cube 4"]
    # Slot surfaces served by materials alone: cube 7's, without shadows, read wrong.
    assert r["stale_slots_wrong"] == ["cube 7"]
    for k, area, wrong in r["solo"]:
        assert area > 50, f"cube {k} alone covers {area} pixels"
        assert wrong == 0, f"cube {k}: {wrong} of its {area} pixels differ from the frame of it alone"
    # grey (0, 1, 6, 7: mesh or object slot, the same material), red (2, 4), blue (3), no material tone (5)
    assert r["draws"] == 4
