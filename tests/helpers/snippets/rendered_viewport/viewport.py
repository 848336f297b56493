"""Blender snippet of tests/render/test_rendered_viewport.py (VIEWPORT), run after scene_prelude."""

from typing import TYPE_CHECKING

import gpu
from mathutils import Matrix
from PIL import Image

from tam_hatching.render import rendered_viewport as viewport

if TYPE_CHECKING:
    from ..child import bpy, emit
    from ..scene_prelude import (
        add_camera,
        add_sun,
        aim_sun,
        math,
        np,
        pipeline,
        render_png,
        scene,
        setup_render,
        sys,
    )


out = sys.argv[1]
setup_render(res=96, tones=16, size=64, levels=2)
scene.tam_hatching.use_shadows = True
add_camera(location=(0, -4, 0), rotation=(math.pi / 2, 0, 0))
aim_sun(add_sun(), (0.4, 1.0, -0.5))
bpy.ops.mesh.primitive_uv_sphere_add()
sphere = bpy.context.object
bpy.ops.mesh.primitive_cube_add(location=(1.5, 1.0, 0.0))
f12 = render_png(f"{out}/f12.png")  # also gives this process a GPU context

dg = bpy.context.evaluated_depsgraph_get()
state = viewport.ViewState()
viewport.update_state(state, dg, first=True)


def viewport_diff(n, f12):  # largest difference of the viewport drawn n x n and the F12 render at n x n
    off = viewport.draw_view(state, dg, pipeline.camera_view(dg, scene.camera, n, n), n, n)
    with off.bind():
        buf = gpu.state.active_framebuffer_get().read_color(0, 0, n, n, 4, 0, "FLOAT")
    buf.dimensions = n * n * 4
    lin = np.clip(np.asarray(buf, np.float32).reshape(n, n, 4)[::-1, :, :3], 0.0, 1.0)
    shown = np.where(lin <= 0.0031308, lin * 12.92, 1.055 * lin ** (1 / 2.4) - 0.055)  # Standard view
    ref = np.asarray(Image.open(f12).convert("RGB"), np.float64) / 255.0
    return float(np.abs(shown - ref).max())


result = {"max_diff": viewport_diff(96, f12)}
# 960 pixels tall, Relative stroke size draws strokes twice as wide: the viewport as the render.
scene.render.resolution_x = scene.render.resolution_y = 960
bpy.context.view_layer.update()
viewport.update_state(state, dg)  # as view_update does: the suns' shadow maps follow the output size
result["max_diff_960"] = viewport_diff(960, render_png(f"{out}/f12_960.png"))
scene.tam_hatching.stroke_size = "ABSOLUTE"
bpy.context.view_layer.update()
result["absolute_against_relative"] = viewport_diff(960, f"{out}/f12_960.png")
scene.tam_hatching.stroke_size = "RELATIVE"
# Silhouette and crease lines: their anti-aliased edges blend over the hatching as in the render.
scene.tam_hatching.use_lines = True
bpy.context.view_layer.update()
viewport.update_state(state, dg)  # as view_update does: the meshes' edges are read now
result["lines_960"] = viewport_diff(960, render_png(f"{out}/f12_lines_960.png"))
scene.render.resolution_x = scene.render.resolution_y = 96
bpy.context.view_layer.update()
viewport.update_state(state, dg)
result["lines_96"] = viewport_diff(96, render_png(f"{out}/f12_lines.png"))
scene.tam_hatching.use_lines = False
# In camera view strokes are sized for the camera frame's height in the region, as F12 sizes them for the
# output's: the frame filling a 960 px region is 960 px tall; zoomed out to half, 480.
cam = scene.camera
corners = [cam.matrix_world @ v for v in cam.data.view_frame(scene=scene)]
cv = pipeline.camera_view(dg, cam, 960, 960)
half = Matrix.Diagonal((0.5, 0.5, 1.0, 1.0))
result["frame_heights"] = [
    viewport.frame_height(cv.proj @ cv.view, corners, 960),
    viewport.frame_height(half @ cv.proj @ cv.view, corners, 960),
    viewport.image_height(scene, None, 700),  # no 3D view: the region's height
]

# Updates arrive through the depsgraph (as view_update gets them).
before = {k[0]: id(v) for k, v in state.arrays.items()}
batches = {k[0]: id(v[1]) for k, v in state.drawer.batches.items()}


def on_update(_scene, depsgraph):
    viewport.update_state(state, depsgraph)


bpy.app.handlers.depsgraph_update_post.append(on_update)
sphere.location.x = 0.3
bpy.context.view_layer.update()
viewport.draw_view(state, dg, pipeline.camera_view(dg, scene.camera, 96, 96), 96, 96)
result["moved_same_arrays"] = {k[0]: id(v) == before[k[0]] for k, v in state.arrays.items()}
result["moved_same_batches"] = {k[0]: id(v[1]) == batches[k[0]] for k, v in state.drawer.batches.items()}
result["moved_x"] = [round(it.matrix.translation.x, 3) for it in state.items]
sphere.data.vertices[0].co.z += 0.5
sphere.data.update()
bpy.context.view_layer.update()
result["edited_same_arrays"] = {k[0]: id(v) == before[k[0]] for k, v in state.arrays.items()}
state.free()
emit(result)
