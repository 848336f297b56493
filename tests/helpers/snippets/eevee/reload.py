"""Blender snippet of tests/nodes/test_eevee.py (RELOAD), run after scene_prelude,
eevee/eevee_prelude, eevee/state.
"""

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from ..child import bpy, emit
    from ..scene_prelude import (
        sys,
    )
    from .state import state

path = sys.argv[1]
bpy.ops.wm.open_mainfile(filepath=path)
plane = bpy.data.objects["Plane"]
res = {"reloaded": state(plane)}
# Append the hatched materials into another file.
bpy.ops.wm.read_homefile(use_empty=True)
with bpy.data.libraries.load(path, link=False) as (src, dst):
    dst.materials = list(src.materials)
    dst.objects = ["Plane"]
plane = dst.objects[0]
bpy.context.scene.collection.objects.link(plane)
res["appended"] = state(plane)
emit(res)
