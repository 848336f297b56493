"""Blender snippet of tests/render/test_crispness.py (STILL)."""

import sys
from typing import TYPE_CHECKING

import tam_hatching
from tam_hatching import demo_scene

if TYPE_CHECKING:
    from ..child import bpy, emit


out = sys.argv[1]
tam_hatching.register()
scene = demo_scene.build(frames=48, resolution=(640, 480), ground=False)
scene.render.image_settings.file_format = "PNG"
scene.frame_set(scene.frame_start + 23)  # the demo's schemes still, under the fixed lighting above
scene.tam_hatching.tone_from = "SIMPLE"
bpy.data.objects["Key"].data.energy = 1.0
bpy.data.objects["Fill"].data.energy = 0.3
meshes = [obj for obj in scene.objects if obj.type == "MESH"]
res = {}
for mode, pct, scheme in (
    ("RELATIVE", 100, "THRESHOLD"),
    ("RELATIVE", 200, "THRESHOLD"),
    ("RELATIVE", 200, "VOLUME"),
    ("RELATIVE", 200, "BLEND6"),
    ("ABSOLUTE", 200, "THRESHOLD"),
):
    scene.tam_hatching.stroke_size = mode
    scene.render.resolution_percentage = pct
    for obj in meshes:
        obj.tam_hatching.scheme = scheme
    scene.render.filepath = f"{out}/{mode}_{pct}_{scheme}.png"
    bpy.ops.render.render(write_still=True)
    res[f"{mode} {pct} {scheme}"] = scene.render.filepath
emit(res)
