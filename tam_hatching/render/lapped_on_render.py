"""Lapped patches made on render for meshes that have neither a UV map nor patches of their own.

Final renders (F12, animation, the command line) draw such a mesh through lapped patches (unwrap.py's,
the same as Unwrap for Hatching makes) instead of the box projection, so strokes follow the form without
a step by hand. They are made from the base mesh (the object's original data, before modifiers, shape
keys and armatures), so a deformed mesh carries them as it carries the operator's, and are never written
to it: the mesh data stays as the user left it. They are kept in memory across frames and on disk by the
base mesh's content (core/lapped_cache.py, beside the built-in TAMs: TAM_HATCHING_CACHE moves both), so a
farm's processes make them once. Where the evaluated mesh's topology differs from the base mesh (a
Mirror, a Subdivision Surface) the per-corner values cannot be carried over: if the stack gives the same
mesh at every frame (``still_modifiers``: no shape keys, no deforming or animated modifiers) the patches
are made on the evaluated mesh instead, as drawn; a Mirror before modifiers that only move vertices (an
Armature) gets them made on its base mesh mirrored at rest (``mirrored_rest``); otherwise (a Subdivision
Surface before an Armature, geometry nodes), and for a mesh over MAX_TRIANGLES, which would hold the first
frame for long, the box projection stays, with a note.

The Rendered viewport and the Solid preview draw the same patches, from the same caches: a mesh's first
ones are made by the viewport update that first needs them (it waits once, about 1 s at 60k triangles);
after a change, its last ones stand in until the changes settle (``DEFER``).  Their notes go to the
console, once.
"""

from __future__ import annotations

import dataclasses
import time
from collections import OrderedDict
from collections.abc import Callable
from pathlib import Path
from typing import Any

import bpy
import numpy as np

from ..assets.datablocks import cache_dir
from ..core import lapped_cache, mirror
from . import mesh_batches, stroke_guide, unwrap
from .mesh_batches import LAPPED_ATTRIBUTES, MeshArrays

MAX_TRIANGLES = 100_000  # about 3 s on a 2-core machine, once (then cached)
_KEEP_IN_MEMORY = 16  # meshes' patches kept in memory
_MEMORY: OrderedDict[str, np.ndarray] = OrderedDict()
# The last patches of each object: they stand in, in a viewport, while its mesh changes (with_patches).
_LAST: OrderedDict[str, np.ndarray] = OrderedDict()


def _folder() -> Path | None:
    try:
        return cache_dir() / "lapped"
    except OSError:
        return None


def _ints(collection: Any, prop: str, n: int) -> np.ndarray:
    out = np.empty(n, np.int32)  # Blender's own int type: foreach_get copies it straight
    if n:
        collection.foreach_get(prop, out)
    return out


def _faces(mesh: Any) -> tuple[np.ndarray, np.ndarray]:
    """Each face corner's vertex and each face's first corner: with the vertex count, the topology.  The
    corners' vertices from their attribute (0.1 ms at 126k corners, against 12 ms through the loops).
    """
    attr = mesh.attributes.get(".corner_vert")
    if attr is not None and attr.domain == "CORNER" and attr.data_type == "INT":
        corner_vert = _ints(attr.data, "value", len(attr.data))
    else:
        corner_vert = _ints(mesh.loops, "vertex_index", len(mesh.loops))
    return corner_vert, _ints(mesh.polygons, "loop_start", len(mesh.polygons))


def same_topology(evaluated: Any, base: Any, base_faces: tuple[np.ndarray, np.ndarray] | None = None) -> bool:
    """Whether an evaluated mesh has its base mesh's vertices, faces and face corners, in the same order
    (what deforming modifiers, shape keys and armatures keep), so per-corner values carry over.
    """
    counts = [(len(m.vertices), len(m.loops), len(m.polygons)) for m in (evaluated, base)]
    if counts[0] != counts[1]:
        return False
    theirs = base_faces if base_faces is not None else _faces(base)
    return all(np.array_equal(a, b) for a, b in zip(_faces(evaluated), theirs, strict=True))


def _keep(kept: OrderedDict[str, np.ndarray], key: str, values: np.ndarray) -> None:
    kept[key] = values
    kept.move_to_end(key)
    while len(kept) > _KEEP_IN_MEMORY:
        kept.popitem(last=False)


def patches(
    obj: Any,
    base_obj: Any,
    tiles_per_unit: float,
    angle: float,
    guide: stroke_guide.StrokeGuide,
    notes: list[str],
) -> np.ndarray | None:
    """The LAPPED_ATTRIBUTES values (slots, corners, 3) for an evaluated mesh object from its base mesh
    (``base_obj``'s data), at ``tiles_per_unit``, the TAM's stroke ``angle`` and the object's ``guide``:
    from memory, the disk cache, else made (and cached). None (a note said why) keeps the box projection.
    """
    return _lookup(obj, base_obj, tiles_per_unit, angle, guide, notes, True)[0]


def recipe(obj: Any, scene: Any, settings: Any = None) -> tuple[float, float, stroke_guide.StrokeGuide]:
    """What an object's patches are made with (``patches``' arguments): stroke scale, angle and guide, from
    its TAM ``settings`` (default ``obj.tam_hatching``).
    """
    s = obj.tam_hatching if settings is None else settings
    return float(s.stroke_scale), unwrap.stroke_angle(obj, scene), stroke_guide.of_settings(s)


# Modifiers that change the topology but, on a mesh without shape keys, give the same mesh every frame
# (a mesh without a UV map drawn through them gets patches made on its evaluated mesh), and geometry nodes
# groups known to keep the geometry still (Smooth by Angle, which opening files saved with Auto Smooth adds).
STILL_MODIFIERS = frozenset(
    {
        "MIRROR",
        "SUBSURF",
        "ARRAY",
        "SOLIDIFY",
        "BEVEL",
        "TRIANGULATE",
        "WELD",
        "EDGE_SPLIT",
        "DECIMATE",
        "REMESH",
        "SCREW",
        "WEIGHTED_NORMAL",
        "SKIN",
        "WIREFRAME",
    }
)
STILL_NODE_GROUPS = ("Smooth by Angle",)


def still_modifiers(obj: Any) -> bool:
    """Whether an object's mesh comes out of its modifier stack the same at every frame: every enabled
    modifier one of STILL_MODIFIERS (or a still geometry nodes group) and reading no other object (a
    mirror object, an Array's offset object may move), none animated (in its action or its NLA strips),
    no shape keys, no armature or lattice parent deforming it.
    """
    mesh = obj.data
    if getattr(mesh, "shape_keys", None) is not None:
        return False
    if getattr(obj, "parent_type", "OBJECT") in ("ARMATURE", "LATTICE"):
        return False
    anim = getattr(obj, "animation_data", None)
    if anim is not None and (
        any(c.data_path.startswith("modifiers") for c in anim.drivers)
        or any(c.data_path.startswith("modifiers") for c in _fcurves(anim))
    ):
        return False
    for mod in _enabled(obj):
        if mod.type == "NODES":
            if not _still_nodes(mod):
                return False
        elif mod.type not in STILL_MODIFIERS or any(
            getattr(mod, name, None) is not None for name in _OBJECT_INPUTS
        ):
            return False
    return True


# Modifier settings that name another object (whose motion would move the mesh).
_OBJECT_INPUTS = ("mirror_object", "offset_object", "start_cap", "end_cap", "curve", "object")


def _enabled(obj: Any) -> list[Any]:
    """An object's modifiers on in a render or a viewport."""
    return [mod for mod in obj.modifiers if mod.show_render or mod.show_viewport]


def stack_signature(obj: Any) -> tuple[tuple[str, bool, bool], ...]:
    """An object's modifier stack as types and switches: cheap to read every frame, and it changes where
    a modifier is added, taken away or switched (which can change the mesh the patches are made on).
    """
    return tuple((mod.type, mod.show_render, mod.show_viewport) for mod in obj.modifiers)


def _still_nodes(mod: Any) -> bool:
    """Whether a geometry nodes modifier runs a group known to keep the geometry (STILL_NODE_GROUPS)."""
    group = getattr(mod, "node_group", None)
    return group is not None and bool(group.name.startswith(STILL_NODE_GROUPS))


def _fcurves(anim: Any) -> list[Any]:
    """An animation's F-curves, of its action and of its NLA strips' actions: each action's own (4.x) or
    those of its layered slots (5.x).
    """
    actions = [anim.action] if anim.action is not None else []
    for track in getattr(anim, "nla_tracks", []) or []:
        actions.extend(strip.action for strip in track.strips if strip.action is not None)
    curves: list[Any] = []
    for action in actions:
        curves.extend(getattr(action, "fcurves", []) or [])
        for layer in getattr(action, "layers", []) or []:
            for strip in layer.strips:
                for bag in getattr(strip, "channelbags", []) or []:
                    curves.extend(bag.fcurves)
    return curves


# Modifiers that move vertices but keep the topology: after a Mirror they leave its corners where they were.
DEFORMING_MODIFIERS = frozenset(
    {
        "ARMATURE",
        "LATTICE",
        "HOOK",
        "CURVE",
        "MESH_DEFORM",
        "SURFACE_DEFORM",
        "CAST",
        "SIMPLE_DEFORM",
        "SMOOTH",
        "CORRECTIVE_SMOOTH",
        "LAPLACIANSMOOTH",
        "DISPLACE",
        "WAVE",
        "SHRINKWRAP",
        "WARP",
        "WEIGHTED_NORMAL",
    }
)


def mirrored_rest(obj: Any, base: Any, evaluated: Any) -> np.ndarray | None:
    """The rest positions (V, 3) of ``evaluated``, an object's mesh drawn through one Mirror modifier and
    otherwise modifiers that only move vertices (an Armature: a character modelled half): its base mesh
    mirrored as Blender mirrors it (core/mirror.py), where the result has the drawn mesh's topology; else
    None.
    """
    mirrors = []
    for mod in _enabled(obj):
        if mod.type == "MIRROR":
            mirrors.append(mod)
        elif mod.type == "NODES":
            if not _still_nodes(mod):
                return None
        elif mod.type not in DEFORMING_MODIFIERS:
            return None
    if len(mirrors) != 1 or any(mirrors[0].use_bisect_axis):
        return None
    mod = mirrors[0]
    frame = None
    if mod.mirror_object is not None:
        # A scale of 0 (an object hidden by scaling it away) has no inverse: no mirror plane to lay out.
        if (
            abs(obj.matrix_world.determinant()) < 1e-12
            or abs(mod.mirror_object.matrix_world.determinant()) < 1e-12
        ):
            return None
        frame = np.array(obj.matrix_world.inverted() @ mod.mirror_object.matrix_world)
    co = np.empty(len(base.vertices) * 3, np.float64)
    base.vertices.foreach_get("co", co)
    positions, (corner_vert, loop_start) = co.reshape(-1, 3), _faces(base)
    for axis in range(3):
        if mod.use_axis[axis]:
            positions, corner_vert, loop_start = mirror.mirror_once(
                positions,
                corner_vert,
                loop_start,
                mirror.reflection(axis, frame),
                float(mod.merge_threshold) if mod.use_mirror_merge else None,
            )
    theirs = _faces(evaluated)
    if len(positions) != len(evaluated.vertices) or not all(
        np.array_equal(a, b) for a, b in zip((corner_vert, loop_start), theirs, strict=True)
    ):
        return None
    return positions


def _source(
    obj: Any, base_obj: Any, notes: list[str]
) -> tuple[Any, str, np.ndarray | None, tuple[np.ndarray, np.ndarray]] | None:
    """What an evaluated object's patches are made from: the mesh whose corners they follow, its name in
    the cache key, the positions to make them at where not that mesh's own, and its faces (``_faces``);
    None (a note says why) where they cannot be carried onto the drawn mesh.
    """
    base = base_obj.data
    faces = _faces(base)
    if same_topology(obj.data, base, faces):
        return base, "base mesh", None, faces
    if still_modifiers(base_obj):
        # Its evaluated mesh is the same every frame: the patches are made on it, as drawn.
        return obj.data, "evaluated mesh", None, _faces(obj.data)
    rest = mirrored_rest(base_obj, base, obj.data)
    if rest is None:
        notes.append(
            f"'{base_obj.name}' has no UV map and modifiers that change its topology and may move it: box "
            "projection (Unwrap for Hatching puts lapped patches on the base mesh, which such modifiers "
            "carry)"
        )
        return None
    # A Mirror before deforming modifiers: made on the mirrored base mesh at rest, drawn deformed.
    return obj.data, "mirrored base mesh", rest, _faces(obj.data)


def _lookup(
    obj: Any,
    base_obj: Any,
    tiles_per_unit: float,
    angle: float,
    guide: stroke_guide.StrokeGuide,
    notes: list[str],
    remake: bool,
) -> tuple[np.ndarray | None, bool]:
    """``patches`` and whether they stand in: with ``remake`` False, patches that are neither in memory
    nor on disk are not made, and the object's last ones stand in where its face corners are the same.
    """
    name = base_obj.name
    if base_obj.data is None or not hasattr(base_obj.data, "loops"):
        return None, False
    found = _source(obj, base_obj, notes)
    if found is None:
        return None, False
    base, source, rest, (corner_vert, loop_start) = found
    n_loops = len(base.loops)
    n_tri = n_loops - 2 * len(loop_start)  # a face of k corners makes k - 2 triangles
    if n_tri > MAX_TRIANGLES:
        notes.append(
            f"'{name}' has no UV map and {n_tri} triangles, more than the {MAX_TRIANGLES} lapped patches "
            "are made for on render: box projection (Unwrap for Hatching makes them, up to "
            f"{unwrap.MAX_LAPPED_TRIANGLES})"
        )
        return None, False
    if n_tri == 0:
        return None, False
    # Keyed by what the patches are made from, read the cheap way (every frame of an animation looks its
    # mesh up): positions and faces; triangles follow from them (for one Blender version).
    if rest is None:
        co = np.empty(len(base.vertices) * 3, np.float32)
        base.vertices.foreach_get("co", co)
    else:
        co = rest.astype(np.float32).ravel()
    try:
        painted = stroke_guide.painted(base, guide)
    except ValueError as exc:
        notes.append(f"'{name}': {exc}: lapped patches follow the form alone")
        guide, painted = stroke_guide.StrokeGuide("NONE", guide.strength), None
    params = (
        f"lapped on render, {source}",
        float(tiles_per_unit),
        float(angle),
        unwrap.LAPPED_BLEND,
        unwrap.CREASE_ANGLE,
        unwrap.LAPPED_SPACING,
        unwrap.LAPPED_ITERATIONS,
        guide.kind,
        float(guide.strength),
        bpy.app.version_string,
    )
    shape_of: tuple[np.ndarray, ...] = (co, corner_vert, loop_start, *unwrap.hard_flags(base))
    if rest is not None:
        # Triangulated as drawn (posed), not at rest: a quad's diagonal follows the pose, so it keys too.
        base.calc_loop_triangles()
        shape_of = (*shape_of, _ints(base.loop_triangles, "vertices", len(base.loop_triangles) * 3))
    key = lapped_cache.mesh_key(shape_of if painted is None else (*shape_of, painted), params)
    values = _MEMORY.get(key)
    if values is not None:
        _keep(_MEMORY, key, values)
        _keep(_LAST, name, values)
        return values, False
    shape = (len(LAPPED_ATTRIBUTES), n_loops, 3)
    folder = _folder()
    values = lapped_cache.load(folder, key, shape) if folder is not None else None
    if values is None and not remake:
        last = _LAST.get(name)
        if last is not None and last.shape == shape:
            return last, True
        # Nothing to stand in: made now, once.
    if values is None:
        t0 = time.perf_counter()
        try:
            arrays = unwrap.base_arrays(base, rest)
            values, n_patches, split = unwrap.lapped_values(
                arrays, n_loops, tiles_per_unit, angle, guide, painted
            )
        except ValueError as exc:
            notes.append(
                f"'{name}' has no UV map and lapped patches cannot be made for it ({exc}): box projection"
            )
            return None, False
        path = lapped_cache.save(folder, key, values) if folder is not None else None
        where = f"cached in {path}" if path is not None else "not cached (the cache folder cannot be written)"
        wide = f"; {split} faces wider than a patch" if split else ""
        print(
            f"TAM Hatching: lapped patches for '{name}' on render: {n_tri} triangles, {n_patches} patches in "
            f"{time.perf_counter() - t0:.1f} s{wide}, {where}",
            flush=True,
        )
    _keep(_MEMORY, key, values)
    _keep(_LAST, name, values)
    return values, False


def with_patches(
    obj: Any, scene: Any, settings: Any, arrays: MeshArrays, notes: list[str], viewport: bool = False
) -> MeshArrays:
    """``arrays`` drawn through lapped patches made on render where the object wants them (a mesh without
    patches and without a UV map or with a stretched one (``stretched_uv``), the scene's Lapped Patches on
    Render on), else ``arrays`` as they are.
    ``viewport``: for a viewport, where a mesh's last patches stand in for missing ones until its changes
    settle (``_wait``), and for as long as it is sculpted or painted (every stroke changes the base mesh).
    """
    if arrays.lapped is not None or obj.type != "MESH" or obj.data is None:
        return arrays
    if not getattr(scene.tam_hatching, "lapped_on_render", False):
        return arrays
    base_obj = getattr(obj, "original", None) or obj
    share = None
    if arrays.has_uv:
        # The arrays' own measure: read once per mesh read, not every frame (stretched_uv is the panel's).
        if getattr(settings, "uv_map", "") or arrays.uv_stretched <= mesh_batches.STRETCHED_SHARE:
            return arrays
        share = arrays.uv_stretched
    wanted = recipe(base_obj, scene, settings)
    # The arrays of an unchanged mesh come back from the frames' cache: so does their patched twin, unless
    # a modifier added or taken away changed which mesh the patches may be made on.
    memo_key = (wanted, stack_signature(base_obj))
    memo = getattr(arrays, "_with_patches", None)
    if memo is not None and memo[0] == memo_key:
        out: MeshArrays = memo[1]
        notes.extend(n for n in memo[2] if n not in notes)
        return out
    name = base_obj.name
    sculpted = getattr(base_obj, "mode", "OBJECT") not in ("OBJECT", "EDIT")
    remake = not viewport or (not sculpted and (name in _DUE or not DEFER))
    # A stretched UV map's own notes: the lookup's speak of a mesh without one.
    said: list[str] = [] if share is not None else notes
    values, stand_in = _lookup(obj, base_obj, *wanted, said, remake)
    out = arrays if values is None else dataclasses.replace(arrays, lapped=values)
    kept: list[str] = []
    if share is not None:
        stretched = (
            f"'{name}': its UV map is stretched more than {mesh_batches.STRETCH_LIMIT:.0f} to 1 over "
            f"{share:.0%} of the surface"
        )
        if values is not None:
            kept.append(
                f"{stretched}: lapped patches made on render (name a UV map in its TAM settings to draw it)"
            )
        elif not stand_in:
            kept.append(f"{stretched}, and lapped patches cannot stand in for it here: the UV map is drawn")
        notes.extend(n for n in kept if n not in notes)
    if stand_in:  # not kept: looked up again on the next update (once the changes settle, or the mode ends)
        if not sculpted:
            _wait(name)
    else:
        _DUE.discard(name)
        arrays._with_patches = (memo_key, out, kept)  # type: ignore[attr-defined]
    return out


# In the app a viewport lets the last patches of a mesh stand in for missing ones while it changes (a
# stroke scale dragged, a mesh edited), so that it does not wait for patches at every step; SETTLE_S
# after the last step the timer makes the meshes due and asks the viewports to update (ON_SETTLED), which
# makes their patches, once.  Headless (no event loop, so no timers) they are made at once.
DEFER = not bpy.app.background
SETTLE_S = 0.5
ON_SETTLED: list[Callable[[], None]] = []  # the viewports' requests for an update
_WAITING: set[str] = set()
_DUE: set[str] = set()
settled_count = 0  # how often meshes became due: a viewport that drew stand-ins updates when it grows


def _wait(name: str) -> None:
    _WAITING.add(name)
    if bpy.app.timers.is_registered(settle):
        bpy.app.timers.unregister(settle)  # a later change: wait from it
    bpy.app.timers.register(settle, first_interval=SETTLE_S)


def settle() -> None:
    """The waiting meshes are due: the next viewport update makes their patches (the timer's call)."""
    global settled_count
    _DUE.update(_WAITING)
    _WAITING.clear()
    settled_count += 1
    for request in ON_SETTLED:
        request()


def reset() -> None:
    """Unregistering or another file: no timer left behind, no stand-ins from other meshes of that name."""
    if bpy.app.timers.is_registered(settle):
        bpy.app.timers.unregister(settle)
    _WAITING.clear()
    _DUE.clear()
    _LAST.clear()


_SAID: set[str] = set()


def say_once(notes: list[str]) -> None:
    """Print the viewport's notes, each once per process (F12 reports them; a redraw has no report)."""
    for note in notes:
        if note not in _SAID:
            _SAID.add(note)
            print(f"TAM Hatching: {note}", flush=True)


def stretched_uv(obj: Any, settings: Any) -> float | None:
    """The share of a (base) mesh object's surface its UV map stretches past STRETCH_LIMIT, where that is
    more than STRETCHED_SHARE (or the map is collapsed) and no UV map is named in its settings (the map is
    then not drawn); else None.  For the object panel and Hatch Materials, which read the base mesh; a
    frame reads its arrays' own measure (MeshArrays.uv_stretched).
    """
    mesh = obj.data if obj.type == "MESH" else None
    named = bool(getattr(settings, "uv_map", ""))
    if mesh is None or named or getattr(obj, "mode", "OBJECT") == "EDIT":  # edit mode: UVs in BMesh
        return None
    layer = mesh_batches.uv_layer(mesh, "")
    if layer is None:
        return None
    share, collapsed = mesh_batches.uv_stretch(mesh, layer)
    # A map collapsed over much of the mesh is drawn as none (mesh_batches.mesh_arrays): so it is here.
    stretched = share > mesh_batches.STRETCHED_SHARE or collapsed > mesh_batches.MAX_COLLAPSED_UV_SHARE
    return share if stretched else None


def applies(obj: Any, scene: Any) -> bool:
    """Whether a (base) mesh object would get lapped patches on render: no UV map or one stretched
    (``stretched_uv``), no patches of its own and the scene's setting on (for the object panel's note).
    """
    mesh = obj.data if obj.type == "MESH" else None
    return bool(
        mesh is not None
        and getattr(scene.tam_hatching, "lapped_on_render", False)
        and (len(mesh.uv_layers) == 0 or stretched_uv(obj, obj.tam_hatching) is not None)
        and not mesh_batches.has_lapped(mesh)
    )
