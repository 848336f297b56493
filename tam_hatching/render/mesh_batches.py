"""Evaluated objects -> vertex arrays -> GPU batches.

One vertex per face corner (UVs and split normals are per corner), triangles from ``loop_triangles``.
Attributes: ``pos`` and ``nor`` in object space, ``uv`` (the hatching UV map), ``muv`` (the UV map of the
modulation image or of the material's base-colour image), ``slot`` (the material slot of the face, for its
albedo) and ``tuv`` (the UV map the materials' alpha images read).  Triangles are sorted by material slot
(``slot_groups``), so each slot draws as one range with its own material settings.  Without a UV map
``has_uv`` is False and the shader uses a box projection of the object coordinates; so too where the UV
map is collapsed over much of the surface (``collapsed_uv_share``: faces extruded from a mapped cube keep
their edge's UVs, a map added and never unwrapped has all its corners at one point), which samples one
texel of the TAM across a whole face, white at most tones, where EEVEE shades.  ``island``: the UV
island's tile offset and turn (uv_islands.py), zeros without a UV map.  ``lap0`` .. ``lap2``: the lapped
patches of Unwrap for Hatching (unwrap.py), per corner each slot's coordinates and weight, zeros without.
Array extraction needs bpy data but no GPU; ``make_batch`` needs a GPU context.
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..core.mesh_geometry import uv_stretched_share
from . import uv_islands
from .shaders import normal_matrices

# Object types Blender can turn into a mesh (to_mesh): drawn as surfaces.
MESHABLE = {"MESH", "CURVE", "SURFACE", "FONT", "META"}

# Unwrap for Hatching's lapped patches: per slot one FLOAT_VECTOR face-corner attribute (u, v, weight), on
# the base mesh so that deforming modifiers carry it.  Not FLOAT2 (u, v) with the weights apart: Blender
# takes every FLOAT2 corner attribute for a UV map, which would add maps to the user's list.
LAPPED_ATTRIBUTES = ("TAM_lapped_0", "TAM_lapped_1", "TAM_lapped_2")
# The share of the surface whose UV map is collapsed (collapsed_uv_share) past which the mesh is hatched
# as without a UV map.
MAX_COLLAPSED_UV_SHARE = 0.1
COLLAPSED_UV_DENSITY = 1e-3  # a triangle's UV area per unit area under this times the mesh's: collapsed
# A UV map stretched more than STRETCH_LIMIT to 1 (or collapsed) over more than STRETCHED_SHARE of the
# surface draws strokes as bars (magnified across them): often a map left from the cube a model was built
# from. Measured: 0.48 on such a character; at most 0.054 on the primitives' maps, a teapot's, a Cornell
# box's and Suzanne's.
STRETCH_LIMIT = 8.0
STRETCHED_SHARE = 0.25


@dataclass
class EdgeData:
    """Mesh edges with their faces, for lines: creases are fixed, silhouettes depend on the view."""

    positions: np.ndarray  # (v, 3) float32 vertex positions, object space
    edges: np.ndarray  # (e, 2) int32 vertex indices
    faces: np.ndarray  # (e, 2) int32 adjacent polygons (-1: none, a boundary edge)
    angle: np.ndarray  # (e,) float32 angle between the two face normals (pi on boundaries)
    sharp: np.ndarray  # (e,) bool: marked sharp
    face_normals: np.ndarray  # (f, 3) float32
    face_centers: np.ndarray  # (f, 3) float32

    def select(
        self,
        matrices: np.ndarray,
        eye: np.ndarray,
        view_dir: np.ndarray,
        perspective: bool,
        silhouettes: bool,
        creases: bool,
        crease_angle: float,
    ) -> np.ndarray:
        """(k, 2, 3) world-space segments of the lines to draw for a view, of the mesh placed by each of
        ``matrices`` ((n, 4, 4), or one 4x4): instances of one mesh select in one go.
        """
        ms = np.asarray(matrices, dtype=np.float64).reshape(-1, 4, 4)
        boundary = self.faces[:, 1] < 0
        fixed = boundary if silhouettes and len(self.face_normals) else np.zeros(len(self.edges), bool)
        if creases:
            fixed = fixed | (~boundary & ((self.angle > crease_angle) | self.sharp))
        f0, f1 = self.faces[:, 0], np.maximum(self.faces[:, 1], 0)
        ends = self.positions[self.edges].astype(np.float64)  # (e, 2, 3)
        out = []
        # Instances in chunks of about a million edges: (chunk, edges) arrays stay small.
        step = max(1, (1 << 20) // max(len(self.edges), 1))
        for start in range(0, len(ms), step):
            m = ms[start : start + step]
            pick = np.broadcast_to(fixed, (len(m), len(self.edges))).copy()
            if silhouettes and len(self.face_normals):
                n = np.einsum("fj,kij->kfi", self.face_normals, normal_matrices(m[:, :3, :3]))
                c = np.einsum("fj,kij->kfi", self.face_centers, m[:, :3, :3]) + m[:, None, :3, 3]
                v = (eye[None, None, :] - c) if perspective else -view_dir[None, None, :]
                front = np.sum(n * v, axis=2) > 0.0
                pick |= ~boundary[None, :] & (front[:, f0] != front[:, f1])
            which, edge = np.nonzero(pick)
            seg = np.einsum("spj,sij->spi", ends[edge], m[which, :3, :3]) + m[which, None, :3, 3]
            out.append(seg)
        return np.concatenate(out) if out else np.zeros((0, 2, 3))


def edge_data(mesh: Any, positions: np.ndarray) -> EdgeData:
    """Edge-face adjacency, dihedral angles and sharp marks of a bpy Mesh (positions: its vertices)."""
    n_e, n_f, n_l = len(mesh.edges), len(mesh.polygons), len(mesh.loops)
    edges = np.empty(n_e * 2, np.int32)
    mesh.edges.foreach_get("vertices", edges)
    edges = edges.reshape(-1, 2)
    normals = np.empty(n_f * 3, np.float32)
    mesh.polygons.foreach_get("normal", normals)
    centers = np.empty(n_f * 3, np.float32)
    mesh.polygons.foreach_get("center", centers)
    totals = np.empty(n_f, np.int32)
    mesh.polygons.foreach_get("loop_total", totals)
    loop_edge = np.empty(n_l, np.int32)
    mesh.loops.foreach_get("edge_index", loop_edge)
    loop_poly = np.repeat(np.arange(n_f, dtype=np.int32), totals)
    order = np.argsort(loop_edge, kind="stable")
    e_sorted, p_sorted = loop_edge[order], loop_poly[order]
    uniq, first, count = np.unique(e_sorted, return_index=True, return_counts=True)
    faces = np.full((n_e, 2), -1, np.int32)
    faces[uniq, 0] = p_sorted[first]
    two = count >= 2
    faces[uniq[two], 1] = p_sorted[first[two] + 1]
    normals = normals.reshape(-1, 3)
    angle = np.full(n_e, np.pi, np.float32)
    inner = faces[:, 1] >= 0
    if inner.any():
        dots = np.sum(normals[faces[inner, 0]] * normals[faces[inner, 1]], axis=1)
        angle[inner] = np.arccos(np.clip(dots, -1.0, 1.0))
    sharp = np.zeros(n_e, bool)
    attr = mesh.attributes.get("sharp_edge")
    if attr is not None and attr.domain == "EDGE" and attr.data_type == "BOOLEAN":
        attr.data.foreach_get("value", sharp)
    return EdgeData(positions.reshape(-1, 3), edges, faces, angle, sharp, normals, centers.reshape(-1, 3))


@dataclass
class MeshArrays:
    positions: np.ndarray  # (n, 3) float32, object space, one per corner
    normals: np.ndarray  # (n, 3) float32, object space (split normals: smooth, flat, sharp edges)
    uvs: np.ndarray  # (n, 2) float32 (zeros when has_uv is False)
    muvs: np.ndarray  # (n, 2) float32 modulation UVs (copy of uvs unless a map is named)
    indices: np.ndarray  # (t, 3) uint32, sorted by material slot
    has_uv: bool
    edges: EdgeData | None = None  # for silhouette and crease lines (extracted when lines are on)
    slots: np.ndarray | None = None  # (n,) float32 material slot index per corner (None: all slot 0)
    tuvs: np.ndarray | None = None  # (n, 2) float32 texture UVs (None: same as uvs)
    slot_groups: np.ndarray | None = None  # (k, 3) int: material slot, first triangle, triangle count
    islands: np.ndarray | None = None  # (n, 3) float32 UV island tile offset u, v and turn (None: no UV map)
    lapped: np.ndarray | None = None  # (slots, n, 3) float32 lapped patches' u, v, weight (None: none)
    uv_stretched: float = 0.0  # the share of the surface the UV map stretches past STRETCH_LIMIT

    def slot_ranges(self) -> np.ndarray:
        if self.slot_groups is None:
            return np.array([[0, 0, len(self.indices)]], dtype=np.int64)
        return self.slot_groups

    @property
    def texture_uvs(self) -> np.ndarray:
        return self.uvs if self.tuvs is None else self.tuvs

    @property
    def empty(self) -> bool:
        return len(self.indices) == 0

    def digest(self) -> str:
        """Hash of what a batch holds (an unchanged mesh from one frame to the next has the same)."""
        cached: str | None = getattr(self, "_digest", None)
        if cached is None:
            h = hashlib.blake2b(digest_size=16)
            extra = tuple(a for a in (self.islands, self.lapped) if a is not None)
            for a in (self.positions, self.normals, self.uvs, self.muvs, self.indices, *extra):
                h.update(str(a.shape).encode())
                h.update(np.ascontiguousarray(a).tobytes())
            cached = h.hexdigest()
            self._digest = cached
        return cached

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        cached: tuple[np.ndarray, np.ndarray] | None = getattr(self, "_bounds", None)
        if cached is None:
            if len(self.positions) == 0:
                cached = np.zeros(3), np.zeros(3)
            else:
                cached = self.positions.min(axis=0), self.positions.max(axis=0)
            self._bounds = cached  # arrays are not edited once made (as digest assumes)
        return cached


def _empty() -> MeshArrays:
    z3 = np.zeros((0, 3), np.float32)
    z2 = np.zeros((0, 2), np.float32)
    return MeshArrays(z3, z3, z2, z2, np.zeros((0, 3), np.uint32), False)


def uv_layer(mesh: Any, name: str) -> Any | None:
    """The UV map strokes follow: the one named, else the active render map; None means box projection."""
    layers = mesh.uv_layers
    if len(layers) == 0:
        return None
    if name and name in layers:
        return layers[name]
    for layer in layers:
        if layer.active_render:
            return layer
    return layers.active or layers[0]


def collapsed_uv_share(positions: np.ndarray, uvs: np.ndarray, tris: np.ndarray) -> float:
    """Share of the surface area (object space) whose triangles' UV area is under COLLAPSED_UV_DENSITY times
    the mesh's mean UV area per unit area: 1 when the whole map has no area.
    """
    p = positions[tris].astype(np.float64)  # (t, 3, 3)
    area = 0.5 * np.linalg.norm(np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]), axis=1)
    q = uvs[tris].astype(np.float64)  # (t, 3, 2)
    e1, e2 = q[:, 1] - q[:, 0], q[:, 2] - q[:, 0]
    uv_area = 0.5 * np.abs(e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0])
    total = float(area.sum())
    if total <= 0.0:
        return 0.0
    density = float(uv_area.sum()) / total
    if not density > 0.0:
        return 1.0
    return float(area[uv_area < COLLAPSED_UV_DENSITY * density * area].sum()) / total


def _corner_uvs(layer: Any, n: int) -> np.ndarray:
    uv = np.empty(n * 2, np.float32)
    layer.uv.foreach_get("vector", uv)
    return uv.reshape(n, 2)


def has_lapped(mesh: Any) -> bool:
    """Whether a mesh has all the lapped patches' attributes (LAPPED_ATTRIBUTES), of their kind."""
    for name in LAPPED_ATTRIBUTES:
        attr = mesh.attributes.get(name)
        if attr is None or attr.domain != "CORNER" or attr.data_type != "FLOAT_VECTOR":
            return False
    return True


def lapped_corners(mesh: Any) -> np.ndarray | None:
    """The lapped patches' (slots, corners, 3) u, v, weight (LAPPED_ATTRIBUTES), None unless all are there."""
    if not has_lapped(mesh):
        return None
    out = np.zeros((len(LAPPED_ATTRIBUTES), len(mesh.loops), 3), np.float32)
    for k, name in enumerate(LAPPED_ATTRIBUTES):
        mesh.attributes[name].data.foreach_get("vector", out[k].reshape(-1))
    return out


def _sort_by_slot(tri_slot: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Triangle order grouping material slots, and the (slot, first, count) rows of the groups."""
    order = np.argsort(tri_slot, kind="stable")
    uniq, first, count = np.unique(tri_slot[order], return_index=True, return_counts=True)
    return order, np.stack([uniq, first, count], axis=1).astype(np.int64)


def mesh_arrays(
    mesh: Any,
    uv_map: str = "",
    modulation_uv_map: str = "",
    with_edges: bool = False,
    texture_uv_map: str = "",
    n_slots: int = 1,
) -> MeshArrays:
    """Arrays of an (evaluated) bpy Mesh; ``with_edges`` adds the edge data that lines need.

    ``texture_uv_map``: the map image textures read ("": the active render map); ``n_slots``: the object's
    material slot count (indices past it use the last slot, as Blender does).
    """
    mesh.calc_loop_triangles()
    n_tri = len(mesh.loop_triangles)
    n_corner = len(mesh.loops)
    if n_tri == 0 or n_corner == 0:
        return _empty()
    co = np.empty(len(mesh.vertices) * 3, np.float32)
    mesh.vertices.foreach_get("co", co)
    corner_vert = np.empty(n_corner, np.int32)
    mesh.loops.foreach_get("vertex_index", corner_vert)
    positions = co.reshape(-1, 3)[corner_vert]
    normals = np.empty(n_corner * 3, np.float32)
    mesh.corner_normals.foreach_get("vector", normals)
    tris = np.empty(n_tri * 3, np.int32)
    mesh.loop_triangles.foreach_get("loops", tris)
    tri_slot = np.empty(n_tri, np.int32)
    mesh.loop_triangles.foreach_get("material_index", tri_slot)
    tri_slot = np.clip(tri_slot, 0, max(n_slots - 1, 0))  # Blender draws indices past the end with the last
    order, groups = _sort_by_slot(tri_slot)
    tris = tris.reshape(-1, 3)[order]

    layer = uv_layer(mesh, uv_map)
    has_uv = layer is not None
    uvs = _corner_uvs(layer, n_corner) if has_uv else np.zeros((n_corner, 2), np.float32)
    mlayer = uv_layer(mesh, modulation_uv_map) if modulation_uv_map else layer
    muvs = uvs if mlayer is None or mlayer == layer else _corner_uvs(mlayer, n_corner)
    tlayer = uv_layer(mesh, texture_uv_map)
    tuvs = None if tlayer is None or tlayer == layer else _corner_uvs(tlayer, n_corner)
    if has_uv and collapsed_uv_share(positions, uvs, tris) > MAX_COLLAPSED_UV_SHARE:
        # Hatched as without a UV map; images still read the map (muv, tuv), as EEVEE does.
        if tlayer is not None and tlayer == layer:
            tuvs = uvs
        has_uv = False
        uvs = np.zeros((n_corner, 2), np.float32)
    slots = None
    if n_slots > 1:
        slots = np.zeros(n_corner, np.float32)
        slots[tris] = tri_slot[order][:, None]
    islands = None
    if has_uv:
        loop_total = np.empty(len(mesh.polygons), np.int32)
        mesh.polygons.foreach_get("loop_total", loop_total)
        islands = uv_islands.island_placement(corner_vert, loop_total, uvs)
    lapped = lapped_corners(mesh)
    stretched = uv_stretched_share(positions[tris], uvs[tris], STRETCH_LIMIT) if has_uv else 0.0
    return MeshArrays(
        np.ascontiguousarray(positions),
        normals.reshape(-1, 3),
        uvs,
        muvs,
        np.ascontiguousarray(tris).astype(np.uint32),
        has_uv,
        edge_data(mesh, co) if with_edges else None,
        slots,
        tuvs,
        groups,
        islands,
        lapped,
        stretched,
    )


def in_edit_mode(obj: Any) -> bool:
    """Whether a mesh object is in Edit Mode (a file saved so opens so): its evaluated mesh then keeps the
    geometry in the edit mesh, and its ``data`` reads as empty; ``to_mesh`` gives what EEVEE draws.
    """
    if getattr(obj, "mode", "OBJECT") == "EDIT":
        return True
    return bool(getattr(getattr(obj, "data", None), "is_editmode", False))


def object_arrays(
    obj: Any,
    uv_map: str = "",
    modulation_uv_map: str = "",
    with_edges: bool = False,
    texture_uv_map: str = "",
) -> MeshArrays | None:
    """Arrays of an evaluated object (modifiers, deformation, geometry nodes applied); None: no surface."""
    if obj.type not in MESHABLE:
        return None
    n_slots = max(len(obj.material_slots), 1)
    if obj.type == "MESH" and obj.data is not None and not in_edit_mode(obj):
        return mesh_arrays(obj.data, uv_map, modulation_uv_map, with_edges, texture_uv_map, n_slots)
    try:
        mesh = obj.to_mesh()
    except RuntimeError:
        return None
    try:
        if mesh is None:
            return _empty()
        return mesh_arrays(mesh, uv_map, modulation_uv_map, with_edges, texture_uv_map, n_slots)
    finally:
        obj.to_mesh_clear()


# Attribute data type -> (item property, components, dtype) for foreach_get.
_ATTR_READ = {
    "FLOAT": ("value", 1, np.float32),
    "INT": ("value", 1, np.int32),
    "INT8": ("value", 1, np.int32),
    "BOOLEAN": ("value", 1, bool),
    "FLOAT2": ("vector", 2, np.float32),
    "FLOAT_VECTOR": ("vector", 3, np.float32),
    "FLOAT_COLOR": ("color", 4, np.float32),
    "BYTE_COLOR": ("color", 4, np.float32),
    "INT16_2D": ("value", 2, np.int32),
    "INT32_2D": ("value", 2, np.int32),
    "QUATERNION": ("value", 4, np.float32),
    "FLOAT4X4": ("value", 16, np.float32),
}
# Selection and UV-editor state: stored as attributes, never drawn.
_UI_STATE = (".select", ".uv_select", ".vs.", ".es.", ".pn.")


def geometry_key(mesh: Any) -> str | None:
    """Hash of everything ``mesh_arrays`` reads from a Mesh, for keeping its arrays between frames.

    A mesh is its attributes (positions, topology, UV maps, material indices, sharp and custom normals:
    whatever armatures, shape keys, drivers, modifiers or geometry nodes changed) and its face offsets;
    normals and triangles are computed from those.  Reading them costs a fraction of building the arrays
    (the subdivided demo Suzanne: under 1 ms against 13 ms).  The UV maps' names and active flags are
    hashed too (they pick the map).  None when an attribute cannot be read (then nothing is kept).
    """
    h = hashlib.blake2b(digest_size=16)
    n_face = len(mesh.polygons)
    h.update(repr((len(mesh.vertices), len(mesh.edges), n_face, len(mesh.loops))).encode())
    try:
        offsets = np.empty(n_face, np.int32)
        mesh.polygons.foreach_get("loop_start", offsets)
        h.update(offsets.tobytes())
        for attr in mesh.attributes:
            if attr.name.startswith(_UI_STATE):
                continue
            read = _ATTR_READ.get(attr.data_type)
            if read is None:
                return None
            prop, comps, dtype = read
            values = np.empty(len(attr.data) * comps, dtype)
            if len(values):
                attr.data.foreach_get(prop, values)
            h.update(repr((attr.name, attr.domain, attr.data_type)).encode())
            h.update(values.tobytes())
    except (RuntimeError, TypeError, AttributeError):
        return None
    if getattr(mesh, "has_custom_normals", False) and "custom_normal" not in mesh.attributes:
        return None  # custom normals outside the attributes (older Blender): not in the hash
    uv = [(layer.name, layer.active_render, layer.active) for layer in mesh.uv_layers]
    h.update(repr(uv).encode())
    return h.hexdigest()


def box_uvs(positions: np.ndarray, normals: np.ndarray) -> np.ndarray:
    """CPU reference of the shader's box projection: per vertex the UV of its dominant axis plane."""
    ax = np.argmax(np.abs(normals), axis=1)
    planes = np.array([[1, 2], [0, 2], [0, 1]])
    return np.take_along_axis(positions, planes[ax], axis=1).astype(np.float32)


def make_batch(arrays: MeshArrays) -> Any | None:
    """A GPUBatch with attributes pos, nor, uv, muv, slot, tuv, island, lap0..2; None for an empty mesh."""
    if arrays.empty:
        return None
    import gpu

    fmt = gpu.types.GPUVertFormat()
    fmt.attr_add(id="pos", comp_type="F32", len=3, fetch_mode="FLOAT")
    fmt.attr_add(id="nor", comp_type="F32", len=3, fetch_mode="FLOAT")
    fmt.attr_add(id="uv", comp_type="F32", len=2, fetch_mode="FLOAT")
    fmt.attr_add(id="muv", comp_type="F32", len=2, fetch_mode="FLOAT")
    fmt.attr_add(id="slot", comp_type="F32", len=1, fetch_mode="FLOAT")
    fmt.attr_add(id="tuv", comp_type="F32", len=2, fetch_mode="FLOAT")
    fmt.attr_add(id="island", comp_type="F32", len=3, fetch_mode="FLOAT")
    for k in range(len(LAPPED_ATTRIBUTES)):
        fmt.attr_add(id=f"lap{k}", comp_type="F32", len=3, fetch_mode="FLOAT")
    vbo = gpu.types.GPUVertBuf(fmt, len(arrays.positions))
    vbo.attr_fill("pos", arrays.positions)
    vbo.attr_fill("nor", arrays.normals)
    vbo.attr_fill("uv", arrays.uvs)
    vbo.attr_fill("muv", arrays.muvs)
    n = len(arrays.positions)
    vbo.attr_fill("slot", arrays.slots if arrays.slots is not None else np.zeros(n, np.float32))
    vbo.attr_fill("tuv", arrays.texture_uvs)
    vbo.attr_fill("island", arrays.islands if arrays.islands is not None else np.zeros((n, 3), np.float32))
    lapped = arrays.lapped
    if lapped is None:
        lapped = np.zeros((len(LAPPED_ATTRIBUTES), n, 3), np.float32)
    for k, values in enumerate(lapped):
        vbo.attr_fill(f"lap{k}", values)
    ibo = gpu.types.GPUIndexBuf(type="TRIS", seq=arrays.indices)
    return gpu.types.GPUBatch(type="TRIS", buf=vbo, elem=ibo)


_DENSITY_NOTES: dict[tuple, list[str]] = {}


_STRETCH: dict[tuple, tuple[float, float]] = {}


def uv_stretch(mesh: Any, layer: Any) -> tuple[float, float]:
    """The shares of a mesh's area its UV map ``layer`` stretches past STRETCH_LIMIT (mesh_geometry's
    uv_stretched_share) and collapses (``collapsed_uv_share``); cached by the UVs' and positions' content,
    as panels redraw often.
    """
    n_loops = len(mesh.loops)
    if n_loops == 0 or len(mesh.polygons) == 0:
        return 0.0, 0.0
    uvs = _corner_uvs(layer, n_loops)
    co = np.empty(len(mesh.vertices) * 3, np.float32)
    mesh.vertices.foreach_get("co", co)
    h = hashlib.blake2b(uvs.tobytes(), digest_size=16)
    h.update(co.tobytes())
    key = (mesh.as_pointer(), layer.name, n_loops, h.digest())
    if key not in _STRETCH:
        mesh.calc_loop_triangles()
        n_tri = len(mesh.loop_triangles)
        verts = np.empty(n_tri * 3, np.int64)
        mesh.loop_triangles.foreach_get("vertices", verts)
        loops = np.empty(n_tri * 3, np.int64)
        mesh.loop_triangles.foreach_get("loops", loops)
        corners = co.reshape(-1, 3)[verts.reshape(-1, 3)]
        loops = loops.reshape(-1, 3)
        share = uv_stretched_share(corners, uvs[loops], STRETCH_LIMIT)
        tris = np.arange(3 * n_tri).reshape(-1, 3)
        collapsed = collapsed_uv_share(corners.reshape(-1, 3), uvs[loops].reshape(-1, 2), tris)
        if len(_STRETCH) > 64:
            _STRETCH.clear()
        _STRETCH[key] = (share, collapsed)
    return _STRETCH[key]


def uv_density_note(mesh: Any, layer: Any) -> list[str]:
    """Lines for the object panel when a UV island's texel density is DENSITY_NOTE times the object's
    median or more (or as many times less): strokes keep one width on screen anyway (the octaves), but do
    not run on across such an island's borders.  Cached by the UVs' content: panels redraw often.
    """
    n_loops = len(mesh.loops)
    if n_loops == 0 or len(mesh.polygons) == 0:
        return []
    uvs = _corner_uvs(layer, n_loops)
    key = (mesh.as_pointer(), layer.name, n_loops, hashlib.blake2b(uvs.tobytes(), digest_size=16).digest())
    if key not in _DENSITY_NOTES:
        n_faces = len(mesh.polygons)
        corner_vert = np.empty(n_loops, np.int32)
        mesh.loops.foreach_get("vertex_index", corner_vert)
        loop_total = np.empty(n_faces, np.int32)
        mesh.polygons.foreach_get("loop_total", loop_total)
        area = np.empty(n_faces, np.float32)
        mesh.polygons.foreach_get("area", area)
        dens = uv_islands.island_density(corner_vert, loop_total, uvs, area)
        far = max(float(dens.max()), 1.0 / max(float(dens.min()), 1e-9)) if len(dens) else 1.0
        note = []
        if far >= uv_islands.DENSITY_NOTE:
            note = [
                f"UV islands differ {far:.1f}x in texel density",
                "Strokes keep their width but break at island borders",
                "Unwrap for Hatching gives every island one density",
            ]
        if len(_DENSITY_NOTES) > 64:
            _DENSITY_NOTES.clear()
        _DENSITY_NOTES[key] = note
    return _DENSITY_NOTES[key]
