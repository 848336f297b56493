"""Blender snippet of tests/render/test_tone.py (COHERENCE), run after scene_prelude."""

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

tam_path, scheme, out = sys.argv[1], sys.argv[2], sys.argv[3]
setup_render(res=160)
tam = load_tam(tam_path)
bpy.ops.mesh.primitive_uv_sphere_add(segments=32, ring_count=16, radius=1.0)
bpy.ops.object.shade_smooth()
ob = bpy.context.object
ob.tam_hatching.tam = tam
ob.tam_hatching.scheme = scheme
ob.tam_hatching.stroke_scale = 3.0
add_camera(location=(0, -4.2, 0), rotation=(math.pi / 2, 0, 0))
# Light from the camera's side, above and to the left.
aim_sun(add_sun(), (0.6, 1.0, -0.7))
pairs = []
for i, base in enumerate((0.0, 0.15, 0.3, 0.45, 0.6)):
    names = []
    for j, off in enumerate((base, base + 1.0 / 64.0)):
        ob.tam_hatching.tone_offset = off
        names.append(render_png(f"{out}/{scheme}_{i}_{j}.png"))
    pairs.append(names)
emit(pairs)
