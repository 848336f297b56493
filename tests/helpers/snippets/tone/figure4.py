"""Blender snippet of tests/render/test_tone.py (FIGURE4), run after scene_prelude."""

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from ..child import bpy, emit
    from ..scene_prelude import (
        add_camera,
        add_sun,
        aim_sun,
        load_tam,
        math,
        render_png,
        setup_render,
        sys,
    )

tam_path, out, bias = sys.argv[1], sys.argv[2], float(sys.argv[3])
setup_render(res=200)
tam = load_tam(tam_path)
bpy.ops.mesh.primitive_uv_sphere_add(segments=24, ring_count=12, radius=1.0)
bpy.ops.object.shade_smooth()
ob = bpy.context.object
ob.tam_hatching.tam = tam
ob.tam_hatching.stroke_scale = 3.0
ob.tam_hatching.lod_bias = bias
add_camera(location=(0, -4.0, 0), rotation=(math.pi / 2, 0, 0))
# Light 60 degrees off the view: the sphere's darkness spans 0..1 around a mean near 0.5.
aim_sun(add_sun(), (math.sin(math.radians(60)), math.cos(math.radians(60)), 0.0))
res = {}
for scheme in ("BLEND6", "VOLUME", "THRESHOLD"):
    ob.tam_hatching.scheme = scheme
    res[scheme] = render_png(f"{out}/{scheme}.png")
emit(res)
