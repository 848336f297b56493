"""Blender snippet of tests/nodes/test_eevee_lapped.py (TORUS), run after scene_prelude,
eevee_lapped/torus_head, form/torus_view_prelude and form/principal_directions_prelude.
"""

import time
from typing import TYPE_CHECKING

from tam_hatching.nodes import eevee_group, eevee_materials

if TYPE_CHECKING:
    from ..child import bpy, emit
    from ..form.principal_directions_prelude import principal_directions
    from ..form.torus_view_prelude import add_torus
    from ..scene_prelude import add_sun, compat, math, render_png, scene
    from .torus_head import out, step

add_sun(theta=math.radians(50), phi=math.radians(30), energy=2.0)
torus = add_torus()
torus.tam_hatching.tile_variation = False  # the group has no tile patches: the same tiling as the engine
m = bpy.data.materials.new("white")
compat.use_node_tree(m)
bsdf = m.node_tree.nodes["Principled BSDF"]
bsdf.inputs["Base Color"].default_value = (0.8, 0.8, 0.8, 1.0)
bsdf.inputs["Roughness"].default_value = 1.0
torus.data.materials.append(m)
result = {"directions": principal_directions(torus, step).tolist()}
bpy.ops.object.select_all(action="DESELECT")
torus.select_set(True)
bpy.context.view_layer.objects.active = torus
result["unwrap"] = sorted(bpy.ops.tam.unwrap_for_hatching(method="LAPPED"))
result["engine"] = render_png(f"{out}/engine.png")
scene.render.engine = eevee_group.EEVEE_ENGINE
scene.eevee.taa_render_samples = 1
result["plain"] = render_png(f"{out}/plain.png")
assert eevee_materials.hatch_objects([torus], scene).changed
t0 = time.perf_counter()
result["lapped"] = render_png(f"{out}/lapped.png")
result["lapped seconds"] = time.perf_counter() - t0
# The control: the group without its patch path (Attributes the mesh lacks read 0).
group = eevee_materials.hatching_nodes(m)[0].node_tree
for node in group.nodes:
    if node.bl_idname == "ShaderNodeAttribute" and node.attribute_name.startswith("TAM_lapped"):
        node.attribute_name = "TAM_missing"
result["no patches"] = render_png(f"{out}/no_patches.png")
emit(result)
