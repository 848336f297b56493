"""Blender snippet of tests/render/test_lapped.py (GUIDES), run after scene_prelude."""

from typing import TYPE_CHECKING, Any

from tam_hatching.render.stroke_guide import DEFAULT_GUIDE

if TYPE_CHECKING:
    from ..child import bpy, emit
    from ..scene_prelude import add_camera, add_sun, aim_sun, load_tam, math, render_png, setup_render, sys

tam_path, out, res = sys.argv[1], sys.argv[2], int(sys.argv[3])
setup_render(res=res)
tam = load_tam(tam_path)
add_camera(location=(0, -5, 0), rotation=(math.pi / 2, 0, 0), ortho=2.4)
aim_sun(add_sun(), (0.866, 0.5, 0.0))  # half tone in the middle of the front
bpy.ops.mesh.primitive_uv_sphere_add(segments=48, ring_count=24)
ball = bpy.context.object
bpy.ops.object.shade_smooth()
mesh = ball.data
mesh.uv_layers.remove(mesh.uv_layers[0])  # patches made on render
ball.tam_hatching.tam = tam
ball.tam_hatching.stroke_scale = 6.0
across = mesh.attributes.new("across", "FLOAT_VECTOR", "POINT")
across.data.foreach_set("vector", [1.0, 0.0, 0.0] * len(mesh.vertices))
upward = mesh.attributes.new("upward", "BYTE_COLOR", "CORNER")  # painted: mid grey, blue up
upward.data.foreach_set("color_srgb", [0.5, 0.5, 1.0, 1.0] * len(mesh.loops))

result: dict[str, Any] = {
    "defaults": [ball.tam_hatching.stroke_guide, ball.tam_hatching.guide_strength, list(DEFAULT_GUIDE)]
}
ball.tam_hatching.stroke_guide = "ATTRIBUTE"
ball.tam_hatching.guide_strength = 8.0
for name in ("across", "upward", "missing"):
    ball.tam_hatching.guide_attribute = name
    print(f"-- {name}", flush=True)
    result[name] = render_png(f"{out}/{name}.png")
# The operator refuses a missing attribute and changes nothing.
bpy.ops.object.select_all(action="DESELECT")
ball.select_set(True)
bpy.context.view_layer.objects.active = ball
names = sorted(a.name for a in mesh.attributes)
try:
    bpy.ops.tam.unwrap_for_hatching(method="LAPPED")
    result["operator"] = "finished"
except RuntimeError as exc:
    result["operator"] = str(exc)
result["unchanged"] = sorted(a.name for a in mesh.attributes) == names
ball.tam_hatching.guide_attribute = "upward"
result["operator upward"] = sorted(bpy.ops.tam.unwrap_for_hatching(method="LAPPED"))
result["operator upward png"] = render_png(f"{out}/operator_upward.png")
emit(result)
