"""Solid-mode preview (solid_overlay.py), headless: its draw function, called inside an offscreen that
stands in for Blender's overlay framebuffer, must show what F12 renders where Blender draws nothing
else, be occluded by Blender's depth, re-read nothing on a plain redraw; registration must leave no
draw handler behind.
"""

from __future__ import annotations

import pytest

from helpers.blender import run_bpy
from helpers.render_scene import SCENE_PRELUDE

pytestmark = pytest.mark.blender

RES = 128

PREVIEW = (
    SCENE_PRELUDE
    + r'''
import gpu
from gpu_extras.batch import batch_for_shader
from tam_hatching.render import mesh_batches, solid_overlay as vp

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
from PIL import Image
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
    return ({k[0]: id(v) for k, v in state.cache.arrays.items()},
            {k[0]: id(v[1]) for k, v in state.cache.drawer.batches.items()})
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
r["should_draw"] = {k: vp.should_draw(scene.tam_hatching, shading(k))
                    for k in ("SOLID", "MATERIAL", "RENDERED", "WIREFRAME")}
r["should_draw_xray"] = vp.should_draw(scene.tam_hatching, shading("SOLID", True))
emit(r)
'''
)


def test_preview_matches_render_and_is_occluded(tmp_path, blender_user_dirs):
    r = run_bpy(PREVIEW, args=[str(tmp_path), str(RES)], user_dirs=blender_user_dirs).result
    print(dict(r.items()))
    assert r["stale_drawn"] == 0  # nothing drawn before a refresh
    assert r["drawn"] == 1  # the sphere: the cube has no TAM of its own
    assert r["state_after"] == ["NONE", False, "NONE"]  # GL state as it was
    # Where Blender drew nothing else, the F12 image (shadows included: the cube casts too).
    assert r["max_diff"] <= 3.0 / 255.0
    # Blender's depth occludes the hatching: the cube stays red, also in front of the sphere ...
    assert r["red"] > 100 and r["red_on_sphere"] > 50
    # ... and the hatching wins over Blender's drawing of the sphere itself (no z-fighting).
    assert r["sphere"] > 2000 and r["green"] == 0
    assert r["redraw_same"]  # a redraw re-reads and rebuilds nothing
    assert r["handler_refreshed"]  # the depsgraph handler refreshed it, before any redraw
    assert r["moved_same_arrays"] == {"Sphere": True, "Cube": True}
    assert r["moved_same_batches"] == {"Sphere": True, "Cube": True}
    assert r["edited_same_arrays"] == {"Sphere": False, "Cube": True}
    assert r["edit_mode_drawn"] == 0
    assert r["should_draw_off"] is False
    assert r["should_draw"] == {"SOLID": True, "MATERIAL": True, "RENDERED": False, "WIREFRAME": False}
    assert r["should_draw_xray"] is False


REGISTRATION = r"""
import tam_hatching
from tam_hatching.render import pipeline, solid_overlay as vp

def probe():
    h = bpy.app.handlers
    return {"handle": len(vp._handle),
            "app": [fn in getattr(h, name) for name, fn in vp._APP_HANDLERS]}

r = {"before": probe(), "cycles": []}

# The depth pull: x, y and w untouched; depth moves toward the eye by DEPTH_PULL of the distance
# (perspective) or of the view width (orthographic).
from mathutils import Matrix, Vector
def ndc_z(proj, dist):
    c = proj @ Vector((0.3, -0.2, -dist, 1.0))
    return c.z / c.w, c
persp = pipeline._perspective(0.8, 0.1, 100.0)
ortho = pipeline._ortho(5.0, 0.1, 100.0)
pulls = {}
for name, proj in (("persp", persp), ("ortho", ortho)):
    pulled = vp.preview_view(Matrix.Identity(4), proj).proj
    same_rows = all(tuple(pulled[i]) == tuple(proj[i]) for i in (0, 1, 3))
    z0, _ = ndc_z(proj, 10.0)
    z1, _ = ndc_z(pulled, 10.0)
    # The distance whose unpulled depth is the pulled depth of 10: bisect.
    lo, hi = 5.0, 10.0
    for _ in range(60):
        mid = (lo + hi) / 2
        lo, hi = (mid, hi) if ndc_z(proj, mid)[0] < z1 else (lo, mid)
    pulls[name] = {"rows_kept": same_rows, "closer": z1 < z0, "pull": round(10.0 - lo, 6)}
r["pulls"] = pulls
r["depth_pull"] = vp.DEPTH_PULL
for _ in range(2):
    tam_hatching.register()
    on = probe()
    handle = vp._handle[0]
    scene = bpy.context.scene
    on["default"] = scene.tam_hatching.use_solid_preview
    # No TAM of its own anywhere: nothing is read, the default TAM is never generated.
    bpy.ops.mesh.primitive_cube_add()
    dg = bpy.context.evaluated_depsgraph_get()
    state = vp.state_for(dg)
    vp.refresh(state, dg)
    on["items"], on["arrays"] = len(state.cache.items), len(state.cache.arrays)
    on["default_tams"] = pipeline.builtin_default.cache_info().currsize
    state.dirty = True
    vp._refresh_stale()  # the timer a stale first draw asks for
    on["timer_refreshed"] = not state.dirty
    tam_hatching.unregister()
    off = probe()
    try:
        bpy.types.SpaceView3D.draw_handler_remove(handle, "WINDOW")
        off["handle_still_there"] = True
    except ValueError:
        off["handle_still_there"] = False
    off["states"] = len(vp._STATES)
    r["cycles"].append({"on": on, "off": off})
emit(r)
"""


@pytest.mark.smoke
def test_register_unregister_leaves_no_handler(blender_user_dirs):
    r = run_bpy(REGISTRATION, user_dirs=blender_user_dirs).result
    assert r["before"] == {"handle": 0, "app": [False, False, False]}
    k = r["depth_pull"]
    for name, expected in (("persp", k * 10.0), ("ortho", k * 10.0)):  # distance 10; ortho width 10
        p = r["pulls"][name]
        assert p["rows_kept"] and p["closer"], (name, p)
        assert abs(p["pull"] - expected) < 0.05 * expected, (name, p, expected)
    for cycle in r["cycles"]:
        assert cycle["on"] == {
            "handle": 1,
            "app": [True, True, True],
            "default": True,
            "items": 0,
            "arrays": 0,
            "default_tams": 0,
            "timer_refreshed": True,
        }
        assert cycle["off"] == {
            "handle": 0,
            "app": [False, False, False],
            "handle_still_there": False,
            "states": 0,
        }
