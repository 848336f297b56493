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
"""

from __future__ import annotations

import json
import math
import zlib
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from functools import cache as cache_call
from functools import lru_cache
from typing import Any

import bpy
import numpy as np
import numpy.typing as npt
from mathutils import Matrix, Vector

from ..core import pack
from ..core.builtins import builtin_sizes, builtin_tam
from ..core.display_curve import standard_curve
from ..core.generate import DEFAULT_SIZES
from ..core.raster import LUMA
from ..core.tam import Tam
from ..nodes.assets import (
    DEFAULT_KEY,
    assignable,
    cache_dir,
    default_carrier,
    get_tam_for_object,
    new_tam,
    tam_block_for_object,
    tam_from_block,
)
from . import color_management, gpu_textures, mesh_batches, scene_shading, scene_tone, shaders, surfaces


class NoCameraError(RuntimeError):
    pass


# --- TAMs -------------------------------------------------------------------------------------------------


def default_key(style: str, tones: int, size: int, levels: int, seed: int) -> str:
    """What names a scene's default TAM: the settings a user picks, not the generator's version, so a default
    saved in a .blend keeps its look on a machine whose add-on or numpy differ.
    """
    return json.dumps([str(style), int(tones), list(builtin_sizes(size, levels)), int(seed)])


def default_settings(scene: Any) -> tuple[str, int, int, int, int]:
    s = scene.tam_hatching
    return s.default_style, s.default_tones, s.default_size, s.default_levels, s.default_seed


@lru_cache(maxsize=16)
def builtin_default(style: str, tones: int, size: int, levels: int, seed: int) -> Tam:
    """The built-in TAM of a style, the same one *Add Built-in TAM* adds: from the built-ins' file cache, else
    generated (takes seconds) and cached there; kept per process and parameter set.
    """
    sizes = builtin_sizes(size, levels)
    return builtin_tam(style, int(tones), sizes, int(seed), folder=cache_dir())


def default_tam(
    style: str = "hatch",
    tones: int = 64,
    size: int = DEFAULT_SIZES[0],
    levels: int = len(DEFAULT_SIZES),
    seed: int = 1,
) -> Tam:
    """A scene's default TAM: the copy saved in the open .blend (store_default_tams), else the built-in."""
    carrier = default_carrier(default_key(style, tones, size, levels, seed))
    if carrier is not None:
        try:
            tam = tam_from_block(carrier)
        except ValueError as exc:  # damaged: the built-in is the same TAM
            print(f"TAM Hatching: {exc}; using the built-in default instead", flush=True)
            tam = None
        if tam is not None:
            return tam
    return builtin_default(style, int(tones), int(size), int(levels), int(seed))


def scene_default_tam(scene: Any) -> Tam:
    return default_tam(*default_settings(scene))


def resolve_tam(obj: Any, scene: Any, default: Callable[[], Tam] | None = None) -> Tam:
    """The TAM an object is drawn with: its own, else the scene's default (``default()``, which a caller
    drawing many objects makes once for all of them).
    """
    tam = get_tam_for_object(obj)
    if tam is None and getattr(obj, "original", None) is not None and obj.original is not obj:
        tam = get_tam_for_object(obj.original)
    if tam is not None:
        return tam
    return default() if default is not None else scene_default_tam(scene)


def store_default_tams(engine_id: str) -> list[Any]:
    """Save each hatched scene's default TAM into the .blend (a carrier node group) where an object is drawn
    with it, so that any machine renders the file without generating it, and drop the saved defaults
    nothing needs any more.  Runs before a save, on the main thread.  Returns the carriers kept.
    """
    needed: dict[str, Any] = {}
    for scene in bpy.data.scenes:
        if scene.library is not None or scene.render.engine != engine_id:
            continue
        if any(tam_block_for_object(o) is None for o in assignable(scene.objects)):
            needed.setdefault(default_key(*default_settings(scene)), scene)
    kept = []
    for key, scene in needed.items():
        carrier = default_carrier(key)
        if carrier is None:
            label = scene.tam_hatching.default_style.replace("_", " ").title()
            carrier = new_tam(scene_default_tam(scene), f"TAM Default {label}")
            carrier[DEFAULT_KEY] = key
        kept.append(carrier)
    for ng in list(bpy.data.node_groups):
        # Only the fake user left: no object was given it by hand.
        if ng.library is None and DEFAULT_KEY in ng and ng not in kept and ng.users <= int(ng.use_fake_user):
            bpy.data.node_groups.remove(ng)
    return kept


# --- colour -------------------------------------------------------------------------------------------------


def _srgb_decode(c: np.ndarray) -> np.ndarray:
    c = np.clip(c, 0.0, 1.0).astype(np.float32, copy=False)
    out = np.power((c + np.float32(0.055)) * np.float32(1.0 / 1.055), np.float32(2.4))
    np.copyto(out, c * np.float32(1.0 / 12.92), where=c <= np.float32(0.04045))
    return out


@lru_cache(maxsize=1)
def _half_lut() -> np.ndarray:
    """SRGB decode of every float16 bit pattern (offscreen values are halfs: a table lookup is exact)."""
    halfs = np.arange(65536, dtype=np.uint32).astype(np.uint16).view(np.float16).astype(np.float32)
    return _srgb_decode(np.nan_to_num(halfs, nan=0.0, posinf=1.0, neginf=0.0))


def display_to_linear(rgba: npt.ArrayLike, halfs: bool = False, curve: Any = None) -> np.ndarray:
    """Display RGB -> render-result values (alpha kept): the inverse of the scene's display transform
    ``curve`` (a core.display_curve.DisplayCurve), or of the 'Standard' view when None.

    ``halfs``: the values are exactly float16 (read from the RGBA16F offscreen): use a lookup table.
    """
    if curve is not None:
        return color_management.display_to_scene_linear(rgba, curve, halfs)
    out = np.array(rgba, dtype=np.float32, copy=True)
    if halfs:
        out[..., :3] = _half_lut()[out[..., :3].astype(np.float16).view(np.uint16)]
    else:
        out[..., :3] = _srgb_decode(out[..., :3])
    return out


def image_luminance(image: Any) -> np.ndarray:
    """(H, W) scene-linear Rec. 709 luminance of an image, bottom row first (what the modulation uses).

    ``Image.pixels`` of a byte image holds its stored, display-encoded values: decoded here as Blender's
    own sRGB texture of it would be; float images and non-colour data are used as they are.
    """
    n = len(image.pixels)  # loads the image when it is not yet
    w, h = image.size
    if n == 0 or w * h * image.channels != n:
        raise ValueError(f"image {image.name!r} has no pixels")
    px = np.empty(n, np.float32)
    image.pixels.foreach_get(px)
    px = px.reshape(h, w, image.channels)
    rgb = px[..., :3] if image.channels >= 3 else np.repeat(px[..., :1], 3, axis=-1)
    if not image.is_float and not image.colorspace_settings.is_data:
        rgb = _srgb_decode(rgb)
    return rgb @ LUMA.astype(np.float32)


def modulation_texture(image: Any) -> gpu_textures.ModulationTexture | None:
    """An image's modulation pyramid, cached on what identifies its pixels (rebuilt while it has unsaved
    edits); None when it cannot be read (drawn unmodulated).
    """
    try:
        key = (
            None
            if image.is_dirty
            else (
                image.name_full,
                image.as_pointer(),
                tuple(image.size),
                image.filepath_raw,
                image.source,
                image.packed_file is not None,
                image.colorspace_settings.name,
                image.is_float,
            )
        )
        return gpu_textures.get_modulation(key, lambda: image_luminance(image))
    except (ValueError, RuntimeError, ReferenceError):
        return None


# --- what to draw -----------------------------------------------------------------------------------------


@dataclass
class DrawItem:
    key: Any  # mesh arrays / batch cache key
    arrays: mesh_batches.MeshArrays
    matrix: Matrix
    scheme: str
    tam: Tam
    layout: str
    threshold_seed: int
    uv_xform: tuple[float, float, float, float]
    tone_params: tuple[float, float, float, float]
    per_pixel: bool
    lod_bias: float
    modulation_image: Any
    modulation_strength: float
    tile_vary: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 0.0)
    shading: Any = None  # ObjectShading (scene tone model); None: Blender's grey 0.8
    slot_surfaces: tuple[surfaces.SlotSurface, ...] = (surfaces.OPAQUE,)  # per material slot

    def draw_ranges(self) -> list[tuple[surfaces.SlotSurface, int, int]]:
        """(surface, first index, index count) of each material slot's triangles."""
        out = []
        for slot, first, count in self.arrays.slot_ranges():
            if count > 0:
                surface = self.slot_surfaces[min(int(slot), len(self.slot_surfaces) - 1)]
                out.append((surface, 3 * int(first), 3 * int(count)))
        return out

    @property
    def drawn(self) -> bool:
        return any(sf.draw for sf in self.slot_surfaces)


def _settings(obj: Any) -> Any:
    s = getattr(obj, "tam_hatching", None)
    if s is None:
        raise RuntimeError("TAM Hatching settings are not registered (enable the add-on)")
    return s


def _scheme_for(tam: Tam, scheme: str, layout: str) -> tuple[str, str]:
    """Fall back where a TAM cannot feed a scheme (six-tone needs 6 tones, the paper layout 2^k - 1)."""
    if scheme == "BLEND6" and len(tam.tones) < 6:
        return "VOLUME", "full"
    if scheme == "VOLUME" and layout == "paper" and pack.paper_layout_error(len(tam.tones), len(tam.sizes)):
        return "VOLUME", "full"
    return scheme, layout


def tile_vary(name: str, on: bool, seed: int) -> tuple[float, float, float, float]:
    """The shader's repetition breaking for an object (ObjectData.tile_vary): off, or on with a tile
    offset and a patch seed drawn from its name and seed (crc32: the same in every process).
    """
    if not on:
        return (0.0, 0.0, 0.0, 0.0)
    rng = np.random.default_rng([zlib.crc32(name.encode("utf-8")), int(seed)])
    u, v, w = rng.random(3)
    return (1.0, float(u), float(v), float(w) * 256.0)


@dataclass
class ObjectShading:
    """An object's albedo for the scene tone model: per material slot, and the one texture looked up."""

    slot_albedo: np.ndarray  # (k, 4): rgb, w = times the texture
    slot_add: np.ndarray  # (k, 3)
    slot_emission: np.ndarray | None = None  # (k, 3) scene-linear, None: none
    texture: scene_shading.Texture = scene_shading.NO_TEXTURE
    notes: list[str] | None = None


def object_shading(obj: Any, s: Any) -> ObjectShading:
    """Albedo of an evaluated object from its materials ("Tone from Material"), or the 0.8 grey."""
    grey = ObjectShading(np.array([[*scene_shading.DEFAULT_ALBEDO, 0.0]]), np.zeros((1, 3)))
    if not getattr(s, "use_material_tone", True):
        return grey
    mats = [slot.material for slot in getattr(obj, "material_slots", ())][: shaders.MAX_SLOTS]
    if not mats:
        return grey
    albedo = np.zeros((len(mats), 4))
    add = np.zeros((len(mats), 3))
    emission = np.zeros((len(mats), 3))
    out = ObjectShading(albedo, add, slot_emission=emission, notes=[])
    # The modulation image takes the one sampler: an image then gives its slots their tint alone.
    override = s.modulation_image is not None
    for i, mat in enumerate(mats):
        a = scene_shading.material_albedo(mat)
        if a.note:
            out.notes.append(a.note)
        albedo[i, :3], add[i], emission[i] = a.color, a.add, a.emission
        if not a.texture or (override and a.texture.image is not None):
            continue
        if not out.texture:
            out.texture = a.texture
        if a.texture == out.texture:
            albedo[i, 3] = 1.0
        else:
            # One texture per object: the others' slots take their tint alone.
            out.notes.append(f"object '{obj.name}': only one base-colour texture is looked up per object")
    return out


def muv_map(s: Any, shading: ObjectShading | None) -> str:
    """The UV map of the ``muv`` attribute: the modulation image's, else the base-colour texture's."""
    if s.modulation_image is not None or shading is None or not shading.texture:
        return s.modulation_uv_map
    return shading.texture.coords.uv_map


def albedo_coords(
    coords: scene_shading.Coords, arrays: mesh_batches.MeshArrays
) -> tuple[bool, np.ndarray, np.ndarray]:
    """(from the position, lo, inv): the shader looks textures up at ``(source - lo) * inv``, the source
    being the object position or (UV, 0).  Generated coordinates map the texture space, Blender's way: the
    bounds, an axis of no extent taken as 2 wide about its middle (so a flat plane lies at 0.5).
    """
    k, t = np.asarray(coords.scale, np.float64), np.asarray(coords.offset, np.float64)
    lo, size = np.zeros(3), np.ones(3)
    if coords.source == "Generated":
        b_lo, b_hi = arrays.bounds()
        flat = (b_hi - b_lo) <= 1e-12
        lo = np.where(flat, 0.5 * (b_lo + b_hi) - 1.0, b_lo)
        size = np.where(flat, 2.0, b_hi - b_lo)
    # co = (p - lo) / size * k + t = (p - (lo - t * size / k)) * (k / size)
    return coords.source != "UV", lo - t * size / k, k / size


def make_item(
    obj: Any,
    matrix: Any,
    arrays: mesh_batches.MeshArrays,
    key: Any,
    scene: Any,
    shading: ObjectShading | None = None,
    slots: tuple[surfaces.SlotSurface, ...] = (surfaces.OPAQUE,),
    default_tam: Callable[[], Tam] | None = None,
) -> DrawItem:
    s = _settings(obj)
    tam = resolve_tam(obj, scene, default_tam)
    scheme, layout = _scheme_for(tam, s.scheme, s.volume_layout)
    c, n = math.cos(s.stroke_rotation), math.sin(s.stroke_rotation)
    k = s.stroke_scale
    return DrawItem(
        key=key,
        arrays=arrays,
        matrix=Matrix(matrix),
        scheme=scheme,
        tam=tam,
        layout=layout,
        threshold_seed=int(s.threshold_seed),
        uv_xform=(k * c, -k * n, k * n, k * c),
        tone_params=(s.tone_gamma, s.tone_contrast, s.tone_offset, s.ambient),
        per_pixel=s.lighting == "PIXEL",
        lod_bias=s.lod_bias,
        modulation_image=s.modulation_image,
        modulation_strength=s.modulation_strength if s.modulation_image is not None else 0.0,
        tile_vary=tile_vary(getattr(obj, "original", obj).name, s.tile_variation, s.tile_seed),
        shading=shading if shading is not None else object_shading(obj, s),
        slot_surfaces=slots,
    )


def mesh_key(obj: Any, settings: Any) -> tuple:
    data = obj.data
    ptr = data.as_pointer() if data is not None else obj.as_pointer()
    return (obj.type, ptr, settings.uv_map, settings.modulation_uv_map)


def geometry_mesh_key(obj: Any, settings: Any, hashed: dict[int, str | None] | None = None) -> tuple:
    """A mesh key valid from one frame to the next: the evaluated mesh's content
    (``mesh_batches.geometry_key``), for ``render_frame``'s arrays kept between frames.  Each render
    evaluates a new depsgraph, so data pointers change every frame (and a freed mesh's address can come
    back for another one): objects whose mesh cannot be hashed (curves, text) keep the pointer key, which
    ``render_frame`` drops after each frame.  ``hashed``: the frame's hashes by data pointer (instances of
    one mesh hash it once).
    """
    data = obj.data if obj.type == "MESH" else None
    geometry = None
    if data is not None:
        ptr = data.as_pointer()
        if hashed is None or ptr not in hashed:
            geometry = mesh_batches.geometry_key(data)
            if hashed is not None:
                hashed[ptr] = geometry
        else:
            geometry = hashed[ptr]
    if geometry is None:
        return mesh_key(obj, settings)
    return ("geometry", geometry, len(obj.material_slots), settings.uv_map, settings.modulation_uv_map)


def collect_items(
    depsgraph: Any, cache: dict | None = None, key_fn: Any = None, visible: Any = None
) -> list[DrawItem]:
    """Every surface instance of the evaluated depsgraph (those only casting a shadow too: see
    ``DrawItem.drawn``; objects with no surface at all, such as a fog box, are left out).

    ``cache`` maps mesh keys (``key_fn(obj, settings)``, default ``mesh_key``: valid within one frame) to
    arrays; the viewport passes a persistent cache with name-based keys and drops entries on updates.
    ``visible(original_object)`` filters objects that are not instances (the viewport's eye toggles).
    """
    cache = {} if cache is None else cache
    key_fn = key_fn or mesh_key
    scene = depsgraph.scene_eval
    with_edges = bool(scene.tam_hatching.use_lines)
    materials = surfaces.SurfaceCache()
    scene_default = cache_call(lambda: scene_default_tam(scene))  # looked up once a frame, when needed
    items = []
    for inst in depsgraph.object_instances:
        obj = inst.object
        if obj.type not in mesh_batches.MESHABLE or not inst.show_self:
            continue
        if visible is not None and not inst.is_instance and not visible(obj.original):
            continue
        slots = materials.object_slots(obj)
        if not any(sf.draw or sf.shadow for sf in slots):
            continue
        s = _settings(obj)
        shading = object_shading(obj, s)
        muv = muv_map(s, shading)
        tuv = surfaces.texture_uv_map(slots)
        key = (*key_fn(obj, s), muv, tuv)
        arrays = cached_arrays(cache, key, obj, s, with_edges, muv, tuv)
        if arrays is None or arrays.empty:
            continue
        items.append(make_item(obj, inst.matrix_world, arrays, key, scene, shading, slots, scene_default))
    return items


def cached_arrays(
    cache: dict,
    key: Any,
    obj: Any,
    s: Any,
    with_edges: bool,
    muv: str | None = None,
    texture_uv_map: str = "",
) -> Any:
    """An object's mesh arrays from the cache, read again when missing or lacking the edges asked for.
    ``muv``: the UV map of the muv attribute (default: the modulation UV map); ``texture_uv_map``: the
    map the materials' alpha images read.
    """
    arrays = cache.get(key)
    if arrays is None or (with_edges and arrays.edges is None and not arrays.empty):
        muv = s.modulation_uv_map if muv is None else muv
        arrays = mesh_batches.object_arrays(obj, s.uv_map, muv, with_edges, texture_uv_map)
        cache[key] = arrays
    return arrays


def world_bounds(items: Iterable[DrawItem]) -> tuple[np.ndarray, np.ndarray] | None:
    lo, hi = None, None
    for it in items:
        a, b = it.arrays.bounds()
        corners = np.array([[x, y, z, 1.0] for x in (a[0], b[0]) for y in (a[1], b[1]) for z in (a[2], b[2])])
        w = corners @ np.asarray(it.matrix).T
        w = w[:, :3]
        lo = w.min(axis=0) if lo is None else np.minimum(lo, w.min(axis=0))
        hi = w.max(axis=0) if hi is None else np.maximum(hi, w.max(axis=0))
    return None if lo is None else (lo, hi)


# --- camera and lights -----------------------------------------------------------------------------------


@dataclass
class View:
    view: Matrix
    proj: Matrix
    position: tuple[float, float, float]
    direction: tuple[float, float, float]
    perspective: bool

    @property
    def view_proj(self) -> Matrix:
        return self.proj @ self.view


def camera_view(depsgraph: Any, camera: Any, width: int, height: int) -> View:
    """Projection through ``calc_matrix_camera`` (sensor fit, shift, ortho scale, pixel aspect)."""
    r = depsgraph.scene.render
    cam = camera.evaluated_get(depsgraph)
    proj = cam.calc_matrix_camera(
        depsgraph, x=width, y=height, scale_x=r.pixel_aspect_x, scale_y=r.pixel_aspect_y
    )
    mw = cam.matrix_world
    view = mw.inverted()
    d = (mw.to_3x3() @ Vector((0.0, 0.0, -1.0))).normalized()
    persp = not (cam.type == "CAMERA" and cam.data.type == "ORTHO")
    return View(view, proj, tuple(mw.translation), tuple(d), persp)


def _look_at(eye: np.ndarray, target: np.ndarray) -> Matrix:
    f = target - eye
    f = f / max(np.linalg.norm(f), 1e-12)
    up = np.array([0.0, 0.0, 1.0]) if abs(f[2]) < 0.99 else np.array([0.0, 1.0, 0.0])
    s = np.cross(f, up)
    s /= np.linalg.norm(s)
    u = np.cross(s, f)
    m = np.identity(4)
    m[0, :3], m[1, :3], m[2, :3] = s, u, -f
    m[:3, 3] = -m[:3, :3] @ eye
    return Matrix(m.tolist())


def _ortho(half: float, near: float, far: float) -> Matrix:
    m = np.identity(4)
    m[0, 0] = m[1, 1] = 1.0 / half
    m[2, 2] = -2.0 / (far - near)
    m[2, 3] = -(far + near) / (far - near)
    return Matrix(m.tolist())


def _perspective(fov: float, near: float, far: float) -> Matrix:
    f = 1.0 / math.tan(fov / 2.0)
    m = np.zeros((4, 4))
    m[0, 0] = m[1, 1] = f
    m[2, 2] = (far + near) / (near - far)
    m[2, 3] = 2.0 * far * near / (near - far)
    m[3, 2] = -1.0
    return Matrix(m.tolist())


CUBE_AXES = ((1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0), (0, 0, 1), (0, 0, -1))  # lib_tone.glsl's order
SINGLE_VIEW_CONE = math.radians(150.0)  # wider spot cones get a cube map, like point lights


@dataclass
class ShadowView:
    view: Matrix  # world -> the light's view (rigid)
    proj: Matrix  # an _ortho or _perspective matrix
    size: int  # tile size in texels

    @property
    def view_proj(self) -> Matrix:
        return self.proj @ self.view

    @property
    def proj_params(self) -> tuple[float, float, float, float]:
        """depth_vert's shadow_proj: xy scale, depth row, 1 / far for a perspective view (0: ortho)."""
        p = self.proj
        perspective = abs(p[3][2]) > 0.5
        far = p[2][3] / (p[2][2] + 1.0) if perspective else 0.0  # from (far + near) / (near - far) etc.
        return (p[0][0], p[2][2], p[2][3], 1.0 / far if perspective else 0.0)


@dataclass
class LightShadow:
    """A light's shadow views (one, or six cube faces) and what the shader needs to compare depths."""

    views: list[ShadowView]
    texel: float  # world units (per unit of distance for perspective views)
    inv_range: float  # 1 / depth range of the stored linear depth


def _radial_views(
    eye: np.ndarray, dirs: Iterable[Any], fov: float, far: float, size: int
) -> list[ShadowView]:
    proj = _perspective(fov, max(far * 1e-3, 1e-4), far)
    return [ShadowView(_look_at(eye, eye + np.asarray(d, float)), proj, size) for d in dirs]


def shadow_views(
    light: scene_tone.SceneLight, bounds: tuple[np.ndarray, np.ndarray], size: int
) -> LightShadow | None:
    """Shadow views of a light over the scene's bounds: orthographic for a sun, perspective for a spot,
    a cube of six (each ``size // 2``) for point and area lights and spots wider than 150 degrees.
    """
    lo, hi = bounds
    center = (lo + hi) / 2.0
    radius = max(float(np.linalg.norm(hi - lo)) / 2.0, 1e-4)
    if light.type == "SUN":
        d = np.asarray(light.direction)
        eye = center - d * radius * 2.0
        near, far = radius * 0.5, radius * 3.5
        view = ShadowView(_look_at(eye, center), _ortho(radius, near, far), size)
        return LightShadow([view], 2.0 * radius / size, 1.0 / (far - near))
    eye = np.asarray(light.position, dtype=np.float64)
    corners = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])])
    far = float(np.linalg.norm(corners - eye, axis=1).max()) * 1.01 + 1e-3
    half_cone = math.acos(max(min(light.spot_cos, 1.0), -1.0))
    if light.type == "SPOT" and 2.0 * half_cone <= SINGLE_VIEW_CONE:
        fov = 2.0 * half_cone + 6.0 * 2.0 / size  # a few texels of margin for PCF
        views = _radial_views(eye, [light.direction], fov, far, size)
        return LightShadow(views, 2.0 * math.tan(fov / 2.0) / size, 1.0 / far)
    face = max(size // 2, 8)
    # Slightly wider than 90 degrees: the normal offset and PCF stay inside the face's tile.
    fov = 2.0 * math.atan(1.0 + 6.0 / face)
    views = _radial_views(eye, CUBE_AXES, fov, far, face)
    return LightShadow(views, 2.0 * math.tan(fov / 2.0) / face, 1.0 / far)


def _to_tile(rect: tuple[float, float, float, float]) -> Matrix:
    """Clip space -> atlas coordinates: xy into the tile ``rect`` (uv), z to [0, 1]."""
    x0, y0, x1, y1 = rect
    m = np.identity(4)
    m[0, 0], m[0, 3] = 0.5 * (x1 - x0), 0.5 * (x1 + x0)
    m[1, 1], m[1, 3] = 0.5 * (y1 - y0), 0.5 * (y1 + y0)
    m[2, 2] = m[2, 3] = 0.5
    return Matrix(m.tolist())


@dataclass
class ShadowAtlas:
    """Every shadow view of the frame as tiles of one texture: columns per light, cube faces 3 x 2."""

    views: list[ShadowView]
    pixel_rects: list[tuple[int, int, int, int]]  # x, y, w, h
    width: int
    height: int
    data: shaders.ShadowData


def plan_atlas(shadows: dict[int, LightShadow], n_lights: int, size: int) -> ShadowAtlas:
    """Lay out the views (light index -> LightShadow, in light order) in an atlas at most 3 x size wide;
    larger sets of maps are all scaled down by powers of two.
    """

    def block(ls: LightShadow) -> tuple[int, int]:
        t = ls.views[0].size
        return (3 * t, 2 * t) if len(ls.views) == 6 else (t, t)

    total = sum(block(ls)[0] for ls in shadows.values())
    scale = 1
    while total // scale > 3 * size and scale < 64:
        scale *= 2
    views: list[ShadowView] = []
    rects: list[tuple[int, int, int, int]] = []
    x = 0
    rows = np.tile(np.array([-1.0, 0.0, 0.0, 1.0], np.float32), (n_lights, 1))
    for i, ls in shadows.items():
        rows[i] = (len(views), len(ls.views), ls.texel * scale, ls.inv_range)
        for k, v in enumerate(ls.views):
            t = max(v.size // scale, 4)
            col, row = (k % 3, k // 3) if len(ls.views) == 6 else (0, 0)
            views.append(v)
            rects.append((x + col * t, row * t, t, t))
        x += block(ls)[0] // scale
    width = max(x, 1)
    height = max((r[1] + r[3] for r in rects), default=1)
    uv_rects = np.array([(px, py, px + w, py + h) for px, py, w, h in rects], float)
    uv_rects /= (width, height, width, height)
    mats = [np.asarray(_to_tile(tuple(r)) @ v.view_proj) for v, r in zip(views, uv_rects, strict=True)]
    data = shaders.ShadowData(rows, np.array(mats), uv_rects, (1.0 / width, 1.0 / height))
    return ShadowAtlas(views, rects, width, height, data)


# --- drawing ----------------------------------------------------------------------------------------------


class Drawer:
    """Draws items with GPU resources cached on data: batches per mesh key, textures per TAM content.

    ``between_frames`` (render_image's drawer, kept for the next frame): batches are keyed by the mesh
    arrays' content, so a mesh that did not change from one frame to the next is not uploaded again, and
    the shadow map is drawn into a target kept for the next frame.
    """

    def __init__(self, between_frames: bool = False) -> None:
        self.batches: dict[Any, tuple[Any, Any]] = {}  # key -> (arrays, batch)
        self.keep_targets = between_frames
        self.shadow_drawn: tuple[Any, Any] | None = None  # (shadow_key, colour target) of the kept atlas

    def batch_key(self, item: DrawItem) -> Any:
        return item.arrays.digest() if self.keep_targets else item.key

    def batch(self, item: DrawItem) -> Any:
        key = self.batch_key(item)
        hit = self.batches.get(key)
        if hit is not None and (self.keep_targets or hit[0] is item.arrays):
            return hit[1]
        b = mesh_batches.make_batch(item.arrays)
        self.batches[key] = (item.arrays, b)
        return b

    def prune(self, keys: set) -> None:
        for k in list(self.batches):
            if k not in keys:
                del self.batches[k]

    @staticmethod
    def shadow_key(items: list[DrawItem], atlas: ShadowAtlas) -> tuple | None:
        """Everything the shadow atlas's texels depend on: the tiles (light views, projections, sizes,
        places) and per caster its mesh content, world matrix and its slots' shadow settings, in drawing
        order.  None when a caster's shadow reads an alpha image (its pixels are not in the key).
        """
        casters = []
        for it in items:
            slots = []
            for sf in it.slot_surfaces:
                if sf.shadow and sf.shadow_alpha.src is not None:
                    return None
                slots.append((sf.shadow, sf.cull_shadow, surfaces.SlotSurface.alpha_map(sf.shadow_alpha)))
            ranges = tuple(map(tuple, it.arrays.slot_ranges().tolist()))
            casters.append((it.arrays.digest(), np.asarray(it.matrix).tobytes(), tuple(slots), ranges))
        views = tuple(
            (np.asarray(v.view).tobytes(), np.asarray(v.proj).tobytes(), v.size) for v in atlas.views
        )
        return (atlas.width, atlas.height, views, tuple(atlas.pixel_rects), tuple(casters))

    def draw_shadow_map(self, items: list[DrawItem], atlas: ShadowAtlas) -> tuple[Any, Any]:
        """Draw every view's tile; returns (linear depth texture, its depth buffer).  The drawer that
        keeps targets between frames draws only when ``shadow_key`` changed (a still light and still
        casters: a camera move, a change of material colour, a frame of other objects' animation).
        """
        import gpu

        color, depth = shadow_targets(atlas.width, atlas.height, self.keep_targets)
        key = self.shadow_key(items, atlas) if self.keep_targets else None
        if key is not None and self.shadow_drawn is not None and self.shadow_drawn == (key, color):
            return color, depth
        self.shadow_drawn = None
        white = gpu_textures.white_texture()
        fb = gpu.types.GPUFrameBuffer(depth_slot=depth, color_slots=color)
        viewport = gpu.state.viewport_get()
        with fb.bind():
            fb.clear(color=(1.0, 1.0, 1.0, 1.0), depth=1.0)
            gpu.state.depth_test_set("LESS_EQUAL")
            gpu.state.depth_mask_set(True)
            for view, rect in zip(atlas.views, atlas.pixel_rects, strict=True):
                gpu.state.viewport_set(*rect)
                for it in items:
                    self._draw_slots(it, None, white, shadow=view)
            gpu.state.face_culling_set("NONE")
            gpu.state.front_facing_set(False)
            gpu.state.depth_test_set("NONE")
            gpu.state.depth_mask_set(False)
        gpu.state.viewport_set(*viewport)
        if key is not None:
            self.shadow_drawn = (key, color)
        return color, depth

    def _draw_slots(
        self,
        it: DrawItem,
        sh: Any,
        white: Any,
        shadow: ShadowView | None = None,
        alpha_images: bool = False,
        opaque: bool = False,
        depth_only: bool = False,
    ) -> None:
        """Draw an item's material slots with their culling and alpha: the camera's with the bound hatch
        shader ``sh`` (``alpha_images``: its variant that reads alpha images; ``depth_only``: ``sh`` is the
        depth prepass's), or with ``shadow`` (a light's view) the shadow pass's, with the depth shader
        variant each slot's alpha needs.
        """
        import gpu

        batch = self.batch(it)
        if batch is None:
            return
        gpu.state.front_facing_set(it.matrix.to_3x3().determinant() < 0.0)
        for sf, first, count in it.draw_ranges():
            if not (sf.shadow if shadow is not None else sf.draw):
                continue
            alpha = sf.alpha if shadow is None else sf.shadow_alpha
            if shadow is not None:
                opaque = alpha.cuts_nothing
                sh = shaders.get_depth_shader(alpha_image=alpha.src is not None, opaque=opaque)
                sh.bind()
                sh.uniform_float("shadow_proj", shadow.proj_params)
                sh.uniform_float("light_model_view", shadow.view @ it.matrix)
            gpu.state.face_culling_set("BACK" if (sf.cull if shadow is None else sf.cull_shadow) else "NONE")
            if not opaque:
                sh.uniform_float("alpha_map", surfaces.SlotSurface.alpha_map(alpha))
            if alpha.src is not None or (shadow is None and alpha_images and not opaque):
                sh.uniform_sampler("alpha_image", _image_texture(alpha.src.image) if alpha.src else white)
            if shadow is None and not depth_only:
                sh.uniform_float("holdout", 1.0 if sf.holdout else 0.0)
            batch.draw_range(sh, elem_start=first, elem_count=count)

    def draw_items(self, items: list[DrawItem], ubo: Any, shadow_tex: Any, curve: Any = None) -> None:
        """Draw into the bound framebuffer (depth test on).  ``curve``: the scene's display curve
        (core.display_curve.DisplayCurve; None: the 'Standard' view).

        A depth prepass of the surfaces that cut nothing comes first: the hatch pass then shades only the
        fragments that end up in front, where it shaded every surface drawn before the one in front of it
        (a third of the demo's hatch pass).  The pixels are the same: with LESS_EQUAL each pixel keeps the
        last-drawn of its nearest fragments either way, and the prepass's depths are the hatch pass's own
        (lib_position.glsl).
        """
        import gpu

        white = gpu_textures.white_texture()
        curve_tex = gpu_textures.display_curve_texture(curve or cached_standard_curve())
        draws = [(it, *self._object_data(it, white)) for it in items if it.drawn]
        gpu.state.depth_test_set("LESS_EQUAL")
        gpu.state.depth_mask_set(True)
        prepass = shaders.get_prepass_shader()
        gpu.state.color_mask_set(False, False, False, False)
        try:
            prepass.bind()
            prepass.uniform_block("scene", ubo)
            for it, obj_ubo, _tex, _mod, _alpha_images, opaque in draws:
                if opaque:
                    prepass.uniform_block("obj", obj_ubo)
                    self._draw_slots(it, prepass, white, opaque=True, depth_only=True)
        finally:
            gpu.state.color_mask_set(True, True, True, True)
        for it, obj_ubo, tex, mod, alpha_images, opaque in draws:
            sh = shaders.get_hatch_shader(
                it.scheme,
                len(tex.sizes),
                alpha_image=alpha_images,
                modulation=it.modulation_strength > 0.0,
                opaque=opaque,
            )
            sh.bind()
            sh.uniform_block("scene", ubo)
            tex.bind(sh)
            sh.uniform_sampler("shadow_map", shadow_tex if shadow_tex is not None else white)
            sh.uniform_sampler("display_curve", curve_tex)
            sh.uniform_sampler("modulation_image", mod)
            sh.uniform_block("obj", obj_ubo)
            self._draw_slots(it, sh, white, alpha_images=alpha_images, opaque=opaque)
        gpu.state.face_culling_set("NONE")
        gpu.state.front_facing_set(False)
        gpu.state.depth_test_set("NONE")
        gpu.state.depth_mask_set(False)

    def _object_data(self, it: DrawItem, white: Any) -> tuple[Any, Any, Any, bool, bool]:
        """(ObjectData uniform buffer, TAM textures, modulation or albedo texture, whether a drawn slot
        reads an alpha image, whether the drawn slots cut nothing) of an item.
        """
        import gpu

        tex = gpu_textures.get_textures(it.tam, it.scheme, it.layout, it.threshold_seed)
        alpha_images = any(sf.alpha.src is not None for sf in it.slot_surfaces if sf.draw)
        # Without a discard in the shader llvmpipe tests and writes depth before shading (about 5 % of
        # the demo's frame, measured with the caches cleared).
        opaque = all(sf.alpha.cuts_nothing for sf in it.slot_surfaces if sf.draw)
        shading = it.shading
        texture = shading.texture if shading is not None else scene_shading.NO_TEXTURE
        albedo_kind = "checker" if texture.checker != 0.0 else ""
        mod = white
        modulation = None
        if it.modulation_strength > 0.0:
            modulation = modulation_texture(it.modulation_image)
            mod = modulation.texture if modulation is not None else white
        elif texture.image is not None:
            albedo = _image_texture(texture.image)  # unloadable: its slots keep their tint
            if albedo is not None:
                mod, albedo_kind = albedo, "image"
        coords = albedo_coords(texture.coords, it.arrays) if albedo_kind else None
        options = (
            1.0 if it.per_pixel else 0.0,
            0.0 if it.arrays.has_uv else 1.0,
            it.lod_bias + math.log2(self.scale),
            1.0 if tex.is_color else 0.0,
        )
        data = shaders.pack_object_data(
            it.matrix,
            it.uv_xform,
            it.tone_params,
            options,
            (
                (it.modulation_strength, *modulation.size, modulation.last_level)
                if modulation is not None
                else (0.0, 1.0, 1.0, 0.0)
            ),
            tex.sizes,
            tex.six_tones,
            slot_albedo=shading.slot_albedo if shading is not None else None,
            slot_add=shading.slot_add if shading is not None else None,
            slot_emission=shading.slot_emission if shading is not None else None,
            albedo=albedo_kind,
            albedo_coords=coords,
            checker_scale=texture.checker if albedo_kind else 0.0,
            tile_vary=it.tile_vary,
            edge_tones=tex.edge_tones,
            octaves=self.octaves,
        )
        obj_ubo = gpu.types.GPUUniformBuf(gpu.types.Buffer("FLOAT", data.size, data))
        return obj_ubo, tex, mod, alpha_images, opaque

    # Pixels drawn per output pixel of stroke or line width: supersampling (at N x N the resolution a
    # pixel covers 1/N the texels, and one level coarser per doubling keeps strokes their size in the
    # output) times the stroke size factor.  Its log2 is added to every object's level bias.
    scale = 1.0

    # Octaves of the TAM beyond its levels' range (hatch_frag.glsl), off with World stroke size.
    octaves = True

    def size_for(self, settings: Any, height: float, supersample: int = 1) -> None:
        """Strokes and lines for an image ``height`` output pixels tall, drawn at ``supersample`` x."""
        self.scale = supersample * stroke_size_factor(settings, height)
        self.octaves = getattr(settings, "stroke_size", "RELATIVE") != "WORLD"

    def draw_lines(
        self,
        items: list[DrawItem],
        view: View,
        settings: Any,
        width: int,
        height: int,
        linear_output: bool = False,
        curve: Any = None,
    ) -> int:
        """Silhouette, boundary and crease lines over the drawn surfaces (depth tested); returns the count.

        Segments are pulled 0.2 % of the way toward the eye so they win the depth test against the
        surface they lie on, and lose it against surfaces in front.
        """
        import gpu
        from gpu_extras.batch import batch_for_shader

        if not settings.use_lines or not (settings.use_silhouettes or settings.use_creases):
            return 0
        eye = np.asarray(view.position, dtype=np.float64)
        view_dir = np.asarray(view.direction, dtype=np.float64)
        chunks = []
        for it in items:
            if it.arrays.edges is None or not it.drawn:
                continue
            seg = it.arrays.edges.select(
                np.asarray(it.matrix),
                eye,
                view_dir,
                view.perspective,
                settings.use_silhouettes,
                settings.use_creases,
                settings.crease_angle,
            )
            if len(seg):
                chunks.append(seg)
        if not chunks:
            return 0
        seg = np.concatenate(chunks).reshape(-1, 3)
        if view.perspective:
            seg += (eye[None, :] - seg) * 0.002
        else:
            bounds = world_bounds(items)
            size = float(np.linalg.norm(bounds[1] - bounds[0])) if bounds else 1.0
            seg -= view_dir[None, :] * 0.002 * size
        color = np.array([*settings.line_color, 1.0], dtype=np.float32)
        if linear_output:
            color = display_to_linear(color[None], curve=curve)[0]
        shader = gpu.shader.from_builtin("POLYLINE_UNIFORM_COLOR")
        batch = batch_for_shader(shader, "LINES", {"pos": seg.astype(np.float32)})
        gpu.state.depth_test_set("LESS_EQUAL")
        gpu.state.depth_mask_set(False)
        gpu.state.blend_set("ALPHA")
        with gpu.matrix.push_pop(), gpu.matrix.push_pop_projection():
            gpu.matrix.load_matrix(view.view)
            gpu.matrix.load_projection_matrix(view.proj)
            shader.uniform_float("viewportSize", (float(width), float(height)))
            shader.uniform_float("lineWidth", float(settings.line_width) * self.scale)
            shader.uniform_float("color", tuple(float(c) for c in color))
            batch.draw(shader)
        gpu.state.blend_set("NONE")
        gpu.state.depth_test_set("NONE")
        return len(seg) // 2


def _image_texture(image: Any) -> Any | None:
    """The GPU texture of a bpy Image; None when it cannot be loaded (drawn as if it were absent)."""
    import gpu

    try:
        return gpu.texture.from_image(image)
    except Exception:  # missing file, unsupported format
        return None


@dataclass
class FrameLights:
    """The scene's lights for a frame and their shadow atlas (drawn by ``prepare_lights``)."""

    lights: list[scene_tone.SceneLight]
    atlas: ShadowAtlas | None = None
    shadow: Any = None  # (R32F linear depth texture, depth buffer)
    mode: str = "SIMPLE"  # tone model: SCENE or SIMPLE
    world: Any = None  # scene_shading.WorldLight (scene model)
    curve: Any = None  # the scene's display curve (core.display_curve.DisplayCurve)
    notes: list[str] = field(default_factory=list)  # what was approximated, for the log

    @property
    def shadow_texture(self) -> Any:
        return self.shadow[0] if self.shadow is not None else None

    @property
    def shown_curve(self) -> Any:
        """The display curve the frame is shown through: the scene's, else the 'Standard' view's."""
        return self.curve if self.curve is not None else cached_standard_curve()

    def free(self) -> None:
        self.shadow = None  # GPU textures are freed with their last reference


# Render targets kept between frames: on llvmpipe allocating and zero-filling a new shadow atlas or
# frame buffer every frame cost about as much as drawing the whole frame.
_KEPT: dict[str, Any] = {}


def kept_offscreen(purpose: str, width: int, height: int, fmt: str) -> Any:
    """The GPUOffScreen kept for ``purpose``, replaced when the size or format changes."""
    import gpu

    off = _KEPT.get(purpose)
    if off is not None and (off.width, off.height, off.texture_color.format) == (width, height, fmt):
        return off
    if off is not None:
        off.free()
    off = _KEPT[purpose] = gpu.types.GPUOffScreen(width, height, format=fmt)
    return off


def shadow_targets(width: int, height: int, keep: bool) -> tuple[Any, Any]:
    """(R32F linear depth texture, depth buffer) of a shadow atlas; the pair is kept when ``keep``.

    Only textures are kept: a framebuffer belongs to one GPU context, so each frame makes its own.
    """
    import gpu

    hit = _KEPT.get("shadow")
    if keep and hit is not None and (hit[0].width, hit[0].height) == (width, height):
        return hit
    pair = (
        gpu.types.GPUTexture((width, height), format="R32F"),
        gpu.types.GPUTexture((width, height), format="DEPTH_COMPONENT32F"),
    )
    if keep:
        _KEPT["shadow"] = pair
    return pair


def lights_inside(lights: list[scene_tone.SceneLight], items: list[DrawItem]) -> list[str]:
    """Notes on point-like lights inside a mesh's bounding box: they light only the faces that face them
    (EEVEE would also shadow them by the rest of the mesh).
    """
    points = [li for li in lights if li.type != "SUN"]
    if not points:
        return []
    boxes = [b for b in (world_bounds([it]) for it in items) if b is not None]
    notes = []
    for li in points:
        p = np.asarray(li.position)
        if any(np.all(p > lo) and np.all(p < hi) for lo, hi in boxes):
            notes.append(f"light '{li.name}' is inside a mesh's bounds: it lights the faces that face it")
    return notes


def camera_screen(depsgraph: Any) -> tuple[View, int, int] | None:
    """(view, width, height) of the scene camera at the output size (supersampled); None: no camera."""
    scene = depsgraph.scene
    if scene.camera is None:
        return None
    ss = int(depsgraph.scene_eval.tam_hatching.supersample)
    width, height = output_size(scene)
    return camera_view(depsgraph, scene.camera, width * ss, height * ss), width * ss, height * ss


def sun_shadow_size(size: int, bounds: tuple[np.ndarray, np.ndarray], screen: tuple[View, int, int]) -> int:
    """The tile size of a sun's shadow map for a frame: the scene's Shadow Map Size, or less where a
    texel would still be no larger than a pixel on the nearest receiver: the next power of two above
    that.  ``screen``: the camera's view and the frame's size in pixels.

    A sun's map covers the scene's bounding sphere whatever the camera sees, so a distant camera gets
    texels a fraction of a pixel: on the demo (640x480) a 2048 map has 2.4 to 3.5 texels per pixel on the
    nearest surface; the 1024 one it gets changes 0.03-0.14 % of the pixels (six-tone, lit per vertex,
    0.2-0.4 %), on the edges of cast shadows (3 x 3 PCF of larger texels).
    """
    view, width, height = screen
    lo, hi = bounds
    corners = np.array(
        [[x, y, z, 1.0] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])]
    )
    proj = np.asarray(view.proj)
    scale = max(abs(proj[0, 0]) * width, abs(proj[1, 1]) * height) / 2.0  # pixels per unit at depth 1
    if view.perspective:
        depth = float(-(corners @ np.asarray(view.view).T)[:, 2].max())  # nearest point of the bounds
        if depth <= 1e-6 * max(float(np.linalg.norm(hi - lo)), 1e-6):
            return size  # the camera is among the receivers
        pixel = depth / scale
    else:
        pixel = 1.0 / scale
    texels = max(float(np.linalg.norm(hi - lo)), 1e-4) / pixel  # shadow_views: the map spans the diameter
    return int(min(size, max(2 ** math.ceil(math.log2(max(texels, 1.0))), 64)))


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
    world = scene_shading.world_light(scene.world) if mode == "SCENE" else None
    if world is not None and world.note:
        notes.append(world.note)
    if curve is None:
        curve = color_management.curve_for(depsgraph.scene)
    note = color_management.note_for(depsgraph.scene)
    if note:
        notes.append(note)
    for it in items:
        if it.shading is not None and it.shading.notes:
            notes.extend(n for n in it.shading.notes if n not in notes)
    out = FrameLights(lights, mode=mode, world=world, curve=curve, notes=notes)
    casters = [it for it in items if any(sf.shadow for sf in it.slot_surfaces)]
    bounds = world_bounds(items)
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
    )
    return gpu.types.GPUUniformBuf(gpu.types.Buffer("FLOAT", data.size, data))


@lru_cache(maxsize=1)
def cached_standard_curve() -> Any:
    return standard_curve()


STROKE_SIZE_HEIGHT = 480  # pixels: the image height Relative stroke size keeps strokes as drawn at


def stroke_size_factor(settings: Any, height: float) -> float:
    """How many times their own width (strokes: a level's texels; lines: the line width) strokes and lines
    are drawn in an image ``height`` pixels tall: with Relative stroke size height / 480, as Freestyle
    scales its Relative line thickness, so that a larger image is the same drawing, sharper; never less
    than 1 (a stroke narrower than a pixel is grey, not a line).  Absolute and World: 1.
    """
    if getattr(settings, "stroke_size", "RELATIVE") != "RELATIVE":
        return 1.0
    return max(height / STROKE_SIZE_HEIGHT, 1.0)


def output_size(scene: Any) -> tuple[int, int]:
    r = scene.render
    return max(int(r.resolution_x * r.resolution_percentage / 100), 1), max(
        int(r.resolution_y * r.resolution_percentage / 100), 1
    )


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
    items = collect_items(depsgraph, _RENDER_ARRAYS, key_fn=lambda obj, s: geometry_mesh_key(obj, s, hashed))
    drawn = {it.key for it in items if it.key[0] == "geometry"}
    for key in [k for k in _RENDER_ARRAYS if k not in drawn]:
        del _RENDER_ARRAYS[key]
    drawer = _RENDER_DRAWER
    drawer.size_for(s, height, ss)
    frame = prepare_lights(depsgraph, items, drawer, screen=(view, w, h))
    ubo = make_scene_ubo(s, view, frame)
    transparent = scene.render.film_transparent
    paper = tuple(s.paper_color)
    clear = (0.0, 0.0, 0.0, 0.0) if transparent else (*paper, 1.0)

    off = kept_offscreen("frame", w, h, "RGBA16F")
    try:
        with off.bind():
            fb = gpu.state.active_framebuffer_get()
            fb.clear(color=clear, depth=1.0)
            drawer.draw_items(items, ubo, frame.shadow_texture, frame.curve)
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
