"""TAMs as data-blocks in the .blend: the carrier, its preview, import/export, and the built-in TAMs.

Carrier: a shader node group (``bpy.data.node_groups``, type ``ShaderNodeTree``) whose ID property
``tam_hatching_tam`` holds ``tamfile.to_bytes(tam)``. Node groups, unlike Text data-blocks, can be assets:
they can be marked, carry a preview, show in the Asset Browser and be appended or linked from a library.
Bytes ID properties are saved in the .blend as they are, so a TAM survives save and reload, undo and
append bit-exactly. Beside the bytes sit their hash (the decode cache's key, so a lookup never copies
megabytes out of Blender) and a small summary for the interface. The group itself holds only a frame
node naming what it is, so using it in a material by mistake does nothing.

Built-in TAMs are generated on first use and cached as .tam files in the extension's user folder
(``bpy.utils.extension_path_user``), never in the extension's own folder; from a checkout, which has no
extension user folder, in Blender's user data folder instead (``TAM_HATCHING_CACHE`` overrides both).
"""

from __future__ import annotations

import hashlib
import json
import os
import tempfile
from collections.abc import Iterable
from pathlib import Path
from typing import Any

import bpy
import numpy as np

from ..core import tamfile
from ..core.tam import Tam
from ..core.tones import PREVIEW_SIZE, ramp_image
from ..preferences import ADDON_PACKAGE

TAM_KEY = "tam_hatching_tam"  # bytes: the .tam file
HASH_KEY = "tam_hatching_hash"  # str: blake2b of the bytes
INFO_KEY = "tam_hatching_info"  # dict: summary for the interface
ACTIVE_KEY = "tam_hatching_active_tam"  # on a Scene: the TAM made last (ID pointer)
DEFAULT_KEY = "tam_hatching_default"  # str on a carrier saved as a scene default (render/pipeline.py)
NODE_TREE_TYPE = "ShaderNodeTree"
ICON_SIZE = 32
ASSET_TAG = "TAM"
CACHE_ENV = "TAM_HATCHING_CACHE"


# --- carrier --------------------------------------------------------------------------------------------


def is_tam(idblock: Any) -> bool:
    """True for a node group that carries a TAM."""
    try:
        return idblock is not None and idblock.bl_rna.identifier.endswith("NodeTree") and TAM_KEY in idblock
    except (ReferenceError, TypeError, AttributeError):
        return False


def poll_tam(_self: Any, idblock: Any) -> bool:
    """PointerProperty poll: only TAM node groups may be picked."""
    return is_tam(idblock)


def all_tams() -> list[Any]:
    return [ng for ng in bpy.data.node_groups if is_tam(ng)]


def _digest(data: bytes) -> str:
    return hashlib.blake2b(data, digest_size=16).hexdigest()


def summary(tam: Tam) -> dict[str, Any]:
    achieved = tam.achieved
    reached = tam.reached
    return {
        "style": tam.style,
        "tones": len(tam.tones),
        "sizes": [int(s) for s in tam.sizes],
        "color": bool(tam.is_color),
        "strokes": tam.stroke_count,
        "darkest": float(achieved[0].max()),
        "reached": float(reached.mean()),
    }


def write_tam(ng: bpy.types.NodeTree, tam: Tam, data: bytes | None = None) -> Any:
    """Put a TAM into a carrier node group (its bytes, hash, summary, label and preview)."""
    data = tamfile.to_bytes(tam) if data is None else data
    ng[TAM_KEY] = data
    ng[HASH_KEY] = _digest(data)
    info = {**summary(tam), "file_bytes": len(data)}
    ng[INFO_KEY] = info
    ng.use_fake_user = True  # an unassigned TAM must survive saving
    text = (
        f"Tonal art map: {info['style']}, {info['tones']} tones, levels "
        f"{'/'.join(map(str, info['sizes']))}, {'colour' if info['color'] else 'grey'}"
    )
    if hasattr(ng, "description"):
        ng.description = text
    frame = ng.nodes.get("TAM") or ng.nodes.new("NodeFrame")
    frame.name = "TAM"
    frame.label = text
    _DECODED[ng[HASH_KEY]] = tam
    set_preview(ng, tam)
    return ng


def new_tam(tam: Tam, name: str, data: bytes | None = None) -> Any:
    """A new carrier node group (Blender makes the name unique) holding `tam` (whose bytes `data` are, if
    given: encoding a big TAM takes a while, so a worker thread can do it).
    """
    ng = bpy.data.node_groups.new(name or "TAM", NODE_TREE_TYPE)
    return write_tam(ng, tam, data or None)


def store_tam(tam: Tam, name: str) -> Any:
    """The TAM node group `name`, its data replaced by `tam` (created when there is none); return it."""
    ng = bpy.data.node_groups.get(name)
    if ng is None or ng.library is not None or not is_tam(ng):
        return new_tam(tam, name)
    return write_tam(ng, tam)


def tam_bytes(ng: bpy.types.NodeTree) -> bytes | None:
    data = ng.get(TAM_KEY) if is_tam(ng) else None
    return bytes(data) if isinstance(data, bytes | bytearray) else None


_DECODED: dict[str, Tam] = {}


def tam_from_block(ng: bpy.types.NodeTree) -> Tam | None:
    """Decode a carrier's TAM; cached per process by content hash (a damaged one raises ValueError)."""
    if not is_tam(ng):
        return None
    key = ng.get(HASH_KEY)
    tam = _DECODED.get(key) if isinstance(key, str) else None
    if tam is not None:
        return tam
    data = tam_bytes(ng)
    if data is None:
        return None
    key = _digest(data)
    tam = _DECODED.get(key)
    if tam is None:
        tam = tamfile.from_bytes(data, source=f"TAM data-block {ng.name_full!r}")
        if len(_DECODED) > 32:
            _DECODED.clear()
        _DECODED[key] = tam
    return tam


def tam_block_for_object(obj: bpy.types.Object) -> Any:
    """The carrier of the TAM an object is drawn with, or None (then the scene's default applies)."""
    settings: Any = getattr(obj, "tam_hatching", None)
    if settings is None:
        return None
    ng = settings.tam
    if ng is None and getattr(settings, "tam_name", None):
        ng = bpy.data.node_groups.get(settings.tam_name)
    return ng if is_tam(ng) else None


def get_tam_for_object(obj: bpy.types.Object) -> Tam | None:
    """The TAM an object is drawn with, or None (then the scene's default style applies)."""
    return tam_from_block(tam_block_for_object(obj))


def default_carrier(key: str) -> Any:
    """The carrier saved as the scene default named `key` (render/pipeline.py default_key), or None."""
    for ng in bpy.data.node_groups:
        if ng.get(DEFAULT_KEY) == key and is_tam(ng):
            return ng
    return None


def info(ng: bpy.types.NodeTree) -> dict[str, Any]:
    """The stored summary of a carrier (cheap: no decode)."""
    value = ng.get(INFO_KEY) if is_tam(ng) else None
    return value.to_dict() if hasattr(value, "to_dict") else dict(value or {})


# --- the active TAM ---------------------------------------------------------------------------------------


def active_tam(context: bpy.types.Context) -> Any:
    """The TAM the interface works on: the active object's, else the one the scene made last."""
    obj = getattr(context, "object", None)
    settings = getattr(obj, "tam_hatching", None)
    if settings is not None and is_tam(settings.tam):
        return settings.tam
    scene = getattr(context, "scene", None)
    ng = scene.get(ACTIVE_KEY) if scene is not None else None
    return ng if is_tam(ng) else None


def find_tam(name: str) -> Any:
    """A TAM node group by name (as ``name_full`` for linked ones too), or None."""
    for ng in all_tams():
        if name in (ng.name, ng.name_full):
            return ng
    return None


def make_active(context: bpy.types.Context, ng: bpy.types.NodeTree, objects: Iterable[Any] = ()) -> list[Any]:
    """Make `ng` the scene's active TAM and assign it to `objects`; return the objects assigned."""
    context.scene[ACTIVE_KEY] = ng
    done = []
    for obj in objects:
        settings = getattr(obj, "tam_hatching", None)
        if settings is not None and obj.library is None:
            settings.tam = ng
            done.append(obj)
    return done


def assignable(objects: Iterable[Any]) -> list[Any]:
    """The objects a TAM can be drawn on (the engine draws mesh-like geometry)."""
    return [o for o in objects if o.type in {"MESH", "CURVE", "SURFACE", "META", "FONT"}]


# --- preview ---------------------------------------------------------------------------------------------


def _rgba_rows_up(img: np.ndarray) -> np.ndarray:
    rgba = np.concatenate([img, np.ones((*img.shape[:2], 1), np.float32)], axis=2)
    return np.ascontiguousarray(rgba[::-1]).ravel()  # Blender's pixel rows run bottom to top


def set_preview(ng: bpy.types.NodeTree, tam: Tam) -> Any:
    """Render the tone ramp into the ID's preview (Asset Browser thumbnail and icon); works headless."""
    preview = ng.preview_ensure()
    if preview is None:
        return None
    big = ramp_image(tam, PREVIEW_SIZE)
    preview.image_size = (PREVIEW_SIZE, PREVIEW_SIZE)
    preview.image_pixels_float.foreach_set(_rgba_rows_up(big))
    step = PREVIEW_SIZE // ICON_SIZE
    small = big.reshape(ICON_SIZE, step, ICON_SIZE, step, 3).mean(axis=(1, 3))
    preview.icon_size = (ICON_SIZE, ICON_SIZE)
    preview.icon_pixels_float.foreach_set(_rgba_rows_up(small))
    return preview


def mark_asset(ng: bpy.types.NodeTree, tam: Tam | None = None) -> Any:
    """Mark a TAM as an asset with a preview, a description and tags (style, grey/colour)."""
    tam = tam or tam_from_block(ng)
    if ng.asset_data is None:
        ng.asset_mark()
    if tam is not None:
        set_preview(ng, tam)
        meta = summary(tam)
        ng.asset_data.description = (
            f"Tonal art map for TAM Hatching: {meta['style']}, {meta['tones']} tones, "
            f"levels {'/'.join(map(str, meta['sizes']))}, {'colour' if meta['color'] else 'grey'}"
        )
        for tag in (ASSET_TAG, meta["style"], "colour" if meta["color"] else "grey"):
            if tag not in ng.asset_data.tags:
                ng.asset_data.tags.new(tag, skip_if_exists=True)
    return ng


# --- files -------------------------------------------------------------------------------------------------


def read_tam_file(path: str | Path) -> tuple[Tam, bytes]:
    """A .tam file's TAM and its bytes (kept as they are, so export gives back the same file)."""
    path = Path(path)
    if not path.is_file():
        raise ValueError(f"{path}: no such file")
    data = path.read_bytes()
    return tamfile.from_bytes(data, source=path.name), data


def import_tam_file(path: str | Path, name: str = "") -> Any:
    tam, data = read_tam_file(path)
    ng = bpy.data.node_groups.new(name or tam.name or Path(path).stem, NODE_TREE_TYPE)
    return write_tam(ng, tam, data)


def export_tam_file(ng: bpy.types.NodeTree, path: str | Path) -> Path:
    """Write a carrier's bytes as they are (atomically)."""
    data = tam_bytes(ng)
    if data is None:
        raise ValueError(f"{ng.name!r} holds no TAM")
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(path.name + ".part")
    tmp.write_bytes(data)
    tmp.replace(path)
    return path


def load_png_stack(folder: str | Path) -> Tam:
    """A TAM from a folder written by ``export_png`` (tam.json and L<size>_T<index>.png); no strokes."""
    try:
        from PIL import Image
    except ImportError as exc:
        raise ValueError("reading PNG files needs Pillow, which this Blender lacks") from exc
    folder = Path(folder)
    meta_path = folder / "tam.json"
    if not meta_path.is_file():
        raise ValueError(f"{folder} holds no tam.json: not an exported PNG stack")
    try:
        meta = json.loads(meta_path.read_text())
        sizes = [int(s) for s in meta["sizes"]]
        tones = np.asarray(meta["tones"], np.float64)
        color = bool(meta.get("color", False))
    except (ValueError, KeyError, TypeError) as exc:
        raise ValueError(f"{meta_path} is damaged ({exc})") from exc
    images = []
    for size in sizes:
        stack = []
        for t in range(len(tones)):
            path = folder / f"L{size}_T{t:03d}.png"
            if not path.is_file():
                raise ValueError(f"{folder} is incomplete: {path.name} is missing")
            with Image.open(path) as im:
                arr = np.asarray(im.convert("RGB" if color else "L"), np.uint8)
            if arr.shape[:2] != (size, size):
                raise ValueError(f"{path.name} is {arr.shape[1]}x{arr.shape[0]}, expected {size}x{size}")
            stack.append(arr)
        images.append(np.stack(stack))
    return Tam(
        sizes=tuple(sizes),
        tones=tones,
        images=images,
        style=str(meta.get("style", "custom")),
        palette=meta.get("palette"),
        name=str(meta.get("name", "")),
        params={"source": "png"},
    )


# --- built-in TAMs' cache folder (the table and the cache itself: core/builtins.py) ---------------------


def cache_dir() -> Path:
    """Where built-in TAMs are cached: the extension's user folder, else a user or temp folder."""
    override = os.environ.get(CACHE_ENV)
    if override:
        path = Path(override)
    else:
        try:
            path = Path(bpy.utils.extension_path_user(ADDON_PACKAGE, path="tams", create=True))
        except (ValueError, RuntimeError, AttributeError, OSError):
            # Enabled from a checkout: not an extension, so no extension user folder.
            try:
                path = Path(bpy.utils.user_resource("DATAFILES", path="tam_hatching/tams", create=True))
            except (ValueError, RuntimeError, OSError):
                path = Path(tempfile.gettempdir()) / "tam_hatching" / "tams"
    path.mkdir(parents=True, exist_ok=True)
    return path
