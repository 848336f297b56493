"""Blender snippet of tests/render/test_versioning.py (SNIPPET), run after scene_prelude."""

import shutil
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from ..child import bpy, emit
    from ..scene_prelude import (
        add_camera,
        add_sun,
        math,
        scene,
        sys,
        tam_hatching,
    )


out = sys.argv[1]


def render(name):
    sc = bpy.context.scene
    sc.render.filepath = f"{out}/{name}.png"
    bpy.ops.render.render(write_still=True)


def state():
    sc = bpy.context.scene
    ob = bpy.data.objects["Sphere"]
    kept = bpy.data.objects.get("Kept")
    return {
        "stroke_scale": [ob.tam_hatching.stroke_scale, ob.tam_hatching.is_property_set("stroke_scale")],
        "size": [sc.tam_hatching.default_size, sc.tam_hatching.default_levels],
        "stamp": [sc.tam_hatching.defaults_version, sc.tam_hatching.is_property_set("defaults_version")],
        "kept": [kept.tam_hatching.stroke_scale, kept.tam_hatching.lod_bias] if kept else None,
        "lapped": [sc.tam_hatching.lapped_on_render, sc.tam_hatching.is_property_set("lapped_on_render")],
    }


sc = scene
bpy.ops.mesh.primitive_uv_sphere_add(radius=1.0)
bpy.context.active_object.name = "Sphere"
add_sun(energy=10.0).rotation_euler = (0.6, 0.2, 0.0)  # strength 10: the sphere mostly lit
add_camera(location=(0.0, -3.2, 0.0), rotation=(math.pi / 2, 0.0, 0.0))
sc.render.resolution_x, sc.render.resolution_y = 160, 120
sc.render.image_settings.file_format = "PNG"
sc.render.dither_intensity = 0.0
sc.tam_hatching.default_tones = 16
# Saved from another engine with nothing of ours set: not a file that used TAM Hatching.
sc.render.engine = "BLENDER_WORKBENCH"
bpy.ops.wm.save_as_mainfile(filepath=out + "/other.blend")

sc.render.engine = "TAM_HATCHING"
res = {"new_scene": state()}
render("current")
ob = bpy.data.objects["Sphere"]
ob.tam_hatching.stroke_scale = 4.0
# Levels 3: set by the user in the earlier file, so not the earlier default (4) that versioning writes.
sc.tam_hatching.default_size, sc.tam_hatching.default_levels = 256, 3
render("earlier")
ob.tam_hatching.property_unset("stroke_scale")
sc.tam_hatching.property_unset("default_size")
sc.tam_hatching.property_unset("default_levels")
bpy.ops.wm.save_as_mainfile(filepath=out + "/now.blend")
# As version 2 saved it: stamped 2, Lapped Patches on Render (new in 3) not stored.
sc.tam_hatching.defaults_version = 2
tam_hatching.unregister()
bpy.ops.wm.save_as_mainfile(filepath=out + "/version2.blend")
tam_hatching.register()
bpy.ops.wm.open_mainfile(filepath=out + "/now.blend")
sc = bpy.context.scene
sc.tam_hatching.default_levels = 3
# Out of view, set by the user: a Stroke Scale that is neither default, and a level bias.
bpy.ops.mesh.primitive_cube_add(location=(0.0, -10.0, 0.0))
bpy.context.active_object.name = "Kept"
bpy.context.active_object.tam_hatching.stroke_scale = 3.0
bpy.context.active_object.tam_hatching.lod_bias = -1.0
sc.tam_hatching.property_unset("defaults_version")  # the earlier version had no stamp
tam_hatching.unregister()
bpy.ops.wm.save_as_mainfile(filepath=out + "/earlier.blend")
shutil.copy(out + "/earlier.blend", out + "/earlier_copy.blend")
tam_hatching.register()

bpy.ops.wm.open_mainfile(filepath=out + "/earlier.blend")
res["earlier"] = state()
render("earlier_opened")
bpy.ops.wm.save_mainfile()
bpy.ops.wm.open_mainfile(filepath=out + "/earlier.blend")
res["earlier_saved_again"] = state()
bpy.ops.wm.open_mainfile(filepath=out + "/now.blend")
res["now"] = state()
render("now_opened")
bpy.ops.wm.open_mainfile(filepath=out + "/other.blend")
res["other"] = state()
bpy.ops.wm.open_mainfile(filepath=out + "/version2.blend")
res["version2"] = state()
# Opened while the add-on was off, then enabled: versioned as it registers.
tam_hatching.unregister()
bpy.ops.wm.open_mainfile(filepath=out + "/earlier_copy.blend")
tam_hatching.register()
res["enabled_over"] = state()
emit(res)
