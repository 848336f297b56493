"""Blender snippet of tests/ui/test_panels.py (test_sidebar_stroke_fields_mirror_the_generate_operator())."""

from typing import TYPE_CHECKING

import addon_utils

if TYPE_CHECKING:
    from ..child import bpy, emit

addon_utils.enable("tam_hatching", default_set=False)
from tam_hatching.assets import operators  # noqa: E402  (after enable, as it ran)


def spec(prop):
    keys = ("type", "subtype", "default", "hard_min", "hard_max", "name")
    return {k: getattr(prop, k, None) for k in keys}


op = bpy.ops.tam.generate.get_rna_type().properties
wm = bpy.types.WindowManager.tam_hatching.keywords["type"].bl_rna.properties
emit({name: [spec(op[name]), spec(wm["gen_" + name])] for name in operators.STROKE_FIELDS})
addon_utils.disable("tam_hatching")
