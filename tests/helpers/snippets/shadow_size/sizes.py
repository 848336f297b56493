"""Blender snippet of tests/render/test_shadow_size.py (SIZES), run after scene_prelude."""

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from ..child import bpy, emit
    from ..scene_prelude import (
        add_camera,
        add_plane,
        add_sun,
        aim_sun,
        load_tam,
        math,
        np,
        pipeline,
        render_png,
        scene,
        setup_render,
        sys,
    )

tam_path, out, res = sys.argv[1], sys.argv[2], int(sys.argv[3])
setup_render(res=res)
tam = load_tam(tam_path, "sizes")
floor = add_plane(size=6.0, tam=tam, scale=2.0)
bpy.ops.mesh.primitive_cube_add(size=1.0, location=(0.0, 0.0, 0.8))
bpy.context.object.tam_hatching.tam = tam
cam = add_camera(location=(0, -6.0, 4.0), rotation=(math.radians(56), 0, 0))
aim_sun(add_sun(), (0.5, 0.6, -1.0))
scene.tam_hatching.use_shadows = True
scene.tam_hatching.shadow_size = 4096
full_size = pipeline.sun_shadow_size
result = {}
for name, scale in (("far", 1.0), ("near", 0.5)):
    cam.location = (0.0, -6.0 * scale, 4.0 * scale)
    bpy.context.view_layer.update()
    dg = bpy.context.evaluated_depsgraph_get()
    items = pipeline.collect_items(dg)
    lo, hi = pipeline.world_bounds(items)
    screen = (pipeline.camera_view(dg, cam, res, res), res, res)
    size = pipeline.sun_shadow_size(4096, (lo, hi), screen)
    # The nearest point of the bounds, and a pixel's width there (50 mm lens on a 36 mm sensor).
    box = [(a, b, c, 1.0) for a in (lo[0], hi[0]) for b in (lo[1], hi[1]) for c in (lo[2], hi[2])]
    corners = np.array(box)
    depth = float(-(corners @ np.asarray(cam.matrix_world.inverted()).T)[:, 2].max())
    pixel = depth * 36.0 / 50.0 / res
    texel = float(np.linalg.norm(hi - lo)) / size  # the map spans the bounds' diagonal
    result[name] = {"depth": depth, "size": size, "texel": texel, "pixel": pixel}
    render_png(f"{out}/{name}.png")
    pipeline.sun_shadow_size = lambda size, bounds, screen: size  # the Shadow Map Size as it is
    render_png(f"{out}/{name}_full.png")
    pipeline.sun_shadow_size = full_size
emit(result)
