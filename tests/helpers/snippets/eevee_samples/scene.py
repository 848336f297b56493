"""Blender snippet of tests/nodes/test_eevee_samples.py (SCENE)."""

import sys
from typing import TYPE_CHECKING

import tam_hatching
from tam_hatching import compat
from tam_hatching.nodes import eevee_materials

if TYPE_CHECKING:
    from ..child import bpy, emit


tam_hatching.register()  # the factory startup scene: its camera and light

out = sys.argv[1]
scene = bpy.context.scene
for ob in list(bpy.data.objects):
    if ob.type == "MESH":
        bpy.data.objects.remove(ob)
bpy.ops.mesh.primitive_plane_add(size=12.0)
plane = bpy.context.object
bpy.ops.mesh.primitive_uv_sphere_add(radius=1.0, location=(0, 0, 1))
bpy.ops.object.shade_smooth()
sphere = bpy.context.object
for ob in (plane, sphere):
    m = bpy.data.materials.new(ob.name)
    compat.use_node_tree(m)
    ob.data.materials.append(m)
light = next(o for o in scene.objects if o.type == "LIGHT")
light.data.type = "SUN"
light.data.energy = 4.0
scene.view_settings.view_transform = "AgX"
r = scene.render
r.resolution_x, r.resolution_y, r.resolution_percentage = 240, 136, 100
r.film_transparent = True
r.dither_intensity = 0.0
r.engine = compat.EEVEE_ENGINE


def render(name, samples):
    scene.eevee.taa_render_samples = samples
    r.filepath = f"{out}/{name}.png"
    bpy.ops.render.render(write_still=True)
    return r.filepath


res = {"plain 8": render("plain8", 8), "plain 1": render("plain1", 1)}
scene.eevee.taa_render_samples = 8
bpy.ops.object.select_all(action="DESELECT")
for ob in (plane, sphere):
    ob.select_set(True)
bpy.context.view_layer.objects.active = plane
res["hatch"] = sorted(bpy.ops.tam.hatch_materials())
res["note AgX 8"] = eevee_materials.samples_note(scene)
res["hatched 8"] = render("hatched8", 8)
res["hatched 1"] = render("hatched1", 1)
res["note AgX 1"] = eevee_materials.samples_note(scene)
scene.eevee.taa_render_samples = 8
scene.view_settings.view_transform = "Standard"
res["note Standard 8"] = eevee_materials.samples_note(scene)
emit(res)
