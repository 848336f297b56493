"""Blender snippet of tests/render/test_old_files.py (MIX_SHADERS), run after scene_prelude,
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
    from .top_view import EEVEE, low_poly_sphere, out, render_both


def mixed(name, second):
    """White Diffuse BSDF mixed half and half with `second` (a shader type, or None: nothing)."""
    m = bpy.data.materials.new(name)
    compat.use_node_tree(m)
    nt = m.node_tree
    nt.nodes.clear()
    out_node = nt.nodes.new("ShaderNodeOutputMaterial")
    diffuse = nt.nodes.new("ShaderNodeBsdfDiffuse")
    diffuse.inputs["Color"].default_value = (1.0, 1.0, 1.0, 1.0)
    mix = nt.nodes.new("ShaderNodeMixShader")
    mix.inputs["Fac"].default_value = 0.5
    nt.links.new(diffuse.outputs[0], mix.inputs[1])
    if second is not None:
        nt.links.new(nt.nodes.new(second).outputs[0], mix.inputs[2])
    nt.links.new(mix.outputs[0], out_node.inputs["Surface"])
    m.diffuse_color = (1.0, 1.0, 1.0, 1.0)  # the viewport colour, which stood in for the mix
    return m, nt, diffuse, out_node


materials = [mixed("glossy_mix", "ShaderNodeBsdfGlossy"), mixed("half_empty", None)]
for x, (m, *_) in zip((-1.35, 1.35), materials, strict=False):
    low_poly_sphere(x, m)
ee, tam = render_both("mix")
# The control: the spheres as the viewport colour (white) draws them, what the tone read before.
for _m, nt, diffuse, out_node in materials:
    nt.links.new(diffuse.outputs[0], out_node.inputs["Surface"])
scene.render.engine = EEVEE
emit([ee, tam, render_png(f"{out}/mix_white_eevee.png")])
