"""Blender snippet of tests/render/test_frame_work.py (SCENE), run after scene_prelude."""

from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from ..child import bpy, emit
    from ..scene_prelude import (
        add_camera,
        add_plane,
        add_sun,
        aim_sun,
        load_tam,
        math,
        pipeline,
        render_png,
        scene,
        setup_render,
        sys,
    )

tam_path, blend, out = sys.argv[1], sys.argv[2], sys.argv[3]
setup_render(res=96)
tam = load_tam(tam_path, "caches")
floor = add_plane(size=6.0, tam=tam, scale=2.0)
floor.name = "Floor"
bpy.ops.mesh.primitive_cube_add(size=1.0, location=(-0.8, 0.0, 0.6))
mover = bpy.context.object
mover.name = "Mover"
mover.tam_hatching.tam = tam
for f, x in ((1, -0.8), (2, -0.3)):  # moves between frames 1 and 2, then stays
    mover.location.x = x
    mover.keyframe_insert("location", frame=f)
bpy.ops.mesh.primitive_cube_add(size=1.0, location=(1.0, 0.5, 0.6))
bender = bpy.context.object
bender.name = "Bender"
bender.tam_hatching.tam = tam
bender.shape_key_add(name="Basis")
up = bender.shape_key_add(name="Up")
for v, p in zip(up.data, bender.data.vertices, strict=False):
    if p.co.z > 0:
        v.co = (p.co.x * 0.4, p.co.y * 0.4, p.co.z + 0.9)  # a spire: top face narrower and higher
for f, value in ((2, 0.0), (3, 1.0)):  # deforms between frames 2 and 3
    up.value = value
    up.keyframe_insert("value", frame=f)
add_camera(location=(0, -6.5, 4.5), rotation=(math.radians(55), 0, 0))
sun = add_sun()
for f, d in ((3, (0.5, 0.6, -1.0)), (4, (-0.6, 0.3, -1.0))):  # turns between frames 3 and 4
    aim_sun(sun, d)
    sun.keyframe_insert("rotation_euler", frame=f)
scene.tam_hatching.use_shadows = True
scene.tam_hatching.shadow_size = 512
scene.frame_start, scene.frame_end = 1, 5
bpy.ops.wm.save_as_mainfile(filepath=blend)

report: dict[str, list[Any]] = {"floor_arrays": [], "shadow_redrawn": []}
last_shadow = None
for f in range(1, 6):
    scene.frame_set(f)
    render_png(f"{out}/run_{f}.png")
    floor_key = [k for k, a in pipeline._RENDER_ARRAYS.items() if len(a.positions) == 4]
    report["floor_arrays"].append(id(pipeline._RENDER_ARRAYS[floor_key[0]]))
    drawn = pipeline._RENDER_DRAWER.shadow_drawn
    report["shadow_redrawn"].append(drawn is not last_shadow)
    last_shadow = drawn
emit(report)
