"""Blender snippet of tests/render/test_world_probe.py (MISSING)."""

from typing import TYPE_CHECKING

import tam_hatching
from tam_hatching import compat
from tam_hatching.render import scene_shading

if TYPE_CHECKING:
    from ..child import bpy, emit


tam_hatching.register()
bpy.ops.wm.read_homefile(use_empty=True)
scene = bpy.context.scene
bpy.ops.mesh.primitive_cube_add()
cube = bpy.context.object
m = bpy.data.materials.new("brick")
compat.use_node_tree(m)
tex = m.node_tree.nodes.new("ShaderNodeTexImage")
tex.image = bpy.data.images.new("bricks.png", 8, 8)
m.node_tree.links.new(tex.outputs["Color"], m.node_tree.nodes["Principled BSDF"].inputs["Base Color"])
cube.data.materials.append(m)
rows = [scene_shading.missing_images(scene, bpy.context.view_layer.objects)]  # the image has pixels
tex.image.source = "FILE"
tex.image.filepath = "/nonexistent/bricks.png"
rows.append(scene_shading.missing_images(scene, bpy.context.view_layer.objects))
emit(rows)
