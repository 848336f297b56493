"""Blender snippet of tests/render/test_lapped_evaluated.py (RIGGED_MIRROR), run after scene_prelude.

argv: TAM path, output folder, width in px. The two tori of mirrored.py (one the Mirror's copy of the
other), without the Subdivision Surface, bound to a bone by an Armature after the Mirror: drawn at rest and
with the bone moved 0.3 m along x, first through lapped patches (made on the mirrored base mesh), then with
Lapped Patches on Render off (the box projection, the control).
"""

from typing import TYPE_CHECKING

from mathutils import Matrix

if TYPE_CHECKING:
    from ..child import bpy, emit
    from ..scene_prelude import add_camera, add_sun, load_tam, math, render_png, scene, setup_render, sys

tam_path, out, res = sys.argv[1], sys.argv[2], int(sys.argv[3])
setup_render(res=res, res_y=res // 2)
tam = load_tam(tam_path)
add_camera(location=(0, 0, 5), ortho=5.0)
add_sun(theta=math.radians(50), phi=math.radians(30))
bpy.ops.mesh.primitive_torus_add(major_radius=0.8, minor_radius=0.3, major_segments=64, minor_segments=24)
torus = bpy.context.object
bpy.ops.object.shade_smooth()
mesh = torus.data
mesh.uv_layers.remove(mesh.uv_layers[0])
mesh.transform(Matrix.Translation((1.2, 0.0, 0.0)))
torus.location.x = -0.15
torus.modifiers.new("mirror", "MIRROR")
torus.tam_hatching.tam = tam
torus.tam_hatching.stroke_scale = 4.0
arm_data = bpy.data.armatures.new("rig")
rig = bpy.data.objects.new("rig", arm_data)
scene.collection.objects.link(rig)
bpy.context.view_layer.objects.active = rig
bpy.ops.object.mode_set(mode="EDIT")
bone = arm_data.edit_bones.new("bone")
bone.head, bone.tail = (0, 0, -1), (0, 0, 1)
bpy.ops.object.mode_set(mode="OBJECT")
torus.vertex_groups.new(name="bone").add(list(range(len(mesh.vertices))), 1.0, "REPLACE")
torus.modifiers.new("rig", "ARMATURE").object = rig
pose = rig.pose.bones["bone"]
r = {}
for on in (True, False):
    scene.tam_hatching.lapped_on_render = on
    method = "lapped" if on else "box"
    for x in (0.0, 0.3):
        pose.location = (x, 0, 0)  # the bone's local x is the world x here (it points up +Z)
        print(f"-- {method} {x}", flush=True)
        r[f"{method} {x}"] = render_png(f"{out}/{method}_{x}.png")
emit(r)
