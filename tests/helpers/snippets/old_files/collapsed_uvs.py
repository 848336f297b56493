"""Blender snippet of tests/render/test_old_files.py (COLLAPSED_UVS), run after scene_prelude,
old_files/top_view.
"""

from typing import TYPE_CHECKING

import bmesh

from tam_hatching.render import mesh_batches

if TYPE_CHECKING:
    from ..child import emit
    from ..scene_prelude import (
        math,
        np,
        render_png,
        scene,
    )
    from .top_view import low_poly_sphere, out, render_both, white_material


white = white_material()
sun = next(o for o in scene.objects if o.type == "LIGHT")
sun.rotation_euler = (math.radians(40.0), 0.0, 0.0)  # mid tones, where a TAM is mostly paper
mapped = low_poly_sphere(-1.35, white)
collapsed = low_poly_sphere(1.35, white)
# A map a script or importer added and never filled: every corner at (0, 0).
for layer in list(collapsed.data.uv_layers):
    collapsed.data.uv_layers.remove(layer)
bm = bmesh.new()
bm.from_mesh(collapsed.data)
bm.loops.layers.uv.new("UVMap")
bm.to_mesh(collapsed.data)
bm.free()
uv = np.zeros(len(collapsed.data.loops) * 2, np.float32)
collapsed.data.uv_layers.active.data.foreach_get("uv", uv)
ee, tam = render_both("collapsed_uvs")
# The control: the collapsed map hatched as it is (the fallback off; the corners moved, so that the mesh's
# arrays are read again rather than kept from the frame before).
mesh_batches.MAX_COLLAPSED_UV_SHARE = 2.0
collapsed.data.uv_layers.active.data.foreach_set("uv", np.full(len(uv), 0.5, np.float32))
as_mapped = render_png(f"{out}/collapsed_as_mapped_tam.png")
emit([ee, tam, float(np.abs(uv).max()), as_mapped])
