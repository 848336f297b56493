"""Hatching preview in Solid and Material Preview shading, over Blender's own drawing.

A ``SpaceView3D`` POST_VIEW draw handler (installed by ``register_hook``) draws the objects that have
their own TAM with the engine's shaders and batches, depth-tested against the depth Blender drew, so
other objects occlude them.  Rendered shading is left to the engine's ``view_draw`` (rendered_viewport.py).

Caching: one ``viewport.ViewState`` per (scene, view layer).  The depsgraph/frame-change handler notes
whose geometry changed and refreshes the cache there, before the redraw: items re-collected (arrays
re-read only for those objects), shadow map redrawn.  A draw never refreshes: the shadow pass creates a
GPUOffScreen, and creating one binds the window's framebuffer, so Blender's overlay framebuffer would be
lost for the rest of the frame; a draw that finds the cache stale (the first one) draws nothing and
asks a one-shot timer to refresh and redraw.  Batches and TAM textures are never rebuilt on a redraw.
With shadows on, objects without a TAM are read too: they cast shadows and set the shadow map's bounds,
so tone matches an F12 render of the same view.

Colour: POST_VIEW draws into the viewport's overlay framebuffer, an sRGB8 target the GPU encodes on
write, so the shader writes the sRGB decode of its display values (``linear_output``) and the overlay
shows exactly the display values F12 writes (independent of the view transform, like 'Standard').

``refresh`` then ``draw_preview`` is the drawing without a viewport (matrices and size as arguments): it
runs headless, ``draw_preview`` inside ``GPUOffScreen.bind()``, once a render has made a GPU context.
"""

from __future__ import annotations

import logging
import threading
from dataclasses import dataclass, field
from typing import Any

import bpy
from mathutils import Matrix, Vector

from ..assets import datablocks as tam_assets
from ..assets.datablocks import get_tam_for_object
from . import color_management, lapped_on_render, mesh_batches, surfaces
from . import pipeline as eng
from . import rendered_viewport as viewport

logger = logging.getLogger(__name__)

# Depth pulled toward the eye by this fraction of the view distance (perspective), so the hatching wins
# the depth test against Blender's drawing of the same surface (same triangles, different shader maths)
# but still loses against anything more than 0.2 % of the distance in front.  Blender's own edit-mode
# wires use the same trick (GPU_polygon_offset) with a similar size.
DEPTH_PULL = 0.002


@dataclass
class PreviewState:
    cache: viewport.ViewState = field(default_factory=viewport.ViewState)
    owners: list = field(default_factory=list)  # original object of each drawn item; None for instances
    dirty: bool = True
    changed: set = field(default_factory=set)  # names whose geometry changed since the last refresh
    shown: bool = False  # drawn at least once: the handler keeps only such caches fresh


_STATES: dict[tuple[str, str], PreviewState] = {}
_handle: list[Any] = []  # the draw handler while registered
_reported: set[str] = set()  # errors logged once, not at every redraw


def state_key(depsgraph: Any) -> tuple[str, str]:
    return (depsgraph.scene.name_full, depsgraph.view_layer.name)


def state_for(depsgraph: Any) -> PreviewState:
    key = state_key(depsgraph)
    state = _STATES.get(key)
    if state is None:
        state = _STATES[key] = PreviewState()
    return state


def should_draw(settings: Any, shading: Any) -> bool:
    """Solid and Material Preview only: Rendered shading is drawn by the engine itself (or another
    engine), Wireframe shows no surfaces, and opaque hatching would defeat Solid's X-ray.
    """
    if not settings.use_solid_preview:
        return False
    if shading.type == "SOLID":
        return not shading.show_xray
    return shading.type == "MATERIAL"


def has_own_tam(obj: Any) -> bool:
    try:
        if get_tam_for_object(obj) is not None:
            return True
        original = getattr(obj, "original", None)
        return original is not None and get_tam_for_object(original) is not None
    except ValueError:  # a damaged TAM: F12 reports it; the preview just leaves the object alone
        return False


def _caster(key: Any, arrays: mesh_batches.MeshArrays, matrix: Any, slots: tuple) -> eng.DrawItem:
    """A shadow caster without a TAM: the shadow pass reads only key, arrays, matrix and slot surfaces."""
    return eng.DrawItem(
        key,
        arrays,
        Matrix(matrix),
        "",
        None,
        "",
        0,
        (1.0, 0.0, 0.0, 1.0),
        (1.0, 1.0, 0.0, 0.0),
        True,
        0.0,
        None,
        0.0,
        slot_surfaces=slots,
    )


def collect(depsgraph: Any, arrays: dict) -> tuple[list[eng.DrawItem], list[Any], list[eng.DrawItem]]:
    """(items with their own TAM, their original objects or None for instances, shadow casters).

    Like ``pipeline.collect_items`` but filters before ``make_item``: objects without a TAM never resolve
    the scene's default TAM (generating it takes seconds) and are read only as shadow casters.
    """
    scene = depsgraph.scene_eval
    s = scene.tam_hatching
    with_edges, shadows = bool(s.use_lines), bool(s.use_shadows)
    drawn, owners, casters = [], [], []
    notes: list[str] = []
    materials = surfaces.SurfaceCache()
    for inst in depsgraph.object_instances:
        obj = inst.object
        if obj.type not in mesh_batches.MESHABLE or not inst.show_self:
            continue
        own = has_own_tam(obj)
        if not own and not shadows:
            continue
        slots = materials.object_slots(obj)
        if not any(sf.draw or sf.shadow for sf in slots):
            continue
        settings = obj.tam_hatching
        shading = eng.object_shading(obj, settings) if own else None
        muv = eng.muv_map(settings, shading)
        tuv = surfaces.texture_uv_map(slots)
        key = (*viewport.view_key(obj, settings), muv, tuv)
        edges = with_edges and own
        cached = eng.cached_arrays(arrays, key, obj, settings, edges, muv, tuv)
        if cached is None or cached.empty:
            continue
        if own:
            # As F12 draws it: lapped patches made on render (made here, outside any draw, when missing).
            cached = lapped_on_render.with_patches(obj, scene, settings, cached, notes, viewport=True)
            item = eng.make_item(obj, inst.matrix_world, cached, key, scene, shading, slots)
            drawn.append(item)
            owners.append(None if inst.is_instance else obj.original)
            casters.append(item)
        else:
            casters.append(_caster(key, cached, inst.matrix_world, slots))
    lapped_on_render.say_once(notes)
    return drawn, owners, casters


def refresh(state: PreviewState, depsgraph: Any) -> None:
    """Bring the cache up to date (needs a GPU context: it may draw the shadow map)."""
    cache = state.cache
    if state.changed:
        cache.invalidate(state.changed)
        state.changed = set()
    drawn, owners, casters = collect(depsgraph, cache.arrays)
    if not drawn:
        casters = []  # nothing to hatch: keep no caster arrays, draw no shadow map
    live = {it.key for it in casters} | {it.key for it in drawn}
    for key in [k for k in cache.arrays if k not in live]:
        del cache.arrays[key]
    cache.drawer.prune(live)
    if cache.frame is not None:
        cache.frame.free()
        cache.frame = None
    if drawn:
        curve = color_management.curve_for_drawing(depsgraph.scene)
        cache.frame = eng.prepare_lights(depsgraph, casters, cache.drawer, curve)
    cache.items, state.owners = drawn, owners
    cache.updates += 1
    state.dirty = False


def preview_view(view_matrix: Any, window_matrix: Any) -> eng.View:
    """The engine's View for viewport matrices, with the depth pulled toward the eye (DEPTH_PULL)."""
    view, proj = Matrix(view_matrix), Matrix(window_matrix)
    inv = view.inverted()
    direction = (inv.to_3x3() @ Vector((0.0, 0.0, -1.0))).normalized()
    perspective = abs(proj[3][3]) < 0.5
    if perspective:
        # clip z = A z + B, w = -z: scaling B by (1 + k) moves NDC depth by k * distance toward the eye.
        proj[2][3] *= 1.0 + DEPTH_PULL
    else:
        # NDC z = C z + D: shift D by DEPTH_PULL of the view width, in depth units.
        proj[2][3] -= DEPTH_PULL * (2.0 / max(abs(proj[0][0]), 1e-12)) * abs(proj[2][2])
    return eng.View(view, proj, tuple(inv.translation), tuple(direction), perspective)


def _shown(obj: Any, view_layer: Any, space: Any) -> bool:
    # In edit, sculpt and paint modes the user needs Blender's drawing (wires, masks, weights).
    if obj.mode != "OBJECT":
        return False
    return space is None or obj.visible_get(view_layer=view_layer, viewport=space)


def draw_preview(
    state: PreviewState,
    depsgraph: Any,
    view_matrix: Any,
    window_matrix: Any,
    width: int,
    height: int,
    space: Any = None,
    linear_output: bool = True,
    stroke_height: float | None = None,
) -> int:
    """Draw the hatched objects into the bound framebuffer, depth-tested against the depth it holds.

    ``space``: the SpaceView3D (local view, per-viewport hiding); ``linear_output``: True for an sRGB
    target (Blender's overlay framebuffer), False to write display values.  Returns the objects drawn:
    0 while ``state.dirty`` (``refresh`` first, with no framebuffer of yours bound).  GL state (depth
    test, depth write, blend) is restored afterwards.
    """
    import gpu

    if state.dirty:
        return 0
    state.shown = True
    view_layer = depsgraph.view_layer
    items = [
        it
        for it, ob in zip(state.cache.items, state.owners, strict=True)
        if ob is None or _shown(ob, view_layer, space)
    ]
    if not items:
        return 0
    view = preview_view(view_matrix, window_matrix)
    s = depsgraph.scene_eval.tam_hatching
    frame = state.cache.frame or eng.FrameLights([])
    ubo = eng.make_scene_ubo(s, view, frame, linear_output=linear_output)
    saved = gpu.state.depth_test_get(), gpu.state.depth_mask_get(), gpu.state.blend_get()
    gpu.state.blend_set("NONE")
    state.cache.drawer.size_for(s, stroke_height or height)  # viewport.image_height
    try:
        state.cache.drawer.draw_items(items, ubo, frame.shadow_texture, frame.curve, frame.luma_lut)
        state.cache.drawer.draw_lines(
            items, view, s, width, height, linear_output=linear_output, curve=frame.curve
        )
    finally:
        gpu.state.depth_test_set(saved[0])
        gpu.state.depth_mask_set(saved[1])
        gpu.state.blend_set(saved[2])
    return len(items)


# --- Blender side: handlers -------------------------------------------------------------------------------


def _draw_callback() -> None:
    context = bpy.context
    space, region, rv3d = context.space_data, context.region, context.region_data
    if space is None or region is None or rv3d is None or getattr(space, "type", "") != "VIEW_3D":
        return
    if not should_draw(context.scene.tam_hatching, space.shading):
        return
    if not any(tam_assets.is_tam(ng) for ng in bpy.data.node_groups):
        return  # no TAM in the file: no object can have its own
    try:
        depsgraph = context.evaluated_depsgraph_get()
        state = state_for(depsgraph)
        if state.dirty:
            _schedule_refresh()
            return
        tall = viewport.image_height(depsgraph.scene_eval, rv3d, region.height, space)
        draw_preview(
            state,
            depsgraph,
            rv3d.view_matrix,
            rv3d.window_matrix,
            region.width,
            region.height,
            space,
            stroke_height=tall,
        )
    except Exception as ex:  # a draw callback runs at every redraw: say it once
        _report(ex)


def _report(ex: Exception) -> None:
    if str(ex) not in _reported:
        _reported.add(str(ex))
        logger.error("TAM Hatching: solid-mode preview failed: %s", ex, exc_info=ex)


def _schedule_refresh() -> None:
    if not bpy.app.timers.is_registered(_refresh_stale):
        bpy.app.timers.register(_refresh_stale, first_interval=0.0)


def _refresh_stale() -> None:
    """Timer (outside any drawing): refresh stale caches, then redraw the 3D views."""
    refreshed = False
    for (scene_name, layer_name), state in list(_STATES.items()):
        scene = bpy.data.scenes.get(scene_name)
        layer = scene.view_layers.get(layer_name) if scene is not None else None
        if not state.dirty or layer is None:
            continue
        try:
            refresh(state, layer.depsgraph)
            refreshed = True
        except Exception as ex:
            _report(ex)
    if not refreshed:
        return  # a redraw would find the same stale cache and ask again: no busy loop
    for window in getattr(bpy.context.window_manager, "windows", ()):
        for area in window.screen.areas:
            if area.type == "VIEW_3D":
                area.tag_redraw()


def _on_patches_settled() -> None:
    """Lapped patches that stood in are due (lapped_on_render.settle): refresh, and redraw the Rendered
    viewports, which update in their next draw.
    """
    for state in _STATES.values():
        state.dirty = True
    _schedule_refresh()
    for window in getattr(bpy.context.window_manager, "windows", ()):
        for area in window.screen.areas:
            if area.type == "VIEW_3D":
                area.tag_redraw()


def _preview_shown(scene: Any) -> bool:
    """Some 3D view would draw the preview (headless, with no windows: assume so)."""
    windows = getattr(bpy.context.window_manager, "windows", None)
    if not windows:
        return True
    if not scene.tam_hatching.use_solid_preview:
        return False
    for window in windows:
        for area in window.screen.areas:
            if area.type == "VIEW_3D" and should_draw(scene.tam_hatching, area.spaces.active.shading):
                return True
    return False


@bpy.app.handlers.persistent
def on_depsgraph_update(_scene: Any, depsgraph: Any) -> None:
    """Depsgraph updates and frame changes: note whose geometry changed and refresh a shown cache here,
    before the redraw (like the engine's view_update), so the hatching never lags a frame behind.
    """
    state = _STATES.get(state_key(depsgraph))
    if state is None:
        return
    state.dirty = True
    for upd in depsgraph.updates:
        if upd.is_updated_geometry:
            idb = upd.id
            state.changed.add(idb.name_full)
            state.changed.add((getattr(idb, "original", None) or idb).name_full)
    # frame_change_post also runs for animation renders (render depsgraph, maybe a render thread): no GPU.
    if depsgraph.mode != "VIEWPORT" or threading.current_thread() is not threading.main_thread():
        return
    if not state.shown or not _preview_shown(depsgraph.scene):
        return  # stays dirty: a draw that finds it so asks the timer
    try:
        refresh(state, depsgraph)
    except Exception as ex:  # no GPU context here after all: the next draw asks the timer
        _report(ex)


@bpy.app.handlers.persistent
def on_load_post(*_args: Any) -> None:
    clear_states()  # names in a new file mean other objects
    lapped_on_render.reset()


def clear_states() -> None:
    for state in _STATES.values():
        try:
            state.cache.free()
        except Exception:  # no GPU context (background without a render): dropping them is enough
            pass
    _STATES.clear()


_APP_HANDLERS = (
    ("depsgraph_update_post", on_depsgraph_update),
    ("frame_change_post", on_depsgraph_update),
    ("load_post", on_load_post),
)


def register_hook() -> None:
    for name, fn in _APP_HANDLERS:
        handlers = getattr(bpy.app.handlers, name)
        if fn not in handlers:
            handlers.append(fn)
    if _on_patches_settled not in lapped_on_render.ON_SETTLED:
        lapped_on_render.ON_SETTLED.append(_on_patches_settled)
    if not _handle:
        _handle.append(bpy.types.SpaceView3D.draw_handler_add(_draw_callback, (), "WINDOW", "POST_VIEW"))


def unregister_hook() -> None:
    if bpy.app.timers.is_registered(_refresh_stale):
        bpy.app.timers.unregister(_refresh_stale)
    while _on_patches_settled in lapped_on_render.ON_SETTLED:
        lapped_on_render.ON_SETTLED.remove(_on_patches_settled)
    lapped_on_render.reset()
    while _handle:
        bpy.types.SpaceView3D.draw_handler_remove(_handle.pop(), "WINDOW")
    for name, fn in _APP_HANDLERS:
        handlers = getattr(bpy.app.handlers, name)
        while fn in handlers:
            handlers.remove(fn)
    clear_states()
    _reported.clear()
