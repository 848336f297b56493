"""Blender snippet of tests/nodes/test_eevee.py (SATURATED), run after scene_prelude, eevee/eevee_prelude."""

from typing import TYPE_CHECKING

from tam_hatching.nodes import view_curve

if TYPE_CHECKING:
    from ..child import bpy, emit
    from ..scene_prelude import (
        add_camera,
        add_sun,
        aim_sun,
        load_tam,
        math,
        render_png,
        scene,
        sys,
    )
    from .eevee_prelude import (
        eevee_group,
        hatch,
        setup_eevee,
        white_material,
    )

tam_path, out, res = sys.argv[1], sys.argv[2], int(sys.argv[3])
setup_eevee(res=res, view="AgX")
world = bpy.data.worlds.new("grey")
world.color = (0.1, 0.1, 0.1)
scene.world = world
tam = load_tam(tam_path)
bpy.ops.mesh.primitive_uv_sphere_add(segments=32, ring_count=16, radius=1.0, location=(0, 0, 1))
bpy.ops.object.shade_smooth()
sphere = bpy.context.object
bpy.ops.mesh.primitive_plane_add(size=8)
floor = bpy.context.object
for ob, colour in ((sphere, (0.8, 0.02, 0.02, 1.0)), (floor, (0.05, 0.7, 0.05, 1.0))):
    ob.tam_hatching.tam = tam
    ob.tam_hatching.stroke_scale = 4.0
    ob.tam_hatching.tile_variation = False
    white_material(ob, color=colour)
aim_sun(add_sun(energy=5.0), (0.3, 0.5, -0.8))
add_camera(location=(0, -7, 3.5), rotation=(math.radians(68), 0, 0))
paths = {"plain": render_png(f"{out}/plain.png")}
floor.hide_render = True
paths["sphere"] = render_png(f"{out}/sphere.png")
floor.hide_render = False
hatch([sphere, floor])
paths["hatched"] = render_png(f"{out}/hatched.png")
paths["lookup nodes"] = sum(
    n.name.startswith(eevee_group.LUT_NODE) for g in bpy.data.node_groups for n in g.nodes
)
# The control: the group built without the colour lookup (the grey curve per channel alone).
view_curve.color_management.luma_correction = lambda scene: None
for g in bpy.data.node_groups:
    if eevee_group.VIEW_KEY in g:
        g[eevee_group.VIEW_KEY] = "measured again"
hatch([sphere, floor])
paths["without lookup"] = render_png(f"{out}/without.png")
emit(paths)
