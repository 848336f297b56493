"""Rendered-mode viewport of the TAM Hatching engine: the same hatching as F12, live.

``view_update`` (called by Blender when the depsgraph changes) keeps a persistent cache of mesh arrays
and GPU batches, keyed by object and data names, and drops only the entries of objects whose geometry
changed; it also redraws the shadow map.  ``view_draw`` (every redraw) only builds the small per-view
uniform buffer and draws: textures (cached by TAM content) and batches are never rebuilt there.

Colour: the hatch shader writes scene-linear values here (the sRGB decode of its display values), drawn
through the engine's display-space shader, so the viewport goes through the same view transform as a
render: with 'Standard' it shows the exact paper and ink values.

``draw_view`` is the GPU part without a viewport (it takes matrices and a size), so it also runs headless.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from mathutils import Vector

from . import color_management, gpu_textures, lapped_on_render, shaders
from . import pipeline as eng


def view_key(obj: Any, settings: Any) -> tuple:
    """Cache key that survives depsgraph updates (pointers of evaluated data do not)."""
    original = getattr(obj, "original", None) or obj
    data = obj.data
    return (
        original.name_full,
        data.name_full if data is not None else "",
        settings.uv_map,
        settings.modulation_uv_map,
    )


@dataclass
class ViewState:
    drawer: eng.Drawer = field(default_factory=eng.Drawer)
    arrays: dict = field(default_factory=dict)
    items: list = field(default_factory=list)
    frame: eng.FrameLights | None = None
    offscreen: Any = None  # scene-linear, what view_draw shows
    shown: Any = None  # display values, drawn as F12 draws them
    quad: Any = None  # the full-frame pass's batch
    updates: int = 0
    settled: int = 0  # lapped_on_render.settled_count at the last update: stand-ins drawn before it grows

    def invalidate(self, names: set[str]) -> None:
        for key in [k for k in self.arrays if k[0] in names or k[1] in names]:
            del self.arrays[key]

    def free(self) -> None:
        if self.frame is not None:
            self.frame.free()
            self.frame = None
        for off in (self.offscreen, self.shown):
            if off is not None:
                off.free()
        self.offscreen = self.shown = self.quad = None
        self.drawer.clear()


def _state(engine: Any) -> ViewState:
    state = getattr(engine, "_tam_view", None)
    if state is None:
        state = ViewState()
        engine._tam_view = state
    return state


def update_state(state: ViewState, depsgraph: Any, first: bool = False, space: Any = None) -> None:
    """Bring the cached scene up to date with the depsgraph (geometry re-read only where it changed)."""
    if not first:
        changed: set[str] = set()
        for upd in depsgraph.updates:
            if upd.is_updated_geometry:
                idb = upd.id
                original = getattr(idb, "original", None) or idb
                changed.add(original.name_full)
                changed.add(idb.name_full)
        if changed:
            state.invalidate(changed)
    visible = None
    if space is not None:
        view_layer = depsgraph.view_layer

        def visible(obj: Any) -> bool:
            return obj.visible_get(view_layer=view_layer, viewport=space)

    # Patches made on render as F12 draws them: made here, on the update that first needs them.
    notes: list[str] = []
    state.items = eng.collect_items(
        depsgraph, state.arrays, key_fn=view_key, visible=visible, lapped_notes=notes
    )
    lapped_on_render.say_once(notes)
    state.settled = lapped_on_render.settled_count
    live = {it.key for it in state.items}
    for key in [k for k in state.arrays if k not in live]:
        del state.arrays[key]
    state.drawer.prune(live)
    if state.frame is not None:
        state.frame.free()
    curve = color_management.curve_for_drawing(depsgraph.scene)
    state.frame = eng.prepare_lights(depsgraph, state.items, state.drawer, curve)
    state.updates += 1


def frame_height(perspective_matrix: Any, corners: Any, region_height: int) -> float:
    """Height in region pixels of the camera frame (its four world-space corners) seen through a view."""
    ys = []
    for co in corners:
        clip = perspective_matrix @ Vector((*co, 1.0))
        ys.append((clip.y / max(clip.w, 1e-12) * 0.5 + 0.5) * region_height)
    return max(ys) - min(ys)


def image_height(scene: Any, rv3d: Any, region_height: int, space: Any = None) -> float:
    """How tall an image the viewport stands for, for the stroke size: in camera view the camera frame's
    height in the region (what F12 renders, at the render's size), else the region's.  ``space``: the
    SpaceView3D, whose local camera, if it has one, is the one looked through.
    """
    local = getattr(space, "camera", None) if getattr(space, "use_local_camera", False) else None
    cam = local or getattr(scene, "camera", None)
    if rv3d is None or cam is None or cam.type != "CAMERA" or rv3d.view_perspective != "CAMERA":
        return float(region_height)
    corners = [cam.matrix_world @ v for v in cam.data.view_frame(scene=scene)]
    return max(frame_height(rv3d.perspective_matrix, corners, region_height), 1.0)


def draw_view(
    state: ViewState,
    depsgraph: Any,
    view: eng.View,
    width: int,
    height: int,
    stroke_height: float | None = None,
) -> Any:
    """Draw the cached scene for a view into the state's offscreen (scene-linear RGBA16F); return it.
    ``stroke_height``: the image height strokes are sized for (``image_height``; default `height`).

    Drawn in display values first, as F12 draws them, then taken to scene-linear in one pass: lines blend
    their anti-aliased edges over the hatching, and blended in scene-linear those edges would show lighter
    than the render's (up to 0.29 here).
    """
    import gpu
    from gpu_extras.batch import batch_for_shader

    s = depsgraph.scene_eval.tam_hatching
    if state.offscreen is None or (state.offscreen.width, state.offscreen.height) != (width, height):
        for old in (state.offscreen, state.shown):
            if old is not None:
                old.free()
        state.offscreen = gpu.types.GPUOffScreen(width, height, format="RGBA16F")
        state.shown = gpu.types.GPUOffScreen(width, height, format="RGBA16F")
    frame = state.frame or eng.FrameLights([])
    ubo = eng.make_scene_ubo(s, view, frame)
    state.drawer.size_for(s, stroke_height or height)
    with state.shown.bind():
        fb = gpu.state.active_framebuffer_get()
        fb.clear(color=(*(float(c) for c in s.paper_color), 1.0), depth=1.0)
        state.drawer.draw_items(state.items, ubo, frame.shadow_texture, frame.curve, frame.luma_lut)
        state.drawer.draw_lines(state.items, view, s, width, height)
    curve = frame.shown_curve
    shader = shaders.get_linear_pass_shader()
    if state.quad is None:
        corners = ((-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0))
        state.quad = batch_for_shader(shader, "TRI_FAN", {"pos": corners})
    with state.offscreen.bind():
        gpu.state.depth_test_set("NONE")
        gpu.state.blend_set("NONE")
        shader.uniform_sampler("image", state.shown.texture_color)
        shader.uniform_sampler("display_curve", gpu_textures.display_curve_texture(curve))
        shader.uniform_float("display_black", float(curve.forward(0.0)))
        state.quad.draw(shader)
    return state.offscreen


def region_view(rv3d: Any) -> eng.View:
    view = rv3d.view_matrix.copy()
    inv = view.inverted()
    d = (inv.to_3x3() @ Vector((0.0, 0.0, -1.0))).normalized()
    return eng.View(view, rv3d.window_matrix.copy(), tuple(inv.translation), tuple(d), rv3d.is_perspective)


def view_update(engine: Any, context: Any, depsgraph: Any) -> None:
    state = _state(engine)
    update_state(state, depsgraph, first=state.updates == 0, space=getattr(context, "space_data", None))


def view_draw(engine: Any, context: Any, depsgraph: Any) -> None:
    import gpu
    from gpu_extras.presets import draw_texture_2d

    state = _state(engine)
    if state.updates == 0 or state.settled != lapped_on_render.settled_count:
        # The first draw, or lapped patches stood in and are due now (lapped_on_render.settle).
        update_state(state, depsgraph, first=state.updates == 0, space=getattr(context, "space_data", None))
    region = context.region
    rv3d = context.region_data
    tall = image_height(depsgraph.scene_eval, rv3d, region.height, getattr(context, "space_data", None))
    off = draw_view(state, depsgraph, region_view(rv3d), region.width, region.height, tall)
    gpu.state.blend_set("ALPHA_PREMULT")
    engine.bind_display_space_shader(depsgraph.scene)
    draw_texture_2d(off.texture_color, (0, 0), region.width, region.height)
    engine.unbind_display_space_shader()
    gpu.state.blend_set("NONE")
