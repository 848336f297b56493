"""Many objects drawn with what the drawer shares between them never change pixels.

Objects in a row that share a shader and textures bind them once, an object's ObjectData buffer is
kept from one draw to the next while its packing arguments stay the same, and objects of one mesh and
ObjectData (but their matrices and tile offsets) draw in instanced calls, in the depth prepass, the
hatch pass and the shadow pass (an object alone is drawn by itself).  Linked-duplicate cubes in a grid
(runs of each scheme, some with their own tone curve, each its own tile offset) under an orthographic
camera, no shadows: each cube's pixels in the frame of all of them must equal its pixels in a frame of
it alone (drawn with nothing to share); and a frame drawn after some cubes moved and one changed its
tone, with the buffers of the frame before kept, must equal the same frame drawn with nothing kept.
Then the cubes, some mirrored, cast shadows on a floor: the frame drawn instanced must equal the frame
drawn with every object alone.
"""

from __future__ import annotations

import pytest

from helpers.blender import run_bpy
from helpers.render_scene import SCENE_PRELUDE, tam_file
from helpers.snippets import snippet

pytestmark = pytest.mark.blender

SCENE = SCENE_PRELUDE + snippet("many_objects/scene")


def test_shared_binds_and_kept_buffers_draw_every_object_as_alone(tmp_path_factory, blender_user_dirs):
    tam = tam_file(tmp_path_factory)
    r = run_bpy(SCENE, args=[str(tam)], user_dirs=blender_user_dirs).result
    assert r["inked"] > 2000  # the cubes are drawn
    for k, area, wrong in r["solo"]:
        assert area > 50, f"cube {k} alone covers {area} pixels"
        assert wrong == 0, f"cube {k}: {wrong} of its {area} pixels differ from the frame of it alone"
    assert r["again_vs_full"] == 0
    assert r["changed_vs_first"] > 100  # the moves and the tone change show
    # Six groups alike but for their place (3 schemes, with and without their own tone curve), less
    # cube 7, now alone: an ObjectData buffer and an instance buffer per group, one for cube 7.
    assert r["kept_draws"] == 7
    assert r["kept_buffers"] == 13  # all kept for the next frame
    assert r["kept_vs_fresh"] == 0
    # Mirroring splits each group in two; cube 7 and the floor alone.  Alone: 72 cubes and the floor.
    assert r["shadowed_draws"] == 14 and r["alone_draws"] == 73
    assert r["shadow_px"] > 1000  # the floor shows the cubes' shadows
    assert r["shadowed_vs_alone"] == 0
