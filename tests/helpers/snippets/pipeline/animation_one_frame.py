"""Blender snippet of tests/render/test_pipeline.py (ANIMATION_ONE_FRAME)."""

import sys
from typing import TYPE_CHECKING

import tam_hatching
from tam_hatching.assets import datablocks as tam_assets

if TYPE_CHECKING:
    from ..child import bpy, emit

tam_hatching.register()
blend, out = sys.argv[1], sys.argv[2]
bpy.ops.wm.open_mainfile(filepath=blend)
scene = bpy.context.scene
scene.frame_set(3)
scene.render.filepath = out + "/alone_3.png"
bpy.ops.render.render(write_still=True)
tam = tam_assets.get_tam_for_object(bpy.data.objects["Sphere"])
emit({"sizes": list(tam.sizes), "tones": len(tam.tones), "carriers": [b.name for b in tam_assets.all_tams()]})
