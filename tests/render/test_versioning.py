"""A file saved before the defaults changed (Stroke Scale 4, a 256 px default TAM of 4 levels) renders as
it did, and keeps what its user set; a file saved now, or one that never used TAM Hatching, draws with the
current defaults.

A file from before is made the way the earlier version wrote one: the add-on's properties left at their
defaults are not stored, and its scenes carry no defaults stamp (the add-on is unregistered while it
saves). Its render before saving, with the earlier defaults set by hand, is the reference.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from helpers.blender import UserDirs, run_bpy
from helpers.render_scene import SCENE_PRELUDE, read_png

pytestmark = pytest.mark.blender

SNIPPET = (
    SCENE_PRELUDE
    + r"""
import shutil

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
"""
)


@pytest.mark.slow
@pytest.mark.smoke
def test_files_from_before_keep_their_look_and_new_ones_get_the_new_defaults(
    tmp_path: Path, blender_user_dirs: UserDirs
) -> None:
    r = run_bpy(SNIPPET, args=[str(tmp_path)], user_dirs=blender_user_dirs).result
    # Stamped in memory as soon as it is opened (so an auto-save carries the stamp too).
    current_defaults = {
        "stroke_scale": [2.0, False],
        "size": [512, 5],
        "stamp": [3, True],
        "kept": None,
        "lapped": [True, False],
    }
    assert r["new_scene"] == current_defaults
    # Opened: the earlier defaults written where the file left them unset (the sphere's Stroke Scale, the
    # default TAM's size), what the user set kept (3 levels; the other object's Stroke Scale 3 and level
    # bias), stamped; saved and opened again, nothing more to do.
    assert r["earlier"] == {
        "stroke_scale": [4.0, True],
        "size": [256, 3],
        "stamp": [3, True],
        "kept": [3.0, -1.0],
        "lapped": [False, True],  # meshes without a UV map keep the box projection
    }
    assert r["earlier_saved_again"] == r["earlier"]
    assert r["now"] == current_defaults
    assert r["other"] == current_defaults
    assert r["enabled_over"] == r["earlier"]
    # Saved by version 2: only what changed since (Lapped Patches on Render) is written.
    assert r["version2"] == {**current_defaults, "lapped": [False, True]}

    earlier, opened = read_png(tmp_path / "earlier.png"), read_png(tmp_path / "earlier_opened.png")
    current, now = read_png(tmp_path / "current.png"), read_png(tmp_path / "now_opened.png")
    ink = earlier[..., :3].min(axis=2) < 128
    assert 100 < ink.sum() < ink.size // 2  # hatching on the sphere
    assert np.array_equal(earlier, opened)
    assert np.array_equal(current, now)
    assert np.abs(earlier.astype(int) - current.astype(int)).max() > 128  # the defaults draw other strokes
