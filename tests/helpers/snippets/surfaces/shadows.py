"""Blender snippet of tests/render/test_surfaces.py (SHADOWS), run after scene_prelude, surfaces/common."""

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from ..child import bpy, emit
    from ..scene_prelude import (
        add_camera,
        add_plane,
        math,
        scene,
        setup_render,
        sys,
    )
    from .common import add_cube, both

kind = sys.argv[2]
setup_render(res=192, tones=31, levels=3, tone_from="SCENE")
add_camera(location=(0, -7, 7), rotation=(math.radians(45), 0, 0))
add_plane(size=10)
add_cube(1.0, (0.6, 0, 0.5))
for ob in scene.objects:  # fine strokes (1.2 tiles a metre, two levels finer): the masks compare tone
    ob.tam_hatching.stroke_scale = 12.0
    ob.tam_hatching.lod_bias = -2.0
data = bpy.data.lights.new("lamp", type=kind)
data.energy = 300.0
data.shadow_soft_size = 0.0
if kind == "SPOT":
    data.spot_size = math.radians(90)
    data.spot_blend = 0.1
lamp = bpy.data.objects.new("lamp", data)
lamp.location = (-0.5, 0, 3)
scene.collection.objects.link(lamp)
scene.tam_hatching.use_shadows = True
scene.tam_hatching.shadow_size = 1024
res = {"shadow": both(kind + "_shadow")}
data.use_shadow = False
res["none"] = both(kind + "_none")
emit(res)
