"""Blender snippet of tests/render/test_lapped_on_render.py (CACHED), run after scene_prelude."""

import os
import time
from typing import TYPE_CHECKING

from tam_hatching.render import lapped_on_render

if TYPE_CHECKING:
    from ..child import bpy, emit
    from ..scene_prelude import add_camera, add_sun, load_tam, math, pipeline, render_png, setup_render, sys

tam_path, out = sys.argv[1], sys.argv[2]
setup_render(res=160)
tam = load_tam(tam_path)
add_camera(location=(0, -4.5, 4.5), rotation=(math.pi / 4, 0, 0), ortho=3.0)
add_sun(theta=math.radians(50), phi=math.radians(30))
bpy.ops.mesh.primitive_torus_add(major_segments=192, minor_segments=64)  # 24,576 triangles
torus = bpy.context.object
torus.data.uv_layers.remove(torus.data.uv_layers[0])
torus.tam_hatching.tam = tam
torus.tam_hatching.stroke_scale = 4.0
r = {}
for name in sys.argv[3:]:
    if name == "empty cache":  # the control: nothing on disk, nothing in memory
        os.environ["TAM_HATCHING_CACHE"] = os.environ["TAM_HATCHING_CACHE"] + "-empty"
        lapped_on_render._MEMORY.clear()
        pipeline._RENDER_ARRAYS.clear()  # the frames' arrays, which keep their patched twin
    print(f"-- {name}", flush=True)
    t0 = time.perf_counter()
    r[name] = render_png(f"{out}/{name}.png")
    r[name + " seconds"] = time.perf_counter() - t0
emit(r)
