"""Blender snippet of tests/render/test_frame_work.py (OPAQUE), run after scene_prelude."""

from typing import TYPE_CHECKING

from tam_hatching.render import shaders

if TYPE_CHECKING:
    from ..child import bpy, emit
    from ..scene_prelude import (
        add_camera,
        add_plane,
        add_sun,
        aim_sun,
        compat,
        load_tam,
        math,
        render_png,
        scene,
        setup_render,
        sys,
    )

tam_path, out = sys.argv[1], sys.argv[2]
setup_render(res=96)
tam = load_tam(tam_path, "opaque")
mat = bpy.data.materials.new("m")
compat.use_node_tree(mat)
bsdf = mat.node_tree.nodes["Principled BSDF"]
floor = add_plane(size=6.0, tam=tam, scale=2.0)
bpy.ops.mesh.primitive_monkey_add(size=1.5, location=(0.0, 0.0, 0.8))
bpy.ops.object.shade_smooth()
for ob in (floor, bpy.context.object):
    ob.tam_hatching.tam = tam
    ob.data.materials.append(mat)
add_camera(location=(0, -6.0, 4.0), rotation=(math.radians(58), 0, 0))
aim_sun(add_sun(), (0.5, 0.6, -1.0))
scene.tam_hatching.use_shadows = True
scene.tam_hatching.shadow_size = 512
# Alpha 1 draws with the shaders' opaque variants; alpha 0.99 with the cutting ones, which cut nothing at
# 0.99 (the 4x4 dither's highest threshold is 15.5 / 16).
for name, alpha in (("opaque", 1.0), ("cutting", 0.99)):
    bsdf.inputs["Alpha"].default_value = alpha
    render_png(f"{out}/{name}.png")

emit(
    {
        "hatch": sorted(
            k[4] for k in shaders._SHADERS
        ),  # (scheme, levels, alpha image, modulation, opaque, ...)
        "depth": sorted(k[1] for k in shaders._DEPTH_SHADERS),
    }
)
