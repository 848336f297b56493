"""Blender snippet of tests/render/test_frame_work.py (ALONE)."""

import sys
from typing import TYPE_CHECKING

import tam_hatching

if TYPE_CHECKING:
    from ..child import bpy, emit

tam_hatching.register()
blend, out, frame = sys.argv[1], sys.argv[2], int(sys.argv[3])
bpy.ops.wm.open_mainfile(filepath=blend)
scene = bpy.context.scene
scene.frame_set(frame)
scene.render.filepath = f"{out}/alone_{frame}.png"
bpy.ops.render.render(write_still=True)
emit(frame)
