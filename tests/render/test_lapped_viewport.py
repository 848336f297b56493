"""Lapped patches made on render in the viewports: the Rendered viewport (rendered_viewport.py) and the
Solid preview (solid_overlay.py) draw a torus without a UV map through the same patches as F12, made once
on the cache refresh that first needs them; with the setting off both show the box projection, as F12
does; the mesh data stays as it was.
"""

from __future__ import annotations

import numpy as np
import pytest

from helpers.blender import run_bpy
from helpers.form import TORUS_VIEW, angle_error, grid, hatched, interior
from helpers.render_scene import SCENE_PRELUDE, darkness, read_png, tam_file

pytestmark = pytest.mark.blender

RES = 480
STEP = 4

VIEWPORTS = (
    SCENE_PRELUDE
    + r"""
import time
import gpu
from PIL import Image
from tam_hatching.render import lapped_on_render, mesh_batches, rendered_viewport as viewport, solid_overlay
tam_path, out, res, step = sys.argv[1], sys.argv[2], int(sys.argv[3]), int(sys.argv[4])
setup_render(res=res)
tam = load_tam(tam_path)
"""
    + TORUS_VIEW
    + r"""
add_sun(theta=math.radians(50), phi=math.radians(30))
torus = add_torus()


def state_of(mesh):
    return [mesh_batches.geometry_key(mesh), len(mesh.uv_layers), sorted(a.name for a in mesh.attributes)]


def save(off, path, n):  # a scene-linear offscreen as F12 writes it (Standard view: the sRGB encode)
    with off.bind():
        buf = gpu.state.active_framebuffer_get().read_color(0, 0, n, n, 4, 0, "FLOAT")
    buf.dimensions = n * n * 4
    lin = np.clip(np.asarray(buf, np.float32).reshape(n, n, 4)[::-1, :, :3], 0.0, 1.0)
    shown = np.where(lin <= 0.0031308, lin * 12.92, 1.055 * lin ** (1 / 2.4) - 0.055)
    Image.fromarray((shown * 255.0 + 0.5).astype(np.uint8)).save(path)
    return path


def rendered(state, name):
    dg = bpy.context.evaluated_depsgraph_get()
    off = viewport.draw_view(state, dg, pipeline.camera_view(dg, scene.camera, res, res), res, res)
    return save(off, f"{out}/{name}.png", res)


def solid(name):
    dg = bpy.context.evaluated_depsgraph_get()
    state = solid_overlay.PreviewState()
    solid_overlay.refresh(state, dg)
    view = pipeline.camera_view(dg, scene.camera, res, res)
    off = gpu.types.GPUOffScreen(res, res, format="RGBA16F")
    with off.bind():
        gpu.state.active_framebuffer_get().clear(color=(1.0, 1.0, 1.0, 1.0), depth=1.0)
        solid_overlay.draw_preview(state, dg, view.view, view.proj, res, res)
    path = save(off, f"{out}/{name}.png", res)
    off.free()
    state.cache.free()
    return path


r = {"directions": principal_directions(torus, step).tolist()}
before = state_of(torus.data)
scene.tam_hatching.lapped_on_render = False
r["f12 box"] = render_png(f"{out}/f12_box.png")  # also gives this process a GPU context
scene.tam_hatching.lapped_on_render = True
bpy.context.view_layer.update()
print("-- viewport", flush=True)
dg = bpy.context.evaluated_depsgraph_get()
state = viewport.ViewState()
t0 = time.perf_counter()
viewport.update_state(state, dg, first=True)  # as view_update: the patches are made here, once
r["first update seconds"] = time.perf_counter() - t0
r["rendered"] = rendered(state, "rendered")
torus.location.x += 0.0  # a depsgraph update that changes nothing: from memory
bpy.context.view_layer.update()
t0 = time.perf_counter()
viewport.update_state(state, dg)
r["second update seconds"] = time.perf_counter() - t0
r["solid"] = solid("solid")
print("-- f12", flush=True)
r["f12"] = render_png(f"{out}/f12.png")
scene.tam_hatching.lapped_on_render = False
bpy.context.view_layer.update()
viewport.update_state(state, dg)
r["rendered box"] = rendered(state, "rendered_box")
r["solid box"] = solid("solid_box")
r["unchanged"] = state_of(torus.data) == before
# Modifiers that change the topology: the box projection there too, with F12's note (said once).
print("-- subsurf", flush=True)
bpy.app.handlers.depsgraph_update_post.append(lambda _s, depsgraph: viewport.update_state(state, depsgraph))
scene.tam_hatching.lapped_on_render = True
torus.modifiers.new("subsurf", "SUBSURF")
bpy.context.view_layer.update()  # the handler gets the updates, as view_update does
torus.location.x += 0.1
bpy.context.view_layer.update()
r["subsurf lapped"] = [it.arrays.lapped is not None for it in state.items]
# Sculpting changes the base mesh at every stroke: the last patches stand in, made again on leaving.
torus.modifiers.remove(torus.modifiers["subsurf"])
bpy.context.view_layer.update()
print("-- sculpt", flush=True)
bpy.context.view_layer.objects.active = torus
bpy.ops.object.mode_set(mode="SCULPT")
torus.data.vertices[0].co.z += 0.05  # a stroke, as far as the patches' key goes
torus.data.update()
bpy.context.view_layer.update()
r["sculpt lapped"] = [it.arrays.lapped is not None for it in state.items]
print("-- object mode", flush=True)
bpy.ops.object.mode_set(mode="OBJECT")
bpy.context.view_layer.update()
r["object mode lapped"] = [it.arrays.lapped is not None for it in state.items]
# In the app a changing mesh draws its last patches until the changes settle (a timer), then makes them.
print("-- stroke scale", flush=True)
lapped_on_render.DEFER = True  # as in the app (headless, with no timers, they are made at once)
for scale in (3.0, 3.5):  # a slider dragged: updates in a row
    torus.tam_hatching.stroke_scale = scale
    bpy.context.view_layer.update()
r["dragged lapped"] = [it.arrays.lapped is not None for it in state.items]
r["timer"] = bpy.app.timers.is_registered(lapped_on_render.settle)
r["rendered dragged"] = rendered(state, "rendered_dragged")
print("-- settled", flush=True)
lapped_on_render.settle()  # the timer's call
r["draw updates"] = state.settled != lapped_on_render.settled_count  # view_draw's test
viewport.update_state(state, dg)  # what that draw does
r["rendered 3.5"] = rendered(state, "rendered_35")
r["f12 3.5"] = render_png(f"{out}/f12_35.png")
state.free()
emit(r)
"""
)


@pytest.mark.slow
def test_viewports_draw_the_patches_f12_draws(tmp_path, tmp_path_factory, blender_user_dirs):
    tam = tam_file(tmp_path_factory)
    args = [str(tam), str(tmp_path), str(RES), str(STEP)]
    env = {"TAM_HATCHING_CACHE": str(tmp_path / "cache")}
    run = run_bpy(VIEWPORTS, args=args, user_dirs=blender_user_dirs, env=env)
    r = run.result
    assert r["unchanged"]  # nothing written to the mesh
    directions = np.array(r["directions"])
    inside = interior(np.isfinite(directions[0]))
    figures = {}
    for name in ("f12", "rendered", "solid", "f12 box", "rendered box", "solid box"):
        d = darkness(r[name])
        mask = inside & grid(hatched(d), STEP, inside.shape)
        figures[name] = float(np.median(angle_error(d, directions, mask, STEP)))
    diffs = {
        name: int(np.abs(read_png(r[name])[..., :3].astype(int) - read_png(r[ref])[..., :3]).max())
        for name, ref in (
            ("rendered", "f12"),
            ("solid", "f12"),
            ("rendered box", "f12 box"),
            ("solid box", "f12 box"),
        )
    }
    seconds = {k: round(v, 2) for k, v in r.items() if "seconds" in k}
    print({k: round(v, 2) for k, v in figures.items()}, diffs, seconds)
    # Made once, by the viewport's first update; the Solid preview and F12 then take them from memory.
    viewport_out, f12_out = run.stdout.split("-- viewport")[1].split("-- subsurf")[0].split("-- f12")
    made = "lapped patches for 'Torus' on render"
    assert viewport_out.count(made) == 1 and made not in f12_out
    assert r["second update seconds"] < r["first update seconds"] / 4
    # Both viewports draw F12's strokes (to the rounding of the readback), along the form; with the
    # setting off the box projection of F12 (test_lapped_on_render: 7 against 25 degrees).
    assert max(diffs.values()) <= 1, diffs
    for name in ("f12", "rendered", "solid"):
        assert figures[name] <= 15.0, figures
    for name in ("f12 box", "rendered box", "solid box"):
        assert figures[name] > 20.0, figures
    subsurf, sculpt = run.stdout.split("-- subsurf")[1].split("-- sculpt")
    assert subsurf.count("'Torus' has no UV map and modifiers that change its topology") == 1
    assert r["subsurf lapped"] == [False]
    # A sculpted mesh keeps its last patches without making new ones until it leaves sculpt mode.
    sculpt, dragging = sculpt.split("-- stroke scale")
    sculpting, leaving = sculpt.split("-- object mode")
    assert r["sculpt lapped"] == [True] and made not in sculpting
    assert r["object mode lapped"] == [True] and leaving.count(made) == 1
    # Dragged: the last patches stand in, nothing made until the timer, then made once, as F12's.
    dragging, settled = dragging.split("-- settled")
    assert r["dragged lapped"] == [True] and r["timer"] and made not in dragging
    assert r["draw updates"] and settled.count(made) == 1
    f12_35 = read_png(r["f12 3.5"])[..., :3]
    assert np.abs(read_png(r["rendered 3.5"]).astype(int) - f12_35).max() <= 1
    standing_in = float(np.abs(darkness(r["rendered dragged"]) - darkness(r["f12 3.5"])).mean())
    print("stand-ins against F12 at the new scale:", round(standing_in, 3))
    assert standing_in > 0.05
