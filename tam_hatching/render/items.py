"""What a frame draws: a DrawItem per surface instance of the evaluated depsgraph, with its mesh arrays
(cached under mesh keys), its TAM and scheme, its settings and its materials' albedo.
"""

from __future__ import annotations

import math
import zlib
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from functools import cache as cache_call
from functools import lru_cache
from typing import Any

import numpy as np
from mathutils import Matrix

from ..core import pack
from ..core.tam import Tam
from . import lapped_on_render, mesh_batches, scene_shading, shaders, surfaces
from .default_tams import resolve_tam, scene_default_tam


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
    name: str = ""  # the object's name_full (light linking)
    light_mask: int = shaders.ALL_LIGHTS  # the lights that reach it (scene_tone.light_mask)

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


@lru_cache(maxsize=1 << 16)  # a generator per object and frame cost a tenth of a frame of 2,000 cubes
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
    slot_lamp_share: np.ndarray | None = None  # (k,) share of the lamps' light shown, None: all
    texture: scene_shading.Texture = scene_shading.NO_TEXTURE
    notes: list[str] | None = None
    own: bool = False  # a note names the object: not shared with others of its materials (shared_shading)


def object_shading(obj: Any, s: Any, override: Any = None) -> ObjectShading:
    """Albedo of an evaluated object from its materials ("Tone from Material"), or the 0.8 grey.
    ``override``: the view layer's Material Override, read in place of every slot's material.
    """
    grey = ObjectShading(np.array([[*scene_shading.DEFAULT_ALBEDO, 0.0]]), np.zeros((1, 3)))
    if not getattr(s, "use_material_tone", True):
        return grey
    mats = surfaces.slot_materials(obj, override)[: shaders.MAX_SLOTS]
    if not mats:
        return grey
    albedo = np.zeros((len(mats), 4))
    add = np.zeros((len(mats), 3))
    emission = np.zeros((len(mats), 3))
    lamp = np.ones(len(mats))
    out = ObjectShading(albedo, add, slot_emission=emission, slot_lamp_share=lamp, notes=[])
    # The modulation image takes the one sampler: an image then gives its slots their tint alone.
    override = s.modulation_image is not None
    for i, mat in enumerate(mats):
        a = scene_shading.material_albedo(mat)
        if a.note:
            out.notes.append(a.note)
        albedo[i, :3], add[i], emission[i], lamp[i] = a.color, a.add, a.emission, a.lamp_share
        if not a.texture or (override and a.texture.image is not None):
            continue
        if not out.texture:
            out.texture = a.texture
        if a.texture == out.texture:
            albedo[i, 3] = 1.0
        else:
            # One texture per object: the others' slots take their tint alone.
            out.notes.append(f"object '{obj.name}': only one base-colour texture is looked up per object")
            out.own = True
    return out


def shared_shading(
    memo: dict, obj: Any, s: Any, override: Any = None, mats: list[Any] | None = None
) -> ObjectShading:
    """``object_shading``, one for all the objects of a frame with the same slot materials and the same
    settings it reads (``memo``: the frame's, by those): linked duplicates read their materials once, and
    the drawer keys their ObjectData by the one shading's arrays (``drawer._HashMemo``).  Not to be changed
    in place.  ``mats``: ``surfaces.slot_materials(obj, override)`` where the caller has it.
    """
    mats = (surfaces.slot_materials(obj, override) if mats is None else mats)[: shaders.MAX_SLOTS]
    key = (
        bool(getattr(s, "use_material_tone", True)),
        s.modulation_image is not None,
        tuple(m.as_pointer() if m is not None else 0 for m in mats),
    )
    hit = memo.get(key)
    if hit is None:
        hit = object_shading(obj, s, override)
        if not hit.own:
            memo[key] = hit
    return hit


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
    settings: Any = None,
) -> DrawItem:
    """``settings``: the object's TAM Hatching settings where the caller has read them."""
    s = _settings(obj) if settings is None else settings
    tam = resolve_tam(obj, scene, default_tam)
    scheme, layout = _scheme_for(tam, s.scheme, s.volume_layout)
    c, n = math.cos(s.stroke_rotation), math.sin(s.stroke_rotation)
    k = s.stroke_scale
    base = getattr(obj, "original", obj)
    modulation = s.modulation_image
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
        modulation_image=modulation,
        modulation_strength=s.modulation_strength if modulation is not None else 0.0,
        # Lapped patches break the repetition themselves (each at its own offset): no tile patches within.
        tile_vary=tile_vary(base.name, s.tile_variation and arrays.lapped is None, s.tile_seed),
        shading=shading if shading is not None else object_shading(obj, s),
        slot_surfaces=slots,
        name=base.name_full,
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
    # In Edit Mode the mesh reads as empty (mesh_batches.in_edit_mode): the pointer key, kept one frame.
    data = obj.data if obj.type == "MESH" and not mesh_batches.in_edit_mode(obj) else None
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
    depsgraph: Any,
    cache: dict | None = None,
    key_fn: Any = None,
    visible: Any = None,
    lapped_notes: list[str] | None = None,
) -> list[DrawItem]:
    """Every surface instance of the evaluated depsgraph (those only casting a shadow too: see
    ``DrawItem.drawn``; objects with no surface at all, such as a fog box, are left out).

    ``cache`` maps mesh keys (``key_fn(obj, settings)``, default ``mesh_key``: valid within one frame) to
    arrays; the viewport passes a persistent cache with name-based keys and drops entries on updates.
    ``visible(original_object)`` filters objects that are not instances (the viewport's eye toggles).
    ``lapped_notes``: a list for notes (final renders and the viewports pass one); given, meshes without a
    UV map or lapped patches get lapped patches made on render (lapped_on_render.py).
    """
    cache = {} if cache is None else cache
    key_fn = key_fn or mesh_key
    scene = depsgraph.scene_eval
    with_edges = bool(scene.tam_hatching.use_lines)
    override = surfaces.view_layer_override(depsgraph)
    materials = surfaces.SurfaceCache(override)
    scene_default = cache_call(lambda: scene_default_tam(scene))  # looked up once a frame, when needed
    viewport = depsgraph.mode == "VIEWPORT"
    shadings: dict[tuple, ObjectShading] = {}  # by materials and settings: valid within this call
    items = []
    for inst in depsgraph.object_instances:
        obj = inst.object
        if obj.type not in mesh_batches.MESHABLE or not inst.show_self:
            continue
        if visible is not None and not inst.is_instance and not visible(obj.original):
            continue
        mats = surfaces.slot_materials(obj, override)
        slots = materials.object_slots(obj, mats)
        if not any(sf.draw or sf.shadow for sf in slots):
            continue
        s = _settings(obj)
        shading = shared_shading(shadings, obj, s, override, mats)
        muv = muv_map(s, shading)
        tuv = surfaces.texture_uv_map(slots)
        key = (*key_fn(obj, s), muv, tuv)
        arrays = cached_arrays(cache, key, obj, s, with_edges, muv, tuv)
        if arrays is None or arrays.empty:
            continue
        if lapped_notes is not None:
            arrays = lapped_on_render.with_patches(obj, scene, s, arrays, lapped_notes, viewport)
        items.append(make_item(obj, inst.matrix_world, arrays, key, scene, shading, slots, scene_default, s))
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
    items = list(items)
    if not items:
        return None
    boxes = np.array([it.arrays.bounds() for it in items])  # (n, 2, 3): lo, hi
    # The 8 corners of each box, (n, 8, 4), in the order x, then y, then z.
    pick = np.array([[x, y, z] for x in (0, 1) for y in (0, 1) for z in (0, 1)])
    corners = np.ones((len(items), 8, 4))
    corners[..., :3] = boxes[:, pick, np.arange(3)]
    mats = np.array([np.asarray(it.matrix) for it in items])
    w = (corners @ mats.transpose(0, 2, 1))[..., :3]
    return w.min(axis=(0, 1)), w.max(axis=(0, 1))
