"""Blender snippet of tests/render/test_old_files.py (MATERIAL_OVERRIDE), run after scene_prelude,
old_files/top_view.
"""

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from ..child import bpy, emit
    from ..scene_prelude import (
        compat,
        render_png,
        scene,
    )
    from .top_view import EEVEE, low_poly_sphere, out, render_both, white_material

white = white_material()
low_poly_sphere(-1.35, white)
bare = low_poly_sphere(1.35, white)
bare.data.materials.clear()  # no slot at all: the override still draws it
clay = bpy.data.materials.new("clay")
compat.use_node_tree(clay)
nt = clay.node_tree
nt.nodes.clear()
out_node = nt.nodes.new("ShaderNodeOutputMaterial")
diffuse = nt.nodes.new("ShaderNodeBsdfDiffuse")
diffuse.inputs["Color"].default_value = (0.12, 0.12, 0.12, 1.0)
nt.links.new(diffuse.outputs[0], out_node.inputs["Surface"])
clay.diffuse_color = (0.12, 0.12, 0.12, 1.0)
bpy.context.view_layer.material_override = clay
ee, tam = render_both("override")
# The control: the spheres as their own materials draw them (white, and the default grey), what the tone
# read before.
bpy.context.view_layer.material_override = None
scene.render.engine = EEVEE
emit([ee, tam, render_png(f"{out}/override_own_eevee.png")])
