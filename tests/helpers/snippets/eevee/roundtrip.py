"""Blender snippet of tests/nodes/test_eevee.py (ROUNDTRIP), run after scene_prelude,
eevee/eevee_prelude, eevee/state.
"""

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from ..child import bpy, emit
    from ..scene_prelude import (
        load_tam,
        sys,
    )
    from .eevee_prelude import (
        jobs,
        setup_eevee,
        white_material,
    )
    from .state import state

tam_path, out = sys.argv[1], sys.argv[2]
setup_eevee(res=64)
tam = load_tam(tam_path)
bpy.ops.mesh.primitive_uv_sphere_add(segments=16, ring_count=8)
sphere = bpy.context.object
m = white_material(sphere, "Sphere Material")
# Something more than the default tree: a texture into the base colour.
noise = m.node_tree.nodes.new("ShaderNodeTexNoise")
m.node_tree.links.new(noise.outputs["Color"], m.node_tree.nodes["Principled BSDF"].inputs["Base Color"])
bpy.ops.mesh.primitive_plane_add(size=4)
plane = bpy.context.object  # no material
for ob in (sphere, plane):
    ob.tam_hatching.tam = tam
    ob.select_set(True)
bpy.context.view_layer.objects.active = sphere


res = {"before": state(plane)}
bpy.ops.ed.undo_push(message="before hatching")
assert bpy.ops.tam.hatch_materials() == {"FINISHED"}
bpy.ops.ed.undo_push(message="Hatch Materials (EEVEE)")
res["hatched"] = state(plane)
assert bpy.ops.tam.remove_hatching() == {"FINISHED"}
bpy.ops.ed.undo_push(message="Remove Hatching")
res["removed"] = state(plane)
bpy.ops.ed.undo()  # back to hatched
sphere, plane = bpy.data.objects["Sphere"], bpy.data.objects["Plane"]
res["undo_remove"] = state(plane)
bpy.ops.ed.undo()  # back to before
sphere, plane = bpy.data.objects["Sphere"], bpy.data.objects["Plane"]
res["undo_hatch"] = state(plane)
for ob in (sphere, plane):
    ob.select_set(True)
assert bpy.ops.tam.hatch_materials() == {"FINISHED"}
res["hatched_again"] = state(plane)
bpy.ops.wm.save_as_mainfile(filepath=f"{out}/hatched.blend")
res["reports"] = jobs.REPORTS
emit(res)
