"""The demo scene, built from code: Suzanne and a hatched globe, a moving light and a dollying camera.

Used by `scripts/demo` and the render benchmark. Everything it needs is made here and packed into the
.blend (the globe's modulation map included), so the saved file renders anywhere.
"""

from __future__ import annotations

import math
from typing import Any

import bpy
import numpy as np

from .render.engine import ENGINE_ID

FRAMES = 48


def globe_map(width: int = 512, height: int = 256, seed: int = 7) -> np.ndarray:
    """An equirectangular 'earth' of fractal-noise continents: (H, W) lightness, 1 = sea, 0.6 = land."""
    rng = np.random.default_rng(seed)
    lon = np.linspace(0, 2 * np.pi, width, endpoint=False)
    lat = np.linspace(-np.pi / 2, np.pi / 2, height)
    x = np.cos(lat)[:, None] * np.cos(lon)[None, :]
    y = np.cos(lat)[:, None] * np.sin(lon)[None, :]
    z = np.sin(lat)[:, None] * np.ones_like(lon)[None, :]
    field = np.zeros((height, width))
    for octave in range(5):  # sums of random waves on the sphere: seamless in longitude, no pole pinch
        f = 1.5 * 2**octave
        for _ in range(6):
            d = rng.standard_normal(3)
            d /= np.linalg.norm(d)
            field += np.sin(f * (d[0] * x + d[1] * y + d[2] * z) + rng.uniform(0, 2 * np.pi)) / 2**octave
    land = field > np.quantile(field, 0.62)
    light = np.where(land, 0.6, 1.0)
    light[np.abs(lat) > math.radians(72)] = 0.8  # ice caps, lighter than land
    return light


def _packed_image(name: str, light: np.ndarray) -> Any:
    h, w = light.shape
    img = bpy.data.images.new(name, w, h, alpha=False)
    rgba = np.ones((h, w, 4), np.float32)
    rgba[..., :3] = light[::-1, :, None]  # Blender's rows start at the bottom
    img.pixels.foreach_set(rgba.ravel())
    img.pack()
    return img


def _keyframes(obj: Any, path: str, frames_values: list[tuple[int, Any]]) -> None:
    for frame, value in frames_values:
        setattr(obj, path, value)
        obj.keyframe_insert(path, frame=frame)
    action = obj.animation_data.action
    for fcu in _fcurves(action):
        for kp in fcu.keyframe_points:
            kp.interpolation = "BEZIER"


def _fcurves(action: Any) -> list[Any]:
    """F-curves of an action, in the layered actions of Blender 4.4+ as in the older flat ones."""
    if hasattr(action, "layers") and len(action.layers):
        out = []
        for layer in action.layers:
            for strip in layer.strips:
                for bag in strip.channelbags:
                    out.extend(bag.fcurves)
        return out
    return list(action.fcurves)


def _clear_file() -> None:
    """Empty the open file without reloading it (reloading factory settings would drop the add-on)."""
    for coll in (
        bpy.data.objects,
        bpy.data.meshes,
        bpy.data.lights,
        bpy.data.cameras,
        bpy.data.materials,
        bpy.data.images,
        bpy.data.actions,
    ):
        for item in list(coll):
            coll.remove(item)
    for sc in list(bpy.data.scenes)[1:]:
        bpy.data.scenes.remove(sc)


def build(frames: int = FRAMES, resolution: tuple[int, int] = (640, 480), ground: bool = True) -> Any:
    """Replace the current file's contents with the demo scene; return the scene.  ``ground``: a floor and a
    backdrop, as most scenes have, each a plane tens of metres across with one UV square, the primitives'
    own (what strokes sized on the surface drew as bars ten times wider than the models' strokes).
    """
    _clear_file()
    scene = bpy.context.scene
    scene.name = "TAM Demo"
    scene.render.engine = ENGINE_ID
    scene.render.resolution_x, scene.render.resolution_y = resolution
    scene.render.resolution_percentage = 100
    scene.frame_start, scene.frame_end = 1, frames
    scene.render.fps = 24
    # Exact paper and ink in 8-bit output: no tone mapping by the view transform.
    scene.view_settings.view_transform = "Standard"
    scene.view_settings.look = "None"
    scene.view_settings.exposure = 0.0
    scene.view_settings.gamma = 1.0
    scene.render.dither_intensity = 0.0
    # Metadata that changes from run to run (date, render time, the file's path on this machine) would
    # make a frame's bytes differ between a farm node and a workstation: leave it out.
    scene.render.use_stamp_date = False
    scene.render.use_stamp_render_time = False
    scene.render.use_stamp_filename = False

    bpy.ops.mesh.primitive_monkey_add(size=2.0, location=(-1.3, 0.0, 0.0))
    suzanne = bpy.context.active_object
    suzanne.name = "Suzanne"
    suzanne.rotation_euler = (0.0, 0.0, math.radians(-20))
    mod = suzanne.modifiers.new("Subdivision", "SUBSURF")
    mod.levels = mod.render_levels = 2
    bpy.ops.object.shade_smooth()
    # No UV map (Suzanne's UV islands would each turn the hatching their own way): lapped patches instead.
    while suzanne.data.uv_layers:
        suzanne.data.uv_layers.remove(suzanne.data.uv_layers[0])
    s = suzanne.tam_hatching
    s.scheme = "VOLUME"
    # Tiles per unit: big enough tiles that the fine levels (long strokes) show (the 512 px default TAM at
    # 0.375 has the texels per unit that the 256 px one had at 0.75, over tiles twice as wide).
    s.stroke_scale = 0.375
    # Strokes that follow the form: Unwrap for Hatching's lapped patches on the base mesh, which the
    # Subdivision Surface carries (patches made on render need the base mesh's own topology).
    bpy.ops.object.select_all(action="DESELECT")
    suzanne.select_set(True)
    bpy.context.view_layer.objects.active = suzanne
    bpy.ops.tam.unwrap_for_hatching(method="LAPPED")

    bpy.ops.mesh.primitive_uv_sphere_add(segments=64, ring_count=32, radius=1.0, location=(1.4, 0.3, 0.0))
    globe = bpy.context.active_object
    globe.name = "Globe"
    globe.rotation_euler = (math.radians(23.4), 0.0, 0.0)
    bpy.ops.object.shade_smooth()
    g = globe.tam_hatching
    g.scheme = "THRESHOLD"
    g.stroke_scale = 0.55
    g.modulation_image = _packed_image("Globe Map", globe_map())
    g.modulation_uv_map = globe.data.uv_layers.active.name
    _keyframes(
        globe,
        "rotation_euler",
        [(1, (math.radians(23.4), 0, 0)), (frames, (math.radians(23.4), 0, math.radians(90)))],
    )

    if ground:
        bpy.ops.mesh.primitive_plane_add(size=40.0, location=(0.0, 8.0, -1.05))
        bpy.context.active_object.name = "Floor"
        bpy.ops.mesh.primitive_plane_add(
            size=40.0, location=(0.0, 9.0, 0.0), rotation=(math.radians(90), 0, 0)
        )
        bpy.context.active_object.name = "Backdrop"

    sun_data = bpy.data.lights.new("Key", "SUN")
    # Blender's units (Scene Lighting tone): strength 2.5 shows Blender's default grey 0.8 as a light
    # grey (0.64 scene-linear) where the sun falls square on, so the lit side still has a tone to hatch.
    sun_data.energy = 2.5
    sun = bpy.data.objects.new("Key", sun_data)
    scene.collection.objects.link(sun)
    # The light swings across the front: tone sweeps over both models.
    _keyframes(
        sun,
        "rotation_euler",
        [
            (1, (math.radians(50), 0.0, math.radians(-60))),
            (frames, (math.radians(40), 0.0, math.radians(50))),
        ],
    )

    fill_data = bpy.data.lights.new("Fill", "SUN")
    fill_data.energy = 0.4  # keeps the shadow side from going solid black
    fill = bpy.data.objects.new("Fill", fill_data)
    fill.rotation_euler = (math.radians(80), 0.0, math.radians(150))
    scene.collection.objects.link(fill)

    cam_data = bpy.data.cameras.new("Camera")
    cam_data.lens = 50
    cam = bpy.data.objects.new("Camera", cam_data)
    scene.collection.objects.link(cam)
    scene.camera = cam
    cam.rotation_euler = (math.radians(90), 0.0, 0.0)
    # The dolly: strokes must keep their size on screen as the models grow.
    _keyframes(cam, "location", [(1, (0.0, -11.0, 0.0)), (frames, (0.0, -8.0, 0.0))])
    scene.frame_set(1)
    return scene
