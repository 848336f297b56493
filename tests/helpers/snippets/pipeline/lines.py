"""Blender snippet of tests/render/test_pipeline.py (LINES), run after scene_prelude."""

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from ..child import bpy, emit
    from ..scene_prelude import (
        add_camera,
        add_sun,
        math,
        render_png,
        scene,
        setup_render,
        sys,
    )

out = sys.argv[1]
setup_render(res=96, tones=16, size=64, levels=2)
bpy.ops.mesh.primitive_cube_add(size=1.0)
cube = bpy.context.object
cube.rotation_euler = (math.radians(35), 0.0, math.radians(45))  # two faces in view, a crease between
cube.tam_hatching.ambient = 1.0  # paper everywhere: only lines can ink
add_camera(location=(0, 0, 5), ortho=2.5)
add_sun()
s = scene.tam_hatching
res = {"off": render_png(f"{out}/off.png")}
s.use_lines = True
s.line_width = 2.0
s.use_creases = False
res["silhouette"] = render_png(f"{out}/silhouette.png")
s.use_creases = True
res["creases"] = render_png(f"{out}/creases.png")
s.line_color = (1.0, 0.0, 0.0)
res["red"] = render_png(f"{out}/red.png")
emit(res)
