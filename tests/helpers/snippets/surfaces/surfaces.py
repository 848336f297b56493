"""Blender snippet of tests/render/test_surfaces.py (SURFACES), run after scene_prelude, surfaces/common."""

from typing import TYPE_CHECKING

import bmesh

if TYPE_CHECKING:
    from ..child import bpy, emit
    from ..scene_prelude import (
        add_camera,
        add_plane,
        add_sun,
        compat,
        math,
        np,
        scene,
    )
    from .common import add_cube, both, material

res = {}
cam = add_camera(location=(0, -6, 4), rotation=(math.radians(60), 0, 0))
sun = add_sun(energy=3.0)
sun.rotation_euler = (math.radians(30), 0, math.radians(20))
scene.tam_hatching.use_shadows = True
floor = add_plane(size=8)
bpy.ops.mesh.primitive_uv_sphere_add(radius=0.8, location=(0, 0, 0.8))
sphere = bpy.context.object
res["plain"] = both("plain")

fog_mat = bpy.data.materials.new("fog")
compat.use_node_tree(fog_mat)
nt = fog_mat.node_tree
nt.nodes.remove(nt.nodes["Principled BSDF"])
vol = nt.nodes.new("ShaderNodeVolumePrincipled")
vol.inputs["Density"].default_value = 0.02
nt.links.new(vol.outputs[0], nt.nodes["Material Output"].inputs["Volume"])
fog = add_cube(8, (0, 0, 1), fog_mat)
res["fog"] = both("fog")
bpy.data.objects.remove(fog)

for case in ("holdout", "transparent", "hidden"):
    shader = {"holdout": "ShaderNodeHoldout", "transparent": "ShaderNodeBsdfTransparent"}.get(case)
    cube = add_cube(1.2, (0.9, -1.5, 0.65), material(case, shader))
    cube.visible_camera = case != "hidden"
    res[case] = both(case)
    bpy.data.objects.remove(cube)

# Coverage cases: nothing behind.
for ob in (floor, sphere):
    ob.hide_render = True
cam.location, cam.rotation_euler = (0, -6, 2.2), (math.radians(80), 0, 0)
box = add_cube(2.5, (0, 0, 1.25), material("culled"))
bm = bmesh.new()
bm.from_mesh(box.data)
# Open to the camera.
bmesh.ops.delete(bm, geom=[f for f in bm.faces if f.normal.y < -0.9], context="FACES_ONLY")
bm.to_mesh(box.data)
bm.free()
bpy.ops.mesh.primitive_uv_sphere_add(radius=0.6, location=(0, 0, 0.7))
inner = bpy.context.object
res["box_open"] = both("box_open")
box.data.materials[0].use_backface_culling = True
res["box_culled"] = both("box_culled")
for ob in (box, inner):
    bpy.data.objects.remove(ob)

img = bpy.data.images.new("checker", 8, 8, alpha=True)
px = np.zeros((8, 8, 4), np.float32)
px[..., :3] = 0.8
yy, xx = np.mgrid[0:8, 0:8]
px[..., 3] = ((xx // 2 + yy // 2) % 2).astype(np.float32)
img.pixels.foreach_set(px.ravel())
bpy.ops.mesh.primitive_plane_add(size=3.0, location=(0, 0, 1.2), rotation=(math.radians(80), 0, 0))
leaf = bpy.context.object
m = material("leaf")
tex = m.node_tree.nodes.new("ShaderNodeTexImage")
tex.image = img
m.node_tree.links.new(tex.outputs["Alpha"], m.node_tree.nodes["Principled BSDF"].inputs["Alpha"])
leaf.data.materials.append(m)
for interp in ("Closest", "Linear"):
    tex.interpolation = interp
    res["alpha_" + interp] = both("alpha_" + interp)
bpy.data.objects.remove(leaf)

# Two slots: the second (the right half) is a Transparent BSDF.
bpy.ops.mesh.primitive_grid_add(
    x_subdivisions=4, y_subdivisions=2, size=3.0, location=(0, 0, 1.2), rotation=(math.radians(80), 0, 0)
)
two = bpy.context.object
two.data.materials.append(material("opaque"))
two.data.materials.append(material("clear", "ShaderNodeBsdfTransparent"))
for poly in two.data.polygons:
    poly.material_index = 1 if poly.center.x > 0 else 0
res["two_slots"] = both("two_slots")
emit(res)
