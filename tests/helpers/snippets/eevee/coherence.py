"""Blender snippet of tests/nodes/test_eevee.py (COHERENCE), run after scene_prelude, eevee/eevee_prelude."""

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
        sys,
    )
    from .eevee_prelude import (
        group_nodes,
        hatch,
        setup_eevee,
        white_material,
    )

tam_path, out = sys.argv[1], sys.argv[2]
setup_eevee(res=128)
tam = load_tam(tam_path)
bpy.ops.mesh.primitive_uv_sphere_add(segments=32, ring_count=16, radius=1.0)
bpy.ops.object.shade_smooth()
ob = bpy.context.object
ob.tam_hatching.tam = tam
ob.tam_hatching.stroke_scale = 3.0
m = white_material(ob)
add_camera(location=(0, -4.2, 0), rotation=(math.pi / 2, 0, 0))
aim_sun(add_sun(energy=3.0), (0.6, 1.0, -0.7))
hatch([ob])
node = group_nodes(m)[0]
pairs = []
for i, base in enumerate((0.0, 0.15, 0.3, 0.45, 0.6)):
    names = []
    for j, off in enumerate((base, base + 1.0 / 64.0)):
        node.inputs["Tone Offset"].default_value = off
        names.append(render_png(f"{out}/{i}_{j}.png"))
    pairs.append(names)
emit(pairs)
