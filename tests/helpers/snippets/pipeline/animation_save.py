"""Blender snippet of tests/render/test_pipeline.py (ANIMATION_SAVE), run after scene_prelude."""

import os
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from ..child import bpy, emit
    from ..scene_prelude import (
        add_camera,
        add_sun,
        aim_sun,
        load_tam,
        math,
        scene,
        setup_render,
        sys,
    )

tam_path, blend, out = sys.argv[1], sys.argv[2], sys.argv[3]
setup_render(res=96)
tam = load_tam(tam_path, "anim")
bpy.ops.mesh.primitive_uv_sphere_add(segments=24, ring_count=12)
ob = bpy.context.object
ob.tam_hatching.tam = tam
ob.tam_hatching.stroke_scale = 2.0
for f, x in ((1, -0.6), (4, 0.6)):
    ob.location = (x, 0.0, 0.0)
    ob.rotation_euler = (0.0, 0.0, x)
    ob.keyframe_insert("location", frame=f)
    ob.keyframe_insert("rotation_euler", frame=f)
add_camera(location=(0, -5, 0), rotation=(math.pi / 2, 0, 0))
sun = add_sun()
aim_sun(sun, (0.4, 1.0, -0.5))
scene.tam_hatching.use_shadows = True
scene.frame_start, scene.frame_end = 1, 4
scene.render.filepath = out + "/full_"
bpy.ops.wm.save_as_mainfile(filepath=blend)
bpy.ops.render.render(animation=True)
emit(sorted(os.listdir(out)))
