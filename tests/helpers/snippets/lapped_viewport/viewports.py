"""Blender snippet of tests/render/test_lapped_viewport.py (VIEWPORTS), run after scene_prelude,
lapped_viewport/torus_head, form/torus_view_prelude and form/principal_directions_prelude.
"""

import time
from typing import TYPE_CHECKING

import gpu
from PIL import Image

from tam_hatching.render import lapped_on_render, mesh_batches, solid_overlay
from tam_hatching.render import rendered_viewport as viewport

if TYPE_CHECKING:
    from ..child import bpy, emit
    from ..form.principal_directions_prelude import principal_directions
    from ..form.torus_view_prelude import add_torus
    from ..scene_prelude import add_sun, math, np, pipeline, render_png, scene
    from .torus_head import out, res, step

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
# Modifiers that change the topology and may move the mesh: the box projection there too, with F12's note
# (said once).
print("-- subsurf", flush=True)
bpy.app.handlers.depsgraph_update_post.append(lambda _s, depsgraph: viewport.update_state(state, depsgraph))
scene.tam_hatching.lapped_on_render = True
torus.modifiers.new("subsurf", "SUBSURF")
torus.modifiers.new("armature", "ARMATURE")
bpy.context.view_layer.update()  # the handler gets the updates, as view_update does
torus.location.x += 0.1
bpy.context.view_layer.update()
r["subsurf lapped"] = [it.arrays.lapped is not None for it in state.items]
# Sculpting changes the base mesh at every stroke: the last patches stand in, made again on leaving.
torus.modifiers.remove(torus.modifiers["subsurf"])
torus.modifiers.remove(torus.modifiers["armature"])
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
