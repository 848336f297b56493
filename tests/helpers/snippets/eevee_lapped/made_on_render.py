"""Blender snippet of tests/nodes/test_eevee_lapped.py (MADE_ON_RENDER), run after scene_prelude,
eevee_lapped/torus_head, form/torus_view_prelude and form/principal_directions_prelude.
"""

from typing import TYPE_CHECKING

from tam_hatching import jobs
from tam_hatching.nodes import eevee_group
from tam_hatching.render import mesh_batches

if TYPE_CHECKING:
    from ..child import bpy, emit
    from ..form.principal_directions_prelude import principal_directions
    from ..form.torus_view_prelude import add_torus
    from ..scene_prelude import add_sun, compat, math, render_png, scene
    from .torus_head import out, step

add_sun(theta=math.radians(50), phi=math.radians(30), energy=2.0)
torus = add_torus()
torus.tam_hatching.tile_variation = False
m = bpy.data.materials.new("white")
compat.use_node_tree(m)
bsdf = m.node_tree.nodes["Principled BSDF"]
bsdf.inputs["Base Color"].default_value = (0.8, 0.8, 0.8, 1.0)
bsdf.inputs["Roughness"].default_value = 1.0
torus.data.materials.append(m)


def state(mesh):
    return [
        mesh_batches.geometry_key(mesh),
        len(mesh.uv_layers),
        sorted(a.name for a in mesh.attributes),
        sorted(mesh.keys()),
    ]


def hatch(name):
    del jobs.REPORTS[:]
    r = sorted(bpy.ops.tam.hatch_materials())
    reports = list(jobs.REPORTS)
    result[name + " lapped"] = mesh_batches.has_lapped(torus.data)
    result[name + " uv maps"] = len(torus.data.uv_layers)
    result[name] = render_png(f"{out}/{name}.png")
    result[name + " reports"] = [m for _, m in reports]
    return r


result = {"directions": principal_directions(torus, step).tolist()}
bpy.ops.object.select_all(action="DESELECT")
torus.select_set(True)
bpy.context.view_layer.objects.active = torus
before = state(torus.data)
result["engine"] = render_png(f"{out}/engine.png")  # patches made on render, not written
scene.render.engine = eevee_group.EEVEE_ENGINE
scene.eevee.taa_render_samples = 1
# The control: Lapped Patches on Render off, so the engine draws the box projection and nothing is written.
scene.tam_hatching.lapped_on_render = False
hatch("setting off")
bpy.ops.tam.remove_hatching()
scene.tam_hatching.lapped_on_render = True
bpy.ops.ed.undo_push(message="before hatching")
hatch("written")
bpy.ops.ed.undo_push(message="Hatch Materials (EEVEE)")
bpy.ops.tam.remove_hatching()
bpy.ops.ed.undo_push(message="Remove Hatching")
result["removed"] = state(torus.data) == before
bpy.ops.ed.undo()  # back to hatched: the patches are there again
result["undo remove"] = mesh_batches.has_lapped(bpy.data.objects["Torus"].data)
bpy.ops.ed.undo()  # back to before: no patches
result["undo hatch"] = state(bpy.data.objects["Torus"].data) == before
emit(result)
