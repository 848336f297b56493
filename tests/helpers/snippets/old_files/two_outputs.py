"""Blender snippet of tests/render/test_old_files.py (TWO_OUTPUTS), run after scene_prelude,
old_files/top_view.
"""

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from ..child import bpy
    from ..scene_prelude import (
        compat,
    )


def two_outputs(name, cycles_target):
    """A dark Diffuse BSDF on the Cycles output (made active), a white Principled BSDF on EEVEE's."""
    m = bpy.data.materials.new(name)
    compat.use_node_tree(m)
    nt = m.node_tree
    nt.nodes.clear()
    cycles = nt.nodes.new("ShaderNodeOutputMaterial")
    cycles.target = cycles_target
    dark = nt.nodes.new("ShaderNodeBsdfDiffuse")
    dark.inputs["Color"].default_value = (0.03, 0.03, 0.03, 1.0)
    nt.links.new(dark.outputs[0], cycles.inputs["Surface"])
    eevee = nt.nodes.new("ShaderNodeOutputMaterial")
    eevee.target = "EEVEE"
    white = nt.nodes.new("ShaderNodeBsdfPrincipled")
    white.inputs["Base Color"].default_value = (1.0, 1.0, 1.0, 1.0)
    nt.links.new(white.outputs[0], eevee.inputs["Surface"])
    nt.nodes.active = cycles
    m.diffuse_color = (0.03, 0.03, 0.03, 1.0)
    return m, eevee
