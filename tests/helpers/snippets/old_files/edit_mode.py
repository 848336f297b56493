"""Blender snippet of tests/render/test_old_files.py (EDIT_MODE), run after scene_prelude,
old_files/top_view.
"""

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from ..child import bpy, emit
    from .top_view import low_poly_sphere, render_both, white_material

white = white_material()
low_poly_sphere(-1.35, white)
edited = low_poly_sphere(1.35, white)
bpy.ops.object.select_all(action="DESELECT")
edited.select_set(True)
bpy.context.view_layer.objects.active = edited
bpy.ops.object.mode_set(mode="EDIT")  # as a file saved in Edit Mode opens
mode = edited.mode
ee, tam = render_both("edit_mode")
emit([ee, tam, mode])
