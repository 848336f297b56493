"""Blender snippet of tests/render/test_saved_default.py (PRELUDE)."""

import sys
from typing import TYPE_CHECKING

import tam_hatching
from tam_hatching.assets import datablocks as assets

if TYPE_CHECKING:
    from ..child import bpy


tam_hatching.register()
out = sys.argv[1]


def carriers():
    return sorted((ng.name, ng.get(assets.DEFAULT_KEY, "")) for ng in bpy.data.node_groups)


def render(path):
    sc = bpy.context.scene
    sc.render.filepath = path
    bpy.ops.render.render(write_still=True)
