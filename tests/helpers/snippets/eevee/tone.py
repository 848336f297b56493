"""Blender snippet of tests/nodes/test_eevee.py (TONE), run after scene_prelude, eevee/eevee_prelude."""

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
        scene,
        sys,
    )
    from .eevee_prelude import (
        hatch,
        setup_eevee,
        white_material,
    )

tam_path, out, res = sys.argv[1], sys.argv[2], int(sys.argv[3])
setup_eevee(res=res, view=sys.argv[4] if len(sys.argv) > 4 else "Standard")
world = bpy.data.worlds.new("grey")
world.color = (0.05, 0.05, 0.05)
scene.world = world
tam = load_tam(tam_path)
bpy.ops.mesh.primitive_uv_sphere_add(segments=32, ring_count=16, radius=1.0, location=(0, 0, 1))
bpy.ops.object.shade_smooth()
sphere = bpy.context.object
bpy.ops.mesh.primitive_plane_add(size=8)
plane = bpy.context.object
for ob in (sphere, plane):
    ob.tam_hatching.tam = tam
    ob.tam_hatching.stroke_scale = 4.0
    # The same tiling as the engine's: the node path takes its object offset but has no islands or patches.
    ob.tam_hatching.tile_variation = False
    white_material(ob)
sun = aim_sun(add_sun(energy=2.0), (0.4, 0.6, -0.7))
point = bpy.data.objects.new("point", bpy.data.lights.new("point", "POINT"))
point.data.energy = 150.0
point.location = (-3, -2, 3)
scene.collection.objects.link(point)
add_camera(location=(0, -7, 3.5), rotation=(math.radians(68), 0, 0))
paths = {"plain": render_png(f"{out}/plain.png")}
hatch([sphere, plane])
paths["hatched"] = render_png(f"{out}/hatched.png")
scene.render.engine = "TAM_HATCHING"
scene.tam_hatching.use_shadows = True  # as EEVEE: the sun and the point light cast shadows
paths["engine"] = render_png(f"{out}/engine.png")
emit(paths)
