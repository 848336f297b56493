"""Blender snippet of tests/render/test_pipeline.py (DEPTH_INSTANCES), run after scene_prelude."""

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from ..child import bpy, emit
    from ..scene_prelude import (
        add_camera,
        add_plane,
        add_sun,
        render_png,
        scene,
        setup_render,
        sys,
    )

out = sys.argv[1]
setup_render(res=100, tones=16, size=64, levels=2)
add_camera(location=(0, 0, 10), ortho=10.0)
add_sun()
# A dark square in front of (above) a large white one, drawn first: depth testing must keep it on top.
back = add_plane(size=8.0, location=(0, 0, 0))
back.tam_hatching.ambient = 1.0
front = add_plane(size=2.0, location=(0, 0, 1))
front.tam_hatching.tone_offset = 1.0
res = {"depth": render_png(f"{out}/depth.png")}
front.location.z = -1.0  # now behind: hidden
res["hidden"] = render_png(f"{out}/hidden.png")
bpy.data.objects.remove(back)
# Instances: an array modifier (3 copies, 3 units apart) and a collection instance 3 units up.
front.location = (-3.0, 0.0, 0.0)
arr = front.modifiers.new("array", "ARRAY")
arr.count = 3
arr.relative_offset_displace = (1.5, 0.0, 0.0)
coll = bpy.data.collections.new("inst")
coll.objects.link(front)
inst = bpy.data.objects.new("instance", None)
inst.instance_type = "COLLECTION"
inst.instance_collection = coll
inst.location = (0.0, 3.0, 0.0)
scene.collection.objects.link(inst)
res["instances"] = render_png(f"{out}/instances.png")
emit(res)
