"""Blender snippet of tests/render/test_render_command.py (SCENE): a sphere under a turning sun, saved.

argv: repo root, "1" for a camera ("" for none), the .blend path.
"""

import math
import sys
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from ..child import bpy

sys.path.insert(0, sys.argv[1] + "/scripts/lib")
from _blender import enable_addon

enable_addon()
for ob in list(bpy.data.objects):
    bpy.data.objects.remove(ob)
sc = bpy.context.scene
sc.render.engine = "TAM_HATCHING"
sc.render.resolution_x, sc.render.resolution_y = 96, 72
sc.view_settings.view_transform = "Standard"
sc.render.use_stamp_date = sc.render.use_stamp_render_time = sc.render.use_stamp_filename = False
sc.tam_hatching.default_tones = 16
sc.tam_hatching.default_size = 64
sc.tam_hatching.default_levels = 2
bpy.ops.mesh.primitive_uv_sphere_add(radius=1.0)
sun = bpy.data.objects.new("Sun", bpy.data.lights.new("Sun", "SUN"))
sc.collection.objects.link(sun)
sun.rotation_euler = (0.3, 0.0, 0.0)
sun.keyframe_insert("rotation_euler", frame=1)
sun.rotation_euler = (1.2, 0.0, 0.0)
sun.keyframe_insert("rotation_euler", frame=4)
if sys.argv[2]:
    cam = bpy.data.objects.new("Cam", bpy.data.cameras.new("Cam"))
    sc.collection.objects.link(cam)
    sc.camera = cam
    cam.location = (0.0, -6.0, 0.0)
    cam.rotation_euler = (math.pi / 2, 0.0, 0.0)
sc.frame_start, sc.frame_end = 1, 4
bpy.ops.wm.save_as_mainfile(filepath=sys.argv[3])
