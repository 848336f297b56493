"""Blender snippet of tests/render/test_many_objects.py (SCENE), run after scene_prelude."""

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from ..child import bpy, emit
    from ..scene_prelude import (
        add_camera,
        add_plane,
        add_sun,
        aim_sun,
        load_tam,
        np,
        pipeline,
        render_png,
        scene,
        setup_render,
        sys,
    )

tam_path = sys.argv[1]
setup_render(res=384, res_y=216)
tam = load_tam(tam_path, "many")
bpy.ops.mesh.primitive_cube_add(size=1.0)
mesh = bpy.context.object.data
bpy.data.objects.remove(bpy.context.object)
cols, rows = 12, 6
cubes = []
for i in range(cols * rows):
    ob = bpy.data.objects.new(f"cube {i}", mesh)  # linked duplicates: one mesh
    r, c = divmod(i, cols)
    ob.location = (2.0 * (c - (cols - 1) / 2), 2.0 * (r - (rows - 1) / 2), 0.0)  # apart: sqrt(3) wide
    ob.rotation_euler = (0.3 * (i % 7), 0.2 * (i % 5), 0.1 * (i % 11))
    ob.tam_hatching.tam = tam
    ob.tam_hatching.scheme = ("VOLUME", "THRESHOLD", "BLEND6")[(i // 5) % 3]  # runs of five alike
    if i % 4 == 0:
        ob.tam_hatching.tone_gamma = 1.6
    scene.collection.objects.link(ob)
    cubes.append(ob)
add_camera(location=(0.0, 0.0, 20.0), ortho=2.0 * cols + 1.0)
aim_sun(add_sun(), (0.4, 0.3, -1.0))
render_png(bpy.app.tempdir + "warm.png")  # a GPU context, shaders compiled


def frame():
    return pipeline.render_image(bpy.context.evaluated_depsgraph_get())


paper = np.array([*scene.tam_hatching.paper_color, 1.0], np.float32)
full = frame()
solo_checks = []
for k in (0, 4, 5, 9, 10, 14, 15, 33, 71):  # both sides of scheme changes, own tone curves
    for ob in cubes:
        ob.hide_viewport = ob is not cubes[k]
    alone = frame()
    mask = np.any(alone != paper, axis=-1)
    solo_checks.append([k, int(mask.sum()), int((full[mask] != alone[mask]).any(axis=-1).sum())])
for ob in cubes:
    ob.hide_viewport = False
again = frame()  # every buffer kept from a frame of all of them

for ob in cubes[::6]:
    ob.location.z += 0.5
    ob.rotation_euler.z += 0.4
cubes[7].tam_hatching.tone_contrast = 0.4
kept = frame()
kept_buffers = len(pipeline._RENDER_DRAWER.object_ubos)
kept_draws = pipeline._RENDER_DRAWER.hatch_draws
pipeline._RENDER_DRAWER.clear()
fresh = frame()

# Shadows on a floor, a third of the cubes mirrored (their own instanced groups: front faces flip).
scene.tam_hatching.use_shadows = True
floor = add_plane(size=60.0, location=(0.0, 0.0, -2.0))
for ob in cubes[1::3]:
    ob.scale.x = -1.0
shadowed = frame()
shadowed_draws = pipeline._RENDER_DRAWER.hatch_draws
pipeline._RENDER_DRAWER.instancing = False
pipeline._RENDER_DRAWER.clear()
shadowed_alone = frame()
alone_draws = pipeline._RENDER_DRAWER.hatch_draws
floor_px = np.ones(full.shape[:2], bool)
for ob in cubes:
    ob.hide_viewport = True
floor_only = frame()
floor_px = np.any(floor_only != paper, axis=-1)
emit(
    {
        "solo": solo_checks,
        "again_vs_full": int((again != full).any(axis=-1).sum()),
        "kept_vs_fresh": int((kept != fresh).any(axis=-1).sum()),
        "changed_vs_first": int((kept != full).any(axis=-1).sum()),
        "inked": int(np.any(full != paper, axis=-1).sum()),
        "kept_buffers": kept_buffers,
        "kept_draws": kept_draws,
        "shadowed_vs_alone": int((shadowed != shadowed_alone).any(axis=-1).sum()),
        "shadow_px": int((np.any(shadowed != paper, axis=-1) & floor_px).sum()),
        "shadowed_draws": shadowed_draws,
        "alone_draws": alone_draws,
    }
)
