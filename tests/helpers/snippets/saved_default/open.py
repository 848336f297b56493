"""Blender snippet of tests/render/test_saved_default.py (OPEN), run after saved_default/prelude."""

import os
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from ..child import bpy, emit
    from .prelude import carriers, out, render

bpy.ops.wm.open_mainfile(filepath=out + "/scene.blend")
res = {"carriers": carriers()}
render(out + "/after.png")
res["cache"] = sorted(os.listdir(os.environ["TAM_HATCHING_CACHE"]))
emit(res)
