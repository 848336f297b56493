"""Blender snippet of tests/render/test_solid_overlay.py (PREVIEW), run after scene_prelude."""

from typing import TYPE_CHECKING

import gpu
from gpu_extras.batch import batch_for_shader
from PIL import Image

from tam_hatching.render import mesh_batches
from tam_hatching.render import solid_overlay as vp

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
        tam_assets,
    )


out, W = sys.argv[1], int(sys.argv[2])
H = W
setup_render(res=W, tones=16, size=64, levels=2)
scene.tam_hatching.use_shadows = True
add_camera(location=(0, -4, 0), rotation=(math.pi / 2, 0, 0))
aim_sun(add_sun(), (0.4, 1.0, -0.5))
bpy.ops.mesh.primitive_uv_sphere_add()
sphere = bpy.context.object
sphere.tam_hatching.tam = tam_assets.store_tam(pipeline.default_tam("hatch", 16, 64, 2, 1), "own")
# No TAM of its own: Blender draws it (here, flat red); it occludes part of the sphere.
bpy.ops.mesh.primitive_cube_add(size=0.6, location=(0.7, -1.6, 0.2))
cube = bpy.context.object
f12 = render_png(f"{out}/f12.png")  # also gives this process a GPU context

dg = bpy.context.evaluated_depsgraph_get()
view = pipeline.camera_view(dg, scene.camera, W, H)
paper = (1.0, 1.0, 1.0, 1.0)
flat = gpu.shader.from_builtin("UNIFORM_COLOR")


def blender_draws(obj, color):
    """Stand-in for Blender's solid drawing: its own shader and matrices, colour and depth written."""
    ob = obj.evaluated_get(dg)
    a = mesh_batches.object_arrays(ob)
    batch = batch_for_shader(flat, "TRIS", {"pos": a.positions}, indices=a.indices)
    with gpu.matrix.push_pop(), gpu.matrix.push_pop_projection():
        gpu.matrix.load_projection_matrix(view.proj)
        gpu.matrix.load_matrix(view.view @ ob.matrix_world)
        gpu.state.depth_test_set("LESS_EQUAL")
        gpu.state.depth_mask_set(True)
        flat.bind()
        flat.uniform_float("color", color)
        batch.draw(flat)
    gpu.state.depth_test_set("NONE")
    gpu.state.depth_mask_set(False)


def frame(state, blender=True):
    if state.dirty:
        vp.refresh(state, dg)  # outside any bound framebuffer, as the handler does
    off = gpu.types.GPUOffScreen(W, H, format="RGBA16F")
    with off.bind():
        fb = gpu.state.active_framebuffer_get()
        fb.clear(color=paper, depth=1.0)
        if blender:
            blender_draws(sphere, (0.0, 1.0, 0.0, 1.0))
            blender_draws(cube, (1.0, 0.0, 0.0, 1.0))
        n = vp.draw_preview(state, dg, view.view, view.proj, W, H)
        state_after = (gpu.state.depth_test_get(), gpu.state.depth_mask_get(), gpu.state.blend_get())
        buf = fb.read_color(0, 0, W, H, 4, 0, "FLOAT")
        depth = fb.read_depth(0, 0, W, H)
    off.free()
    buf.dimensions = W * H * 4
    lin = np.clip(np.asarray(buf, np.float32).reshape(H, W, 4)[::-1, :, :3], 0.0, 1.0)
    # The overlay framebuffer is sRGB: the GPU encodes on write; here numpy does.
    shown = np.where(lin <= 0.0031308, lin * 12.92, 1.055 * lin ** (1 / 2.4) - 0.055)
    depth.dimensions = W * H
    return n, shown, np.asarray(depth, np.float32).reshape(H, W)[::-1], state_after


state = vp.state_for(dg)  # registered: the depsgraph handler keeps this one up to date
off = gpu.types.GPUOffScreen(W, H)
with off.bind():
    stale = vp.draw_preview(state, dg, view.view, view.proj, W, H)  # a draw never refreshes
off.free()
n, img, _d, state_after = frame(state)

ref = np.asarray(Image.open(f12).convert("RGB"), np.float64) / 255.0
red = (img[..., 0] > 0.99) & (img[..., 1] < 0.01) & (img[..., 2] < 0.01)
green = (img[..., 1] > 0.99) & (img[..., 0] < 0.01)
_n, _clean, depth, _s = frame(vp.PreviewState(), blender=False)
on_sphere = depth < 1.0
r = {
    "drawn": n,
    "stale_drawn": stale,
    "state_after": list(state_after),
    "max_diff": float(np.abs(img - ref)[~red].max()),
    "red": int(red.sum()),
    "red_on_sphere": int((red & on_sphere).sum()),
    "sphere": int(on_sphere.sum()),
    "green": int(green.sum()),
    "updates": state.cache.updates,
}
Image.fromarray((img * 255 + 0.5).astype(np.uint8)).save(f"{out}/preview.png")


# A redraw rebuilds nothing; a move re-reads no geometry; an edit re-reads only that mesh.
def ids():
    return (
        {k[0]: id(v) for k, v in state.cache.arrays.items()},
        {k[0]: id(v[1]) for k, v in state.cache.drawer.batches.items()},
    )


arrays0, batches0 = ids()
frame(state)
r["redraw_same"] = ids() == (arrays0, batches0) and state.cache.updates == r["updates"]
cube.location.x += 0.1
bpy.context.view_layer.update()
r["handler_refreshed"] = not state.dirty and state.cache.updates == r["updates"] + 1
frame(state)
arrays1, batches1 = ids()
r["moved_same_arrays"] = {k: arrays1[k] == arrays0[k] for k in arrays1}
r["moved_same_batches"] = {k: batches1[k] == batches0[k] for k in batches1}
sphere.data.vertices[0].co.z += 0.05
sphere.data.update()
bpy.context.view_layer.update()
frame(state)
arrays2, _b = ids()
r["edited_same_arrays"] = {k: arrays2[k] == arrays0[k] for k in arrays2}
bpy.context.view_layer.objects.active = sphere
bpy.ops.object.mode_set(mode="EDIT")  # Blender's edit-mode drawing stays visible
r["edit_mode_drawn"] = frame(state, blender=False)[0]
bpy.ops.object.mode_set(mode="OBJECT")
scene.tam_hatching.use_solid_preview = False
sh = type("Shading", (), {})


def shading(kind, xray=False):
    s = sh()
    s.type, s.show_xray = kind, xray
    return s


r["should_draw_off"] = vp.should_draw(scene.tam_hatching, shading("SOLID"))
scene.tam_hatching.use_solid_preview = True
r["should_draw"] = {
    k: vp.should_draw(scene.tam_hatching, shading(k)) for k in ("SOLID", "MATERIAL", "RENDERED", "WIREFRAME")
}
r["should_draw_xray"] = vp.should_draw(scene.tam_hatching, shading("SOLID", True))
emit(r)
