"""Blender snippet of tests/render/test_uv_islands.py
(test_the_object_panel_notes_uv_islands_of_uneven_density()).
"""

from typing import TYPE_CHECKING

import tam_hatching
from tam_hatching.render import mesh_batches

if TYPE_CHECKING:
    from ..child import bpy, emit

tam_hatching.register()
bpy.ops.mesh.primitive_cube_add()
cube = bpy.context.object
layer = cube.data.uv_layers.active
even = mesh_batches.uv_density_note(cube.data, layer)
for loop in cube.data.loops:  # the first face's island shrunk 5x in UV
    if loop.index < 4:
        layer.uv[loop.index].vector *= 0.2
emit([even, mesh_batches.uv_density_note(cube.data, layer)])
