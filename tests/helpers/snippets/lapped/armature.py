"""Blender snippet of tests/render/test_lapped.py (ARMATURE), run after scene_prelude and
form/rigged_tube_prelude.
"""

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from ..child import bpy, emit
    from ..form.rigged_tube_prelude import cyl, key, out, pose
    from ..scene_prelude import render_png, scene

# The same 0.3 m along x by a lattice around the tube (all points).
lattice = bpy.data.objects.new("lattice", bpy.data.lattices.new("lattice"))
scene.collection.objects.link(lattice)
lattice.location.x, lattice.scale = -0.15, (1.5, 1.5, 2.5)
cyl.modifiers.new("lattice", "LATTICE").object = lattice


lattice_rest = [point.co_deform.x for point in lattice.data.points]


def set_lattice(x):
    for point, rest in zip(lattice.data.points, lattice_rest, strict=False):
        point.co_deform.x = rest + x / lattice.scale.x


def set_bone(x):
    pose.location = (x, 0, 0)  # the bone's local x is the world x here (it points up +Z)


def set_key(x):
    key.value = x / 0.3


def set_location(x):
    cyl.location.x = -0.15 + x  # the control: the object's own location


result = {}
scene.tam_hatching.lapped_on_render = False  # BOX: the box projection, not patches made on render
motions = {"bone": set_bone, "shape key": set_key, "lattice": set_lattice, "located": set_location}
for method in ("BOX", "LAPPED"):
    if method == "LAPPED":
        bpy.ops.object.select_all(action="DESELECT")
        cyl.select_set(True)
        bpy.context.view_layer.objects.active = cyl
        result["unwrap"] = sorted(bpy.ops.tam.unwrap_for_hatching(method="LAPPED"))
    result[f"{method} rest"] = render_png(f"{out}/{method}_rest.png")
    for name, move in motions.items():
        move(0.3)  # 30 px
        result[f"{method} {name}"] = render_png(f"{out}/{method}_{name}.png")
        move(0.0)
emit(result)
