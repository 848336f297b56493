"""Blender snippet of tests/nodes/test_eevee.py (BAD_INPUT), run after scene_prelude, eevee/eevee_prelude."""

import hashlib
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from ..child import bpy, emit
    from ..scene_prelude import (
        add_camera,
        add_sun,
        aim_sun,
        load_tam,
        math,
        render_png,
        scene,
        sys,
        tam_assets,
        tamfile,
    )
    from .eevee_prelude import (
        eevee_group,
        eevee_operators,
        group_nodes,
        jobs,
        links_of,
        node_material,
        setup_eevee,
        tam_images,
    )


tam_path, out = sys.argv[1], sys.argv[2]
setup_eevee(res=64)
tam = load_tam(tam_path)
cam = add_camera(location=(0, -5, 0), rotation=(math.pi / 2, 0, 0))
aim_sun(add_sun(energy=2.0), (0.3, 1.0, -0.4))
res: dict[str, Any] = {}

# A library file with a material, linked into this one.
lib_mat = bpy.data.materials.new("Library Material")
lib_mat.use_fake_user = True
bpy.data.libraries.write(f"{out}/lib.blend", {lib_mat})
bpy.data.materials.remove(lib_mat)
with bpy.data.libraries.load(f"{out}/lib.blend", link=True) as (src, dst):
    dst.materials = ["Library Material"]
linked = dst.materials[0]


def mesh(name, mat):
    bpy.ops.mesh.primitive_cube_add(size=0.5)
    ob = bpy.context.object
    ob.name = name
    ob.tam_hatching.tam = tam
    ob.data.materials.append(mat)
    return ob


no_output = node_material("No Output")
no_output.node_tree.nodes.remove(no_output.node_tree.nodes["Material Output"])
no_surface = node_material("No Surface")
no_surface.node_tree.links.remove(no_surface.node_tree.nodes["Material Output"].inputs["Surface"].links[0])
several = node_material("Several Outputs")
extra = several.node_tree.nodes.new("ShaderNodeOutputMaterial")
extra.name = "Second Output"
emission = several.node_tree.nodes.new("ShaderNodeEmission")
several.node_tree.links.new(emission.outputs[0], extra.inputs["Surface"])
several.node_tree.nodes["Material Output"].is_active_output = True
objects = [mesh("A", no_output), mesh("B", no_surface), mesh("C", linked), mesh("D", several)]
# E shares D's material but has another TAM: a warning, and D's group stays (no switching back and forth).
other = load_tam(sys.argv[3], "other")
shared = mesh("E", several)
shared.tam_hatching.tam = other
links_before = {m.name: links_of(m) for m in (no_output, no_surface, linked, several)}
for ob in [*objects, shared]:
    ob.select_set(True)
res["result"] = sorted(bpy.ops.tam.hatch_materials())
bpy.context.view_layer.update()
res["shared_group"] = group_nodes(several)[0].node_tree.get(eevee_group.SOURCE_KEY) == tam
shared.hide_render = True
res["reports"] = list(jobs.REPORTS)
res["unchanged"] = {m.name: links_of(m) == links_before[m.name] for m in (no_output, no_surface, linked)}
res["several_hatched"] = [n.name for n in group_nodes(several)]
res["several_target"] = [lk.to_node.name for n in group_nodes(several) for lk in n.outputs["Shader"].links]
res["second_output_untouched"] = extra.inputs["Surface"].links[0].from_node == emission

# Nothing hatchable at all: an error, nothing changed.
shared.select_set(False)
for ob in objects:
    ob.select_set(ob.name in ("A", "B"))
jobs.REPORTS.clear()
try:
    bpy.ops.tam.hatch_materials()
    res["none_hatchable"] = "finished"
except RuntimeError as exc:
    res["none_hatchable"] = str(exc)

# The drivers follow the camera: a new lens and resolution give a new footprint.
group = group_nodes(several)[0].node_tree
cam.data.lens = 85.0
scene.render.resolution_x = 96
bpy.context.view_layer.update()
res["footprint"] = [group.nodes["Footprint"].outputs[0].default_value, eevee_group.footprint(scene)[0]]
cam.data.type = "ORTHO"
cam.data.ortho_scale = 3.0
bpy.context.view_layer.update()
res["ortho"] = [
    group.nodes["Footprint"].outputs[0].default_value,
    3.0 / 96,
    group.nodes["Orthographic"].outputs[0].default_value,
]
cam.data.type = "PERSP"
# Relative stroke size: an image 960 pixels tall draws strokes twice as wide (the footprint doubles).
res["stroke_size"] = {}
for mode in ("RELATIVE", "ABSOLUTE"):
    scene.tam_hatching.stroke_size = mode
    scene.render.resolution_x, scene.render.resolution_y = 1280, 960
    bpy.context.view_layer.update()
    foot = group.nodes["Footprint"].outputs[0].default_value
    res["stroke_size"][mode] = [foot, eevee_group.footprint(scene)[0]]
scene.tam_hatching.stroke_size = "RELATIVE"
scene.render.resolution_x, scene.render.resolution_y = 96, 128
bpy.context.view_layer.update()


def image_digest():
    return sorted(
        hashlib.sha256(tam_images.image_pixels(img).tobytes()).hexdigest()
        for img in bpy.data.images
        if img.get(tam_images.HASH_KEY)
    )


# Editing a hatched mesh measures its UV density again.
dense = objects[3]
density_before = dense[eevee_group.DENSITY_PROP]
uv = dense.data.uv_layers.active.data
for loop in uv:
    loop.uv = (loop.uv[0] * 0.5, loop.uv[1] * 0.5)
dense.data.update()
bpy.context.view_layer.update()
res["density"] = [density_before, dense[eevee_group.DENSITY_PROP]]

# Updating the object's TAM updates its images (same images, new pixels).
carrier = objects[3].tam_hatching.tam
names_before, digest_before = sorted(i.name for i in bpy.data.images), image_digest()
tam_assets.write_tam(carrier, tamfile.load(sys.argv[3]))
bpy.context.view_layer.update()
res["images_same_names"] = sorted(i.name for i in bpy.data.images) == names_before
res["images_changed"] = image_digest() != digest_before

# The TAM deleted while in use: the group keeps its images and still draws.
digest_kept = image_digest()
bpy.data.node_groups.remove(carrier)
bpy.context.view_layer.update()
res["status"] = eevee_operators.group_status(group)
res["images_kept"] = image_digest() == digest_kept
objects[3].location = (0, 0, 0)
for ob in objects[:3]:
    ob.hide_render = True
res["render"] = render_png(f"{out}/deleted_tam.png")
emit(res)
