"""Blender snippet of tests/render/test_saved_default.py (MAKE), run after saved_default/prelude."""

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from ..child import bpy, emit
    from .prelude import carriers, out, render

bpy.ops.wm.read_homefile(use_empty=True)
sc = bpy.context.scene
res = {}
bpy.ops.mesh.primitive_uv_sphere_add(radius=1.0)
sun = bpy.data.objects.new("Sun", bpy.data.lights.new("Sun", "SUN"))
sc.collection.objects.link(sun)
sun.rotation_euler = (0.6, 0.2, 0.0)
cam = bpy.data.objects.new("Cam", bpy.data.cameras.new("Cam"))
sc.collection.objects.link(cam)
sc.camera = cam
cam.location, cam.rotation_euler = (0.0, -5.0, 0.0), (1.5708, 0.0, 0.0)
sc.render.resolution_x, sc.render.resolution_y = 96, 72
sc.render.image_settings.file_format = "PNG"
s = sc.tam_hatching
s.default_tones, s.default_size, s.default_levels = 16, 64, 2
# Another engine: the file gets nothing of ours.
sc.render.engine = "BLENDER_WORKBENCH"
bpy.ops.wm.save_as_mainfile(filepath=out + "/workbench.blend")
res["workbench"] = carriers()
sc.render.engine = "TAM_HATCHING"
render(out + "/before.png")
bpy.ops.wm.save_as_mainfile(filepath=out + "/scene.blend")
res["saved"] = carriers()
# A second save keeps the one carrier; another default style replaces it.
bpy.ops.wm.save_mainfile()
res["again"] = carriers()
s.default_style = "stipple"
bpy.ops.wm.save_as_mainfile(filepath=out + "/stipple.blend", copy=True)
res["stipple"] = carriers()
emit(res)
