"""Blender snippet of tests/render/test_pipeline.py (SUZANNE), run after scene_prelude."""

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from ..child import bpy, emit
    from ..scene_prelude import (
        add_camera,
        add_sun,
        aim_sun,
        math,
        render_png,
        scene,
        setup_render,
        sys,
    )

out = sys.argv[1]
setup_render(res=160, tones=16, size=64, levels=2)  # the built-in default TAM, small: quick to generate
bpy.ops.mesh.primitive_monkey_add(size=2)
ob = bpy.context.object
ob.modifiers.new("subsurf", "SUBSURF").render_levels = 1
bpy.ops.object.shade_smooth()
add_camera(location=(0, -5.5, 0.3), rotation=(math.radians(87), 0, 0))
aim_sun(add_sun(), (0.5, 1.0, -0.6))
scene.tam_hatching.use_shadows = True
res = {}
for scheme in ("VOLUME", "THRESHOLD", "BLEND6"):
    ob.tam_hatching.scheme = scheme
    res[scheme] = render_png(f"{out}/suzanne_{scheme}.png")
ob.tam_hatching.scheme = "VOLUME"
ob.tam_hatching.lighting = "VERTEX"
gouraud = render_png(f"{out}/suzanne_vertex_lighting.png")
emit({"files": res, "gouraud": gouraud, "version": bpy.app.version_string})
