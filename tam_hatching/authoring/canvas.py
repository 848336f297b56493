"""Grease Pencil (v3) drawing canvases for TAMs, and their strokes read back as core Strokes.

A canvas is a Grease Pencil object whose tile is the square [0, 1] x [0, 1] of its local X-Z plane, the
plane Grease Pencil draws on in front view: local (x, y, z) is tile (u, v) = (x, z), v up, y ignored.
It has a locked guide layer with the tile's frame and a grid of its neighbours, and a second object
that shares its data and repeats every other layer 3 x 3 around the tile, faintly (two Array modifiers
and an Opacity modifier), so the artist sees the seams as they draw.

Reading strokes (``read_drawing``): layers bottom to top, strokes in their order in the drawing (Grease
Pencil keeps drawing order), the guide layer and hidden layers skipped. A point's radius (pressure is
already in it) gives the width in texels at the finest level: 2 * radius * resolution, with the tile one
unit wide; so the finest level looks like the drawing whatever the resolution. Opacity is the point's
opacity times the material's alpha and the layer's opacity; the ink colour is the stroke material's
colour mixed with the vertex colour, turned from scene-linear into display values (TAM images are display
values). Points outside the tile wrap around it (strokes are moved by whole tiles to start inside).

The live tone readout (``readout``) measures the drawing's darkness at the finest resolution with the
same rasterizer a bake uses, incrementally: new strokes at the end of the drawing cost only themselves,
anything else restarts the measurement in small time slices on a timer, so the interface never stalls.
"""

from __future__ import annotations

import hashlib
import math
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import bpy
import numpy as np

from .. import compat
from ..core.bake import BakeError, Drawing, prepare_strokes
from ..core.builtins import builtin_sizes
from ..core.raster import Canvas, coverage
from ..core.replay import MAX_REPLAY_STROKES
from ..core.strokes import Stroke
from ..preferences import DEFAULT_BAKE_RESOLUTION, get_preferences

CANVAS_KEY = "tam_hatching_canvas"  # ID property on the canvas's Grease Pencil data
GUIDE_OBJECT_KEY = "tam_hatching_guide"  # ID property on the canvas object: its repeat guide
GUIDE_LAYER = "TAM Tile"
DRAW_LAYER = "Strokes"
INK_MATERIAL = "TAM Ink"
FRAME_MATERIAL = "TAM Tile Frame"
GRID_MATERIAL = "TAM Tile Grid"
DEFAULT_RADIUS = 0.01  # Grease Pencil's radius where a drawing has no radius attribute


# --- Grease Pencil data ------------------------------------------------------------------------------------


def is_grease_pencil(obj: Any) -> bool:
    return obj is not None and obj.type == "GREASEPENCIL" and hasattr(obj.data, "layers")


def is_canvas(obj: Any) -> bool:
    return is_grease_pencil(obj) and CANVAS_KEY in obj.data


def _gp_material(name: str, rgba: tuple[float, float, float, float]) -> Any:
    mat = bpy.data.materials.get(name)
    if mat is None or not mat.is_grease_pencil:
        mat = compat.new_line_material(name, rgba)
    return mat


def _add_polyline(
    drawing: Any, pts: Sequence[tuple[float, float]], radius: float, material: int, cyclic: bool = False
) -> None:
    drawing.add_strokes([len(pts)])
    stroke = drawing.strokes[len(drawing.strokes) - 1]
    for point, (x, z) in zip(stroke.points, pts, strict=True):
        point.position = (x, 0.0, z)
        point.radius = radius
        point.opacity = 1.0
    stroke.material_index = material
    stroke.cyclic = cyclic


def _tile_guides(drawing: Any, frame_mat: int, grid_mat: int) -> None:
    """The tile's frame, strong, and the grid of its eight neighbours, faint."""
    _add_polyline(drawing, [(0, 0), (1, 0), (1, 1), (0, 1)], 0.004, frame_mat, cyclic=True)
    for c in (-1.0, 0.0, 1.0, 2.0):
        if c in (0.0, 1.0):  # the frame's own sides, continued into the neighbours
            for a, b in ((-1.0, 0.0), (1.0, 2.0)):
                _add_polyline(drawing, [(c, a), (c, b)], 0.002, grid_mat)
                _add_polyline(drawing, [(a, c), (b, c)], 0.002, grid_mat)
        else:
            _add_polyline(drawing, [(c, -1.0), (c, 2.0)], 0.002, grid_mat)
            _add_polyline(drawing, [(-1.0, c), (2.0, c)], 0.002, grid_mat)


def _repeat_guide(canvas: Any, collection: Any) -> Any:
    """An unselectable object sharing the canvas's data, drawing the strokes 3 x 3 around the tile."""
    guide = bpy.data.objects.new(canvas.name + " Repeat", canvas.data)
    collection.objects.link(guide)
    guide.parent = canvas
    guide.location = (-1.0, 0.002, -1.0)  # +y: behind the canvas in front view
    guide.hide_select = True
    guide.hide_render = True
    for axis, name in ((0, "Repeat U"), (2, "Repeat V")):
        mod = guide.modifiers.new(name, "GREASE_PENCIL_ARRAY")
        mod.count = 3
        mod.use_relative_offset = False
        mod.use_constant_offset = True
        offset = [0.0, 0.0, 0.0]
        offset[axis] = 1.0
        mod.constant_offset = offset
        mod.tree_node_filter = GUIDE_LAYER
        mod.invert_layer_filter = True
    fade = guide.modifiers.new("Faint", "GREASE_PENCIL_OPACITY")
    fade.color_factor = 0.3
    fade.tree_node_filter = GUIDE_LAYER
    fade.invert_layer_filter = True
    return guide


def create_canvas(context: Any, name: str = "TAM Canvas", repeat_guide: bool = True) -> Any:
    """A new canvas object in the active collection, made active and selected."""
    gp = compat.grease_pencils().new(name)
    gp[CANVAS_KEY] = {"version": 1, "guide_layer": GUIDE_LAYER}
    for mat in (
        _gp_material(INK_MATERIAL, (0.0, 0.0, 0.0, 1.0)),
        _gp_material(FRAME_MATERIAL, (0.05, 0.35, 0.9, 1.0)),
        _gp_material(GRID_MATERIAL, (0.05, 0.35, 0.9, 0.35)),
    ):
        gp.materials.append(mat)
    guide_layer = gp.layers.new(GUIDE_LAYER)
    _tile_guides(guide_layer.frames.new(context.scene.frame_current).drawing, 1, 2)
    guide_layer.lock = True
    draw_layer = gp.layers.new(DRAW_LAYER)
    draw_layer.frames.new(context.scene.frame_current)
    gp.layers.active = draw_layer

    collection = context.collection or context.scene.collection
    obj = bpy.data.objects.new(name, gp)
    collection.objects.link(obj)
    obj.active_material_index = 0  # draw with the ink, not the guide colours
    if repeat_guide:
        obj[GUIDE_OBJECT_KEY] = _repeat_guide(obj, collection)
    for other in context.view_layer.objects:
        other.select_set(False)
    obj.select_set(True)
    context.view_layer.objects.active = obj
    return obj


def set_front_drawing_plane(context: Any) -> None:
    """Grease Pencil draws on the X-Z plane through the object origin: the tile's plane."""
    ts = context.scene.tool_settings
    if hasattr(ts, "gpencil_stroke_placement_view3d"):
        ts.gpencil_stroke_placement_view3d = "ORIGIN"
    sculpt = getattr(ts, "gpencil_sculpt", None)
    if sculpt is not None and hasattr(sculpt, "lock_axis"):
        sculpt.lock_axis = "AXIS_Y"


def guide_layer_name(gp: Any) -> str | None:
    meta = gp.get(CANVAS_KEY)
    return str(meta.get("guide_layer", GUIDE_LAYER)) if meta is not None else None


# --- reading strokes -----------------------------------------------------------------------------------


def _read_attr(drawing: Any, name: str, size: int, comps: int, default: float) -> np.ndarray:
    attr = drawing.attributes.get(name)
    if attr is None or len(attr.data) != size:
        return np.full((size, comps) if comps > 1 else size, default, np.float32)
    prop = {"FLOAT": "value", "INT": "value", "FLOAT_VECTOR": "vector", "FLOAT_COLOR": "color"}.get(
        attr.data_type
    )
    if prop is None:
        return np.full((size, comps) if comps > 1 else size, default, np.float32)
    dtype = np.int32 if attr.data_type == "INT" else np.float32
    arr = np.empty(size * comps, dtype)
    attr.data.foreach_get(prop, arr)
    return arr.reshape(size, comps) if comps > 1 else arr


def _linear_to_display(c: np.ndarray) -> np.ndarray:
    c = np.clip(c, 0.0, 1.0)
    return np.where(c <= 0.0031308, c * 12.92, 1.055 * np.power(c, 1.0 / 2.4) - 0.055)


def _frame_at(layer: Any, frame_number: int) -> Any:
    frame = layer.get_frame_at(frame_number)
    if frame is None and len(layer.frames):
        frame = min(layer.frames, key=lambda f: f.frame_number)  # before the first key: use the first
    return frame


def read_drawing(obj: Any, frame_number: int | None = None) -> Drawing:
    """The strokes of a Grease Pencil object at a frame (the scene's current one by default)."""
    gp = obj.data
    if frame_number is None:
        frame_number = bpy.context.scene.frame_current
    guide = guide_layer_name(gp)
    slots = [slot.material for slot in obj.material_slots] or list(gp.materials)
    gp_mats = [m.grease_pencil if m is not None and m.is_grease_pencil else None for m in slots]
    mat_rgba = np.array([tuple(m.color) if m else (0, 0, 0, 1) for m in gp_mats] or [(0, 0, 0, 1)], float)
    mat_visible = np.array([compat.material_draws_strokes(m) if m else True for m in gp_mats] or [True])
    names = ("counts", "uv", "radius", "opacity", "colors", "vis")
    parts: dict[str, list[np.ndarray]] = {k: [] for k in names}
    layers = []
    for layer in gp.layers:
        if layer.name == guide or layer.hide:
            continue
        frame = _frame_at(layer, frame_number)
        if frame is None or frame.drawing is None:
            continue
        d = frame.drawing
        n = len(d.strokes)
        if n == 0:
            continue
        layers.append(layer.name)
        offsets = np.empty(n + 1, np.int32)
        d.curve_offsets.foreach_get("value", offsets)
        p = int(offsets[-1])
        pos = _read_attr(d, "position", p, 3, 0.0).astype(np.float64)
        m = np.array(layer.matrix_local, np.float64)
        if not np.allclose(m, np.eye(4)):
            pos = pos @ m[:3, :3].T + m[:3, 3]
        scale = math.sqrt(abs(np.linalg.det(m[np.ix_([0, 2], [0, 2])]))) or 1.0
        radius = _read_attr(d, "radius", p, 1, DEFAULT_RADIUS).astype(np.float64) * scale
        opacity = _read_attr(d, "opacity", p, 1, 1.0).astype(np.float64) * layer.opacity
        mat_index = np.clip(_read_attr(d, "material_index", n, 1, 0).astype(np.int64), 0, len(mat_rgba) - 1)
        counts = np.diff(offsets).astype(np.int64)
        rgba = mat_rgba[mat_index]
        vertex = _read_attr(d, "vertex_color", p, 4, 0.0).astype(np.float64)
        if np.any(vertex[:, 3] > 0):
            # Grease Pencil mixes the vertex colour over the material's by the vertex colour's alpha.
            per_point = np.repeat(rgba[:, :3], counts, axis=0)
            mixed = per_point + vertex[:, 3:4] * (vertex[:, :3] - per_point)
            starts = offsets[:-1][counts > 0]
            rgb = rgba[:, :3].copy()
            rgb[counts > 0] = np.add.reduceat(mixed, starts, axis=0) / counts[counts > 0, None]
        else:
            rgb = rgba[:, :3]
        opacity = opacity * np.repeat(rgba[:, 3], counts)
        parts["counts"].append(counts)
        parts["uv"].append(pos[:, [0, 2]])
        parts["radius"].append(radius)
        parts["opacity"].append(opacity)
        parts["colors"].append(_linear_to_display(rgb))
        parts["vis"].append(mat_visible[mat_index] & ~compat.hidden_strokes(d, n))
    if not layers:
        empty = np.zeros(0)
        return Drawing(
            np.zeros(1, np.int64), np.zeros((0, 2)), empty, empty, np.zeros((0, 3)), np.zeros(0, bool), []
        )
    counts = np.concatenate(parts["counts"])
    return Drawing(
        offsets=np.concatenate([[0], np.cumsum(counts)]).astype(np.int64),
        uv=np.concatenate(parts["uv"]),
        radius=np.concatenate(parts["radius"]),
        opacity=np.concatenate(parts["opacity"]),
        colors=np.concatenate(parts["colors"]),
        visible=np.concatenate(parts["vis"]),
        layers=layers,
    )


def stroke_snapshot(obj: Any) -> dict[str, list]:
    """Every attribute of every drawing of a Grease Pencil object, as lists (to check nothing changed)."""
    out: dict[str, list] = {}
    for layer in obj.data.layers:
        for frame in layer.frames:
            d = frame.drawing
            if d is None:
                continue
            key = f"{layer.name}@{frame.frame_number}"
            for attr in d.attributes:
                size = len(attr.data)
                comps = {"FLOAT_VECTOR": 3, "FLOAT_COLOR": 4, "FLOAT2": 2}.get(attr.data_type, 1)
                prop = {"FLOAT_VECTOR": "vector", "FLOAT_COLOR": "color", "FLOAT2": "vector"}.get(
                    attr.data_type, "value"
                )
                dtype = np.float64 if attr.data_type.startswith("FLOAT") else np.int64
                arr = np.empty(size * comps, dtype)
                try:
                    attr.data.foreach_get(prop, arr)
                except (TypeError, AttributeError):
                    continue
                out[f"{key}/{attr.name}"] = arr.tolist()
            offsets = np.zeros(len(d.strokes) + 1, np.int64)
            if len(d.strokes):  # an empty drawing has no offsets array at all
                d.curve_offsets.foreach_get("value", offsets)
            out[f"{key}/offsets"] = offsets.tolist()
    return out


# --- live tone readout -----------------------------------------------------------------------------------


@dataclass
class Readout:
    resolution: int
    darkness: float = 0.0
    measured: int = 0  # strokes measured so far
    total: int = 0  # usable strokes in the drawing
    strokes: int = 0  # strokes in the drawing
    drawing_print: str = ""
    strokes_cache: list[Stroke] = field(default_factory=list)
    prints: list[bytes] = field(default_factory=list)
    canvas: Canvas | None = None

    @property
    def done(self) -> bool:
        return self.measured >= self.total


_READOUTS: dict[str, Readout] = {}
_PENDING: set[str] = set()
_SLICE_SECONDS = 0.03


def _stroke_prints(strokes: Sequence[Stroke]) -> list[bytes]:
    out = []
    for s in strokes:
        h = hashlib.blake2b(digest_size=8)
        for arr in (s.points, s.widths, s.opacity, s.color):
            h.update(arr.tobytes())
        out.append(h.digest())
    return out


def update_readout(obj: Any, resolution: int, budget: float | None = None) -> Readout:
    """Advance the tone measurement of a canvas by up to `budget` seconds (None: to the end)."""
    key = obj.data.name_full
    drawing = read_drawing(obj)
    fingerprint = drawing.fingerprint()
    state = _READOUTS.get(key)
    if state is None or state.resolution != resolution or state.drawing_print != fingerprint:
        strokes: list[Stroke] = []
        if 0 < drawing.count <= MAX_REPLAY_STROKES:
            try:
                strokes = prepare_strokes(drawing, resolution, skip_invalid=True).strokes
            except BakeError:
                strokes = []
        prints = _stroke_prints(strokes)
        done = state.measured if state is not None and state.resolution == resolution else 0
        same_start = state is not None and done <= len(prints) and prints[:done] == state.prints[:done]
        if not same_start or state.canvas is None:
            # Not the same drawing plus strokes at its end (an erased or edited stroke, undo): start over.
            state = Readout(resolution, canvas=Canvas(resolution, 3, "ink"))
            _READOUTS[key] = state
        state.drawing_print, state.strokes_cache, state.prints = fingerprint, strokes, prints
        state.total, state.strokes = len(strokes), drawing.count
    t0 = time.perf_counter()
    canvas = state.canvas
    while state.measured < state.total:
        s = state.strokes_cache[state.measured]
        patch = coverage(s, resolution)
        gain, new, light = canvas.trial(patch, s.color)
        canvas.commit(patch, new, light, gain)
        state.measured += 1
        if budget is not None and time.perf_counter() - t0 > budget:
            break
    state.darkness = canvas.darkness
    return state


def readout(obj: Any) -> Readout | None:
    """The last tone measurement of a canvas, without measuring (cheap: for panels)."""
    return _READOUTS.get(obj.data.name_full) if is_grease_pencil(obj) else None


def request_readout(obj: Any) -> None:
    """Measure a canvas soon, in slices on a timer (never in background mode, which has no event loop)."""
    if bpy.app.background or not is_grease_pencil(obj):
        return
    _PENDING.add(obj.name_full)
    if not bpy.app.timers.is_registered(_readout_tick):
        bpy.app.timers.register(_readout_tick, first_interval=0.15)  # coalesce a burst of edits


def readout_resolution() -> int:
    """The finest resolution a bake uses by default (the preferences'), where the readout measures."""
    prefs = get_preferences()
    return builtin_sizes(prefs.bake_resolution if prefs else DEFAULT_BAKE_RESOLUTION, 1)[0]


def _readout_tick() -> float | None:
    resolution = readout_resolution()
    more = False
    for name in list(_PENDING):
        obj = bpy.data.objects.get(name)
        try:
            state = update_readout(obj, resolution, budget=_SLICE_SECONDS) if is_grease_pencil(obj) else None
        except (ReferenceError, ValueError):
            state = None
        if state is None or state.done:
            _PENDING.discard(name)
        else:
            more = True
    _redraw_panels()
    return 0.02 if more else None


def _redraw_panels() -> None:
    wm = bpy.context.window_manager
    for window in getattr(wm, "windows", []):
        for area in window.screen.areas:
            if area.type in {"VIEW_3D", "PROPERTIES"}:
                area.tag_redraw()


def changed_canvases(depsgraph: Any) -> list[Any]:
    """The canvas objects whose drawing this depsgraph update changed (cheap: most updates have none)."""
    if not depsgraph.id_type_updated("GREASEPENCIL_V3"):  # the v3 data's ID type, in 4.3-4.5 and 5.0
        return []
    changed = set()
    for update in depsgraph.updates:
        idb = getattr(update.id, "original", update.id)
        if hasattr(idb, "layers") and CANVAS_KEY in idb.keys():  # noqa: SIM118 (ID properties, not a dict)
            changed.add(idb.name_full)
    if not changed:
        return []
    return [
        obj
        for obj in bpy.data.objects
        if is_grease_pencil(obj) and obj.data.name_full in changed and GUIDE_OBJECT_KEY in obj
    ]


@bpy.app.handlers.persistent
def on_depsgraph_update(_scene: Any, depsgraph: Any) -> None:
    """A canvas's drawing changed: measure its tone again (the work runs in slices on a timer)."""
    if bpy.app.background:
        return
    for obj in changed_canvases(depsgraph):
        request_readout(obj)


@bpy.app.handlers.persistent
def on_load_post(*_args: Any) -> None:
    _READOUTS.clear()
    _PENDING.clear()
