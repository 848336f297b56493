"""Blender snippet of tests/ui/test_panels.py (test_panel_settings_exist())."""

from typing import TYPE_CHECKING

import addon_utils

if TYPE_CHECKING:
    from ..child import bpy, emit

addon_utils.enable("tam_hatching", default_set=False)
have = set()
for owner in (bpy.types.Scene, bpy.types.Object, bpy.types.WindowManager):
    group = getattr(owner, "tam_hatching", None)
    if group is not None:
        have |= set(group.keywords["type"].bl_rna.properties.keys())
emit(sorted(have))
addon_utils.disable("tam_hatching")
