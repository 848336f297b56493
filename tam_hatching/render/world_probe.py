"""Light from any world node tree, evaluated by Blender's own renderer: a small Cycles panorama of a
temporary scene that holds only the world, reduced to the diffuse spherical harmonics the shader uses
(bands 0-1, as EEVEE's world light) and, as EEVEE does, the light above the world's Sun Threshold taken
out as a sun (``World.sun_threshold``, ``use_sun_shadow``).

A sky's sun disc is far smaller than a panorama's pixel, so the panorama is drawn without it and the
disc is rendered apart, through a narrow camera aimed at it: the excess over the threshold there is the
sun's irradiance.  Light Path outputs are fixed as a diffuse ray sees them, since EEVEE's world light is
not what the camera sees.

Rendering is impossible inside ``RenderEngine.render`` (one render cannot start another), so this runs
before the frame, on the main thread: from the render_pre handler (command-line and scripted renders),
and from a timer after the world changes (the viewport, F12 in the app, whose render_pre runs on the
render thread).  Results are cached by the world's content: in memory and on disk.
"""

from __future__ import annotations

import hashlib
import logging
import math
import os
import tempfile
import threading
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import bpy
import numpy as np

from ..assets.datablocks import cache_dir
from ..core import irradiance

logger = logging.getLogger(__name__)

PANORAMA = (64, 32)  # an equirectangular panorama: diffuse light needs no more (bands 0-1)
PANORAMA_SAMPLES = 16
SUN_RES = 48  # the sun's camera: the disc spans about a quarter of its width
SUN_SAMPLES = 16
PROBE_VERSION = 1  # part of the disk key: bump when what is stored changes

# What a diffuse ray sees of a Light Path node (EEVEE lights with the world as such a ray would).
_LIGHT_PATH = {
    "Is Camera Ray": 0.0,
    "Is Shadow Ray": 0.0,
    "Is Diffuse Ray": 1.0,
    "Is Glossy Ray": 0.0,
    "Is Singular Ray": 0.0,
    "Is Reflection Ray": 1.0,
    "Is Transmission Ray": 0.0,
    "Is Volume Scatter Ray": 0.0,
    "Ray Length": 1e10,
    "Ray Depth": 1.0,
    "Diffuse Depth": 1.0,
    "Glossy Depth": 0.0,
    "Transparent Depth": 0.0,
    "Transmission Depth": 0.0,
    "Portal Depth": 0.0,
}
_SUN_SKIES = ("SINGLE_SCATTERING", "MULTIPLE_SCATTERING", "NISHITA")


@dataclass
class WorldEval:
    coeffs: np.ndarray  # (9, 3) diffuse SH of the world below the threshold (core.irradiance)
    sun: np.ndarray = field(default_factory=lambda: np.zeros(3))  # irradiance of the extracted sun
    sun_direction: np.ndarray = field(default_factory=lambda: np.array([0.0, 0.0, 1.0]))  # toward it
    sun_shadow: bool = True


_CACHE: dict[str, WorldEval] = {}
_FAILED: dict[str, str] = {}  # key -> why it could not be evaluated (not tried again)
BUSY = threading.Lock()  # held while a probe renders: its own render_pre must not start another


# --- the world's content -------------------------------------------------------------------------------

_SKIP_PROPS = {
    "location",
    "location_absolute",
    "width",
    "height",
    "select",
    "show_options",
    "show_preview",
    "hide",
    "show_texture",
    "label",
    "color",
    "use_custom_color",
    "parent",
    "warning_propagation",
    "name",
}


def _plain(v: Any, depth: int) -> Any:
    if isinstance(v, (bool, int, str)) or v is None:
        return v
    if isinstance(v, float):
        return repr(v)
    if isinstance(v, bpy.types.Image):
        return ("image", v.name_full, v.filepath, v.source, tuple(v.size), bool(v.is_dirty))
    if isinstance(v, bpy.types.NodeTree):
        return ("tree", _tree_state(v, depth + 1)) if depth < 4 else ("tree", v.name_full)
    if isinstance(v, bpy.types.ID):
        return ("id", v.name_full)
    try:
        return tuple(_plain(x, depth) for x in v)
    except TypeError:
        return str(v)


def _tree_state(tree: Any, depth: int = 0) -> tuple:
    nodes = []
    for node in tree.nodes:
        props = []
        for p in node.bl_rna.properties:
            k = p.identifier
            if p.is_readonly or k in _SKIP_PROPS or k.startswith("bl_"):
                continue
            props.append((k, _plain(getattr(node, k, None), depth)))
        inputs = [
            (s.identifier, _plain(s.default_value, depth))
            for s in node.inputs
            if not s.is_linked and hasattr(s, "default_value")
        ]
        nodes.append((node.name, node.bl_idname, tuple(props), tuple(inputs)))
    links = [
        (lk.from_node.name, lk.from_socket.identifier, lk.to_node.name, lk.to_socket.identifier, lk.is_muted)
        for lk in tree.links
    ]
    return (tuple(sorted(nodes)), tuple(sorted(links)))


def world_key(world: Any) -> str:
    """A digest of what the world's light depends on: its node tree's values and links, its sun settings
    and Blender's version (another version may evaluate a sky differently).
    """
    tree = world.node_tree
    payload = (
        PROBE_VERSION,
        bpy.app.version_string,
        _tree_state(tree) if tree is not None else None,
        tuple(world.color),
        float(getattr(world, "sun_threshold", 0.0)),
        bool(getattr(world, "use_sun_shadow", True)),
    )
    return hashlib.blake2b(repr(payload).encode(), digest_size=16).hexdigest()


# --- cache ---------------------------------------------------------------------------------------------


def _disk_path(key: str) -> Path | None:
    try:
        return cache_dir() / "worlds" / f"{key}.npz"
    except (OSError, RuntimeError, ValueError):
        return None


def _load(key: str) -> WorldEval | None:
    path = _disk_path(key)
    if path is None or not path.exists():
        return None
    try:
        with np.load(path, allow_pickle=False) as z:
            ev = WorldEval(z["coeffs"], z["sun"], z["sun_direction"], bool(z["sun_shadow"]))
    except (OSError, ValueError, KeyError, EOFError):
        return None
    if ev.coeffs.shape != (9, 3) or not all(np.all(np.isfinite(a)) for a in (ev.coeffs, ev.sun)):
        return None
    return ev


def _save(key: str, ev: WorldEval) -> None:
    path = _disk_path(key)
    if path is None:
        return
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=path.parent, suffix=".tmp")
        try:  # written whole, then moved: a reader never sees half a file
            with os.fdopen(fd, "wb") as f:
                arrays = {"coeffs": ev.coeffs, "sun": ev.sun, "sun_direction": ev.sun_direction}
                np.savez(f, sun_shadow=ev.sun_shadow, **arrays)
            os.replace(tmp, path)
        finally:
            if os.path.exists(tmp):
                os.unlink(tmp)
        for old in sorted(path.parent.glob("*.npz"), key=lambda p: p.stat().st_mtime)[:-64]:
            old.unlink(missing_ok=True)
    except OSError:
        pass


def cached(world: Any) -> tuple[WorldEval | None, str]:
    """(the world's evaluation if one is at hand, in memory or on disk; why not, else "")."""
    try:
        key = world_key(world)
    except (AttributeError, RuntimeError, ReferenceError) as e:
        return None, f"its content could not be read ({e})"
    hit = _CACHE.get(key)
    if hit is None:
        hit = _load(key)
        if hit is not None:
            _CACHE[key] = hit
    if hit is not None:
        return hit, ""
    return None, _FAILED.get(key, "not evaluated yet")


def ensure(world: Any) -> WorldEval | None:
    """The world's evaluation, rendering it now if needed (main thread only, outside a render)."""
    if world is None:
        return None
    hit, _ = cached(world)
    if hit is not None:
        return hit
    if threading.current_thread() is not threading.main_thread() or not BUSY.acquire(blocking=False):
        return None
    key = world_key(world)
    if key in _FAILED:
        BUSY.release()
        return None
    try:
        ev = evaluate(world)
    except Exception as e:  # a world Cycles cannot render: the fallback lights, with a note
        logger.warning("TAM Hatching: world '%s' could not be evaluated: %s", world.name, e)
        _FAILED[key] = f"Cycles could not evaluate it ({e})"
        return None
    finally:
        BUSY.release()
    if len(_CACHE) > 32:
        _CACHE.clear()
    _CACHE[key] = ev
    _save(key, ev)
    return ev


# --- evaluation ----------------------------------------------------------------------------------------


def _fix_light_paths(tree: Any, depth: int = 0) -> None:
    for node in list(tree.nodes):
        if node.type == "GROUP" and node.node_tree is not None and depth < 4:
            node.node_tree = node.node_tree.copy()
            _fix_light_paths(node.node_tree, depth + 1)
        if node.type != "LIGHT_PATH":
            continue
        for out in node.outputs:
            for link in list(out.links):
                value = tree.nodes.new("ShaderNodeValue")
                value.outputs[0].default_value = _LIGHT_PATH.get(out.name, 0.0)
                tree.links.new(value.outputs[0], link.to_socket)


def _sun_skies(tree: Any) -> list[Any]:
    return [
        n
        for n in tree.nodes
        if n.type == "TEX_SKY" and getattr(n, "sky_type", "") in _SUN_SKIES and getattr(n, "sun_disc", False)
    ]


def sky_sun_direction(node: Any) -> np.ndarray:
    """The direction toward a Sky Texture's sun (measured: rotation 0 puts it toward +Y)."""
    e, r = float(node.sun_elevation), float(node.sun_rotation)
    return np.array([math.cos(e) * math.sin(r), math.cos(e) * math.cos(r), math.sin(e)])


def _render(
    world: Any, camera: Any, rotation: Any, size: tuple[int, int], samples: int, folder: str
) -> np.ndarray:
    """(h, w, 3) scene-linear radiance of the world seen through ``camera`` (camera data) turned by
    ``rotation`` (an Euler), row 0 at the bottom: a Cycles render of a temporary scene holding only it.
    """
    scene = bpy.data.scenes.new("TAM world probe")
    ob = bpy.data.objects.new("TAM world probe", camera)
    ob.rotation_euler = rotation
    img = None
    try:
        scene.world = world
        scene.render.engine = "CYCLES"
        c = scene.cycles
        c.device, c.samples, c.use_denoising = "CPU", samples, False
        c.use_adaptive_sampling = False
        c.pixel_filter_type = "BOX"
        c.seed = 1
        r = scene.render
        r.resolution_x, r.resolution_y, r.resolution_percentage = size[0], size[1], 100
        r.film_transparent = False
        r.use_compositing = False
        r.use_sequencer = False
        r.image_settings.file_format = "OPEN_EXR"
        r.image_settings.color_depth = "32"
        r.filepath = os.path.join(folder, "probe.exr")
        scene.collection.objects.link(ob)
        scene.camera = ob
        bpy.ops.render.render(write_still=True, scene=scene.name)
        img = bpy.data.images.load(r.filepath)
        w, h = int(img.size[0]), int(img.size[1])
        if (w, h) != size:
            raise RuntimeError(f"the probe render is {w} x {h}, not {size[0]} x {size[1]}")
        px = np.empty(w * h * img.channels, np.float32)
        img.pixels.foreach_get(px)
        return px.reshape(h, w, img.channels)[..., :3].astype(np.float64)
    finally:
        if img is not None:
            bpy.data.images.remove(img)
        bpy.data.objects.remove(ob)
        bpy.data.scenes.remove(scene)


def _clamp_max(rgb: np.ndarray, limit: float) -> np.ndarray:
    """EEVEE's brightness clamp: the colour scaled so that its largest component is at most ``limit``."""
    m = np.maximum(rgb.max(axis=-1, keepdims=True), 1e-8)
    return rgb * np.clip(limit / m, 0.0, 1.0)


def _panorama(world: Any, folder: str) -> np.ndarray:
    cam = bpy.data.cameras.new("TAM world probe")
    cam.type = "PANO"
    if hasattr(cam, "panorama_type"):
        cam.panorama_type = "EQUIRECTANGULAR"
    else:  # before 4.0 the panorama type was Cycles' own
        cam.cycles.panorama_type = "EQUIRECTANGULAR"
    try:
        # Turned so that the image maps as an Environment Texture (core.irradiance's convention).
        return _render(world, cam, (math.pi / 2.0, 0.0, -math.pi / 2.0), PANORAMA, PANORAMA_SAMPLES, folder)
    finally:
        bpy.data.cameras.remove(cam)


def _sun_patch(world: Any, direction: np.ndarray, size: float, folder: str) -> tuple[np.ndarray, np.ndarray]:
    """(the radiance of a square view about ``direction`` spanning ``size`` radians, (n, n, 3); each
    pixel's unit direction and solid angle, (n, n, 4)).
    """
    from mathutils import Vector

    cam = bpy.data.cameras.new("TAM world probe sun")
    cam.sensor_fit = "HORIZONTAL"
    cam.angle = size
    quat = Vector(tuple(direction)).to_track_quat("-Z", "Y")
    try:
        px = _render(world, cam, quat.to_euler(), (SUN_RES, SUN_RES), SUN_SAMPLES, folder)
    finally:
        bpy.data.cameras.remove(cam)
    n, t = SUN_RES, math.tan(size / 2.0)
    c = ((np.arange(n) + 0.5) / n * 2.0 - 1.0) * t
    x, y = np.meshgrid(c, c)  # row 0 at the bottom: y grows with the row
    local = np.stack([x, y, -np.ones_like(x)], axis=-1)
    r = np.linalg.norm(local, axis=-1)
    omega = (2.0 * t / n) ** 2 / r**3
    dirs = (local / r[..., None]) @ np.asarray(quat.to_matrix(), dtype=np.float64).T
    return px, np.concatenate([dirs, omega[..., None]], axis=-1)


def evaluate(world: Any) -> WorldEval:
    """Render the world (see the module docs) and reduce it to diffuse light and a sun."""
    threshold = float(getattr(world, "sun_threshold", 0.0))
    limit = threshold if threshold > 0.0 else math.inf  # 0: EEVEE extracts no sun
    copy = world.copy()  # the panorama's world: Light Path as a diffuse ray, no sun disc
    groups = []
    try:
        cycles = getattr(copy, "cycles", None)
        if cycles is not None and hasattr(cycles, "sampling_method"):
            # Only camera rays see the world here: its importance map (6 s of a sky's 7.5) is not needed.
            cycles.sampling_method = "NONE"
        if copy.node_tree is not None:
            before = {n.name for n in bpy.data.node_groups}
            _fix_light_paths(copy.node_tree)
            groups = [g for g in bpy.data.node_groups if g.name not in before]
            suns = _sun_skies(copy.node_tree)
            for node in suns:
                node.sun_disc = False
        else:
            suns = []
        with tempfile.TemporaryDirectory(prefix="tam_world_") as folder:
            pano = _panorama(copy, folder)
            if not np.all(np.isfinite(pano)):
                raise RuntimeError("the world's radiance is not finite")
            pano = np.clip(pano, 0.0, None)
            kept = _clamp_max(pano, limit)
            d, omega = irradiance.equirect_directions(*pano.shape[:2])
            excess = (pano - kept).reshape(-1, 3) * omega.reshape(-1, 1)
            sun = excess.sum(axis=0)
            pull = (d.reshape(-1, 3) * np.linalg.norm(excess, axis=1)[:, None]).sum(axis=0)
            if suns and threshold > 0.0:
                # The disc, rendered with the original world (Light Path fixed the same way).
                for node in _sun_skies(world.node_tree):
                    ds = sky_sun_direction(node)
                    span = max(4.0 * float(node.sun_size), math.radians(2.0))
                    patch_world = copy.copy()
                    try:
                        for n in patch_world.node_tree.nodes:
                            if n.type == "TEX_SKY" and n.name == node.name:
                                n.sun_disc = True
                        px, geo = _sun_patch(patch_world, ds, span, folder)
                    finally:
                        bpy.data.worlds.remove(patch_world)
                    px = np.clip(np.nan_to_num(px, nan=0.0, posinf=0.0), 0.0, None)
                    ex = (px - _clamp_max(px, limit)).reshape(-1, 3) * geo[..., 3].reshape(-1, 1)
                    sun += ex.sum(axis=0)
                    pull += (geo[..., :3].reshape(-1, 3) * np.linalg.norm(ex, axis=1)[:, None]).sum(axis=0)
    finally:
        bpy.data.worlds.remove(copy)
        for g in groups:
            bpy.data.node_groups.remove(g)
    coeffs = irradiance.diffuse_coefficients(irradiance.sh_project(kept), bands=1)
    norm = float(np.linalg.norm(pull))
    direction = pull / norm if norm > 0.0 else np.array([0.0, 0.0, 1.0])
    return WorldEval(coeffs, sun, direction, bool(getattr(world, "use_sun_shadow", True)))
