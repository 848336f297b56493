"""The render pipeline the engine (engine.py) draws with, and the Python API other tools render through.

A frame is drawn on the GPU into an offscreen buffer, read back and written into Blender's render result,
so F12, animations, command-line and farm renders all go through Blender's pipeline.  A frame depends only
on the .blend and the frame number: the only state kept between frames are caches keyed by data (TAM
content, shaders per scheme).

Colour: the engine computes display-referred values (paper and ink colours are display colours, TAM
values are 8-bit display values) and writes into the render result their inverse through the scene's own
display transform (measured per view setting, color_management.py), so that a saved 8-bit PNG holds
exactly the values drawn, paper 255 and ink 0, under Standard, AgX, Filmic, with looks and exposure
(dither 0).  Transforms that cannot be inverted (False Color) get the nearest inverse and a warning.

Python API (drawing needs a GPU context: inside ``RenderEngine.render``, a viewport draw, or after any
Workbench/EEVEE render ran in the process):
    render_image(depsgraph, width=None, height=None, camera=None) -> (H, W, 4) float32 display-referred
        RGBA, row 0 at the bottom (before the inverse display transform); premultiplied alpha 0 off the
        objects when the film is transparent.
    render_frame(...) -> RenderedFrame: the same pixels with the display curve and the frame's notes.
    display_to_linear(rgba, curve=None) -> the render-result pixels (curve: the scene's display curve).
    resolve_tam(obj, scene) -> the Tam an object is drawn with (its own, or the scene's default style).
    default_tam(style, tones, size, levels, seed) -> a scene default: the copy saved in the .blend, else the
        built-in TAM (core/builtins.py, cached on disk); store_default_tams(engine_id) saves them in the file.
    collect_items(depsgraph) -> DrawItems (no GPU); camera_view(depsgraph, camera, w, h) -> View;
    prepare_lights / make_scene_ubo / Drawer.draw_items / Drawer.draw_lines: the steps render_image and
    the viewport (rendered_viewport.draw_view) share.
Tone: scene_tone.py (lights, both models), scene_shading.py (materials, world), color_management.py (the
view transform).  Settings: properties.py (obj.tam_hatching, scene.tam_hatching).

The stages, in the order a frame calls them: default_tams.py (the scene's default TAM and its saving),
view.py (camera, output size, stroke size), items.py (collecting draw items), lights.py (lights and
shadow planning), drawer.py (the Drawer and the render targets kept between frames), display.py (display
transforms).  This module calls them in order and re-exports their names.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from . import color_management, mesh_batches, scene_shading, scene_tone, shaders
from .default_tams import (
    builtin_default,
    default_key,
    default_settings,
    default_tam,
    resolve_tam,
    scene_default_tam,
    store_default_tams,
)
from .display import cached_standard_curve, display_to_linear, image_luminance, modulation_texture
from .drawer import Drawer, kept_offscreen, shadow_targets
from .items import (
    DrawItem,
    ObjectShading,
    albedo_coords,
    cached_arrays,
    collect_items,
    geometry_mesh_key,
    make_item,
    mesh_key,
    muv_map,
    object_shading,
    tile_vary,
    world_bounds,
)
from .lights import (
    FrameLights,
    LightShadow,
    ShadowAtlas,
    ShadowView,
    _look_at,
    _ortho,
    _perspective,
    lights_inside,
    plan_atlas,
    shadow_views,
    sun_shadow_size,
)
from .view import STROKE_SIZE_HEIGHT, View, camera_screen, camera_view, output_size, stroke_size_factor

# The API other modules, tools and tests use (the stages' names, from one place).
__all__ = [
    "STROKE_SIZE_HEIGHT",
    "DrawItem",
    "Drawer",
    "FrameLights",
    "LightShadow",
    "NoCameraError",
    "ObjectShading",
    "RenderedFrame",
    "ShadowAtlas",
    "ShadowView",
    "View",
    "_look_at",
    "_ortho",
    "_perspective",
    "albedo_coords",
    "builtin_default",
    "cached_arrays",
    "cached_standard_curve",
    "camera_screen",
    "camera_view",
    "collect_items",
    "default_key",
    "default_settings",
    "default_tam",
    "display_to_linear",
    "geometry_mesh_key",
    "image_luminance",
    "kept_offscreen",
    "lights_inside",
    "make_item",
    "make_scene_ubo",
    "mesh_key",
    "modulation_texture",
    "muv_map",
    "object_shading",
    "output_size",
    "plan_atlas",
    "prepare_lights",
    "render_frame",
    "render_image",
    "resolve_tam",
    "scene_default_tam",
    "shadow_targets",
    "shadow_views",
    "store_default_tams",
    "stroke_size_factor",
    "sun_shadow_size",
    "tile_vary",
    "world_bounds",
]


class NoCameraError(RuntimeError):
    pass


def prepare_lights(
    depsgraph: Any,
    items: list[DrawItem],
    drawer: Drawer,
    curve: Any = None,
    screen: tuple[View, int, int] | None = None,
) -> FrameLights:
    """Lights, world and display curve of the evaluated scene; with shadows on, draws the shadow maps of
    the (up to MAX_SHADOWS) strongest lights that cast shadows.  ``curve``: the display curve to use
    (default: measured for the scene now).  ``screen``: (camera view, width, height) of the frame, which
    sizes the suns' maps (``sun_shadow_size``); default: the scene camera's at the output size, so that
    the viewport draws the shadows F12 renders.
    """
    scene = depsgraph.scene_eval
    s = scene.tam_hatching
    mode = getattr(s, "tone_from", "SCENE")
    notes: list[str] = []
    lights = scene_tone.lights_from_depsgraph(depsgraph, s.light_scale, mode, notes)
    drawn = scene_shading.drawn_world(scene, getattr(depsgraph, "view_layer_eval", None))
    world = scene_shading.world_light(drawn) if mode == "SCENE" else None
    if world is not None and world.note:
        notes.append(world.note)
    if world is not None and world.sun is not None:
        lights.insert(0, world.sun)  # first, as EEVEE's world sun
    bounds = world_bounds(items)
    if len(lights) > shaders.MAX_LIGHTS:
        # The shader takes MAX_LIGHTS: the strongest at the scene's centre.  Each other light joins the
        # nearest kept one of its type, which keeps the side it lights (as ambient light, the grid of
        # test_many_lights_all_count came out 0.063 lighter on the sphere; left out, 0.064 darker); with
        # none of its type it lights as ambient (scene model: the world's SH) or not at all (simple).
        center = tuple((bounds[0] + bounds[1]) / 2) if bounds is not None else (0.0, 0.0, 0.0)
        lights, rest = scene_tone.split_lights(lights, center, shaders.MAX_LIGHTS)
        lights, left = scene_tone.merge_lights(lights, rest)
        if world is not None:
            world.coeffs = world.coeffs + scene_tone.folded_coefficients(left, center)
        notes.append(
            f"{len(rest)} lights beyond the {shaders.MAX_LIGHTS} strongest are added to the nearest kept "
            "light of their type" + (f"; {len(left)} without one light as ambient light" if left else "")
        )
    # The colour lookup is measured here for F12; a viewport draw (its curve given) may not write data:
    # a timer measures it (color_management.luma_correction_for_drawing).
    if curve is None:
        curve = color_management.curve_for(depsgraph.scene)
        lut = color_management.luma_correction(depsgraph.scene) if mode == "SCENE" else None
    else:
        lut = color_management.luma_correction_for_drawing(depsgraph.scene) if mode == "SCENE" else None
    note = color_management.note_for(depsgraph.scene)
    if note:
        notes.append(note)
    for it in items:
        if it.shading is not None and it.shading.notes:
            notes.extend(n for n in it.shading.notes if n not in notes)
    out = FrameLights(lights, mode=mode, world=world, curve=curve, luma_lut=lut, notes=notes)
    linked = any(li.receivers is not None for li in lights[: shaders.MAX_LIGHTS])
    for it in items:
        it.light_mask = (
            scene_tone.light_mask(lights[: shaders.MAX_LIGHTS], it.name) if linked else shaders.ALL_LIGHTS
        )
    casters = [it for it in items if any(sf.shadow for sf in it.slot_surfaces)]
    if s.use_shadows and bounds is not None and casters:
        center = tuple((bounds[0] + bounds[1]) / 2)
        chosen = scene_tone.choose_shadow_lights(lights[: shaders.MAX_LIGHTS], center, shaders.MAX_SHADOWS)
        views = {}
        screen = screen or camera_screen(depsgraph)
        sun_size = sun_shadow_size(int(s.shadow_size), bounds, screen) if screen else int(s.shadow_size)
        for i in chosen:
            ls = shadow_views(lights[i], bounds, sun_size if lights[i].type == "SUN" else int(s.shadow_size))
            if ls is not None:
                views[i] = ls
                lights[i].is_key = True
        if views:
            out.atlas = plan_atlas(views, min(len(lights), shaders.MAX_LIGHTS), int(s.shadow_size))
            out.atlas.blockers = [lights[i].blockers for i, ls in views.items() for _v in ls.views]
            out.shadow = drawer.draw_shadow_map(casters, out.atlas)
    notes.extend(lights_inside([li for li in lights if not li.is_key], items))
    return out


def make_scene_ubo(settings: Any, view: View, frame: FrameLights, linear_output: bool = False) -> Any:
    """The SceneData uniform buffer for a view (the headlight stands in when the scene has no light)."""
    import gpu

    lights = frame.lights
    no_world = frame.world is None or frame.world.is_black
    if not lights and no_world:
        lights = [scene_tone.headlight(view.direction)]
    curve = frame.shown_curve
    data = shaders.pack_scene_data(
        view.view_proj,
        view.position,
        view.direction,
        view.perspective,
        tuple(settings.paper_color),
        tuple(settings.ink_color),
        scene_tone.pack_lights(lights),
        shadows=frame.atlas.data if frame.atlas is not None and frame.lights else None,
        shadow_strength=settings.shadow_strength,
        linear_output=linear_output,
        tone_model=scene_tone.TONE_MODES.get(frame.mode, 1.0),
        world_sh=frame.world.coeffs if frame.world is not None else None,
        display_black=float(curve.forward(0.0)),
        luma_lut=frame.luma_lut is not None,
    )
    return gpu.types.GPUUniformBuf(gpu.types.Buffer("FLOAT", data.size, data))


_RENDER_DRAWER = Drawer(between_frames=True)
# Mesh arrays of the last frame under geometry_mesh_key: unchanged meshes are not read again.
_RENDER_ARRAYS: dict[Any, mesh_batches.MeshArrays] = {}


def render_image(
    depsgraph: Any, width: int | None = None, height: int | None = None, camera: Any = None
) -> np.ndarray:
    """Draw a frame; (H, W, 4) float32 display-referred RGBA, bottom row first.  GPU context needed."""
    return render_frame(depsgraph, width, height, camera).pixels


@dataclass
class RenderedFrame:
    pixels: np.ndarray  # (H, W, 4) float32 display-referred RGBA, bottom row first
    curve: Any  # the scene's display curve the frame was toned with (for writing the result)
    notes: list[str]  # what was approximated


def render_frame(
    depsgraph: Any, width: int | None = None, height: int | None = None, camera: Any = None
) -> RenderedFrame:
    """``render_image`` with the display curve and the notes of the frame."""
    import gpu

    scene = depsgraph.scene
    s = depsgraph.scene_eval.tam_hatching
    if width is None or height is None:
        width, height = output_size(scene)
    camera = camera or scene.camera
    if camera is None:
        raise NoCameraError("TAM Hatching: the scene has no camera (set Scene > Camera)")
    ss = int(s.supersample)
    w, h = width * ss, height * ss
    view = camera_view(depsgraph, camera, w, h)
    hashed: dict[int, str | None] = {}  # pointers are valid within this frame's depsgraph only
    lapped_notes: list[str] = []
    items = collect_items(
        depsgraph,
        _RENDER_ARRAYS,
        key_fn=lambda obj, s: geometry_mesh_key(obj, s, hashed),
        lapped_notes=lapped_notes,
    )
    drawn = {it.key for it in items if it.key[0] == "geometry"}
    for key in [k for k in _RENDER_ARRAYS if k not in drawn]:
        del _RENDER_ARRAYS[key]
    drawer = _RENDER_DRAWER
    drawer.size_for(s, height, ss)
    frame = prepare_lights(depsgraph, items, drawer, screen=(view, w, h))
    frame.notes.extend(n for n in lapped_notes if n not in frame.notes)
    ubo = make_scene_ubo(s, view, frame)
    transparent = scene.render.film_transparent
    paper = tuple(s.paper_color)
    clear = (0.0, 0.0, 0.0, 0.0) if transparent else (*paper, 1.0)

    off = kept_offscreen("frame", w, h, "RGBA16F")
    try:
        with off.bind():
            fb = gpu.state.active_framebuffer_get()
            fb.clear(color=clear, depth=1.0)
            drawer.draw_items(items, ubo, frame.shadow_texture, frame.curve, frame.luma_lut)
            drawer.draw_lines(items, view, s, w, h)
            buf = fb.read_color(0, 0, w, h, 4, 0, "FLOAT")
    finally:
        frame.free()
        drawer.prune({drawer.batch_key(it) for it in items})  # keep what this frame drew, for the next
    buf.dimensions = w * h * 4
    px = np.asarray(buf, dtype=np.float32).reshape(h, w, 4)
    if ss > 1:
        px = px.reshape(height, ss, width, ss, 4).mean(axis=(1, 3))
    return RenderedFrame(px, frame.curve, frame.notes)
