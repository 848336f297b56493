"""Evaluated objects -> vertex arrays -> GPU batches.

One vertex per face corner (UVs and split normals are per corner), triangles from ``loop_triangles``.
Attributes: ``pos`` and ``nor`` in object space, ``uv`` (the hatching UV map) and ``muv`` (the modulation
image's UV map).  Without a UV map ``has_uv`` is False and the shader uses a box projection of the object
coordinates.  Array extraction needs bpy data but no GPU; ``make_batch`` needs a GPU context.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

# Object types Blender can turn into a mesh (to_mesh): drawn as surfaces.
MESHABLE = {"MESH", "CURVE", "SURFACE", "FONT", "META"}


@dataclass
class MeshArrays:
    positions: np.ndarray  # (n, 3) float32, object space, one per corner
    normals: np.ndarray  # (n, 3) float32, object space (split normals: smooth, flat, sharp edges)
    uvs: np.ndarray  # (n, 2) float32 (zeros when has_uv is False)
    muvs: np.ndarray  # (n, 2) float32 modulation UVs (copy of uvs unless a map is named)
    indices: np.ndarray  # (t, 3) uint32
    has_uv: bool
    edges: np.ndarray | None = None  # (e, 2) uint32 vertex indices of feature edges (filled by lines.py)

    @property
    def empty(self) -> bool:
        return len(self.indices) == 0

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        if len(self.positions) == 0:
            return np.zeros(3), np.zeros(3)
        return self.positions.min(axis=0), self.positions.max(axis=0)


def _empty() -> MeshArrays:
    z3 = np.zeros((0, 3), np.float32)
    z2 = np.zeros((0, 2), np.float32)
    return MeshArrays(z3, z3, z2, z2, np.zeros((0, 3), np.uint32), False)


def _uv_layer(mesh: Any, name: str) -> Any | None:
    layers = mesh.uv_layers
    if len(layers) == 0:
        return None
    if name and name in layers:
        return layers[name]
    for layer in layers:
        if layer.active_render:
            return layer
    return layers.active or layers[0]


def _corner_uvs(layer: Any, n: int) -> np.ndarray:
    uv = np.empty(n * 2, np.float32)
    layer.uv.foreach_get("vector", uv)
    return uv.reshape(n, 2)


def mesh_arrays(mesh: Any, uv_map: str = "", modulation_uv_map: str = "") -> MeshArrays:
    """Arrays of an (evaluated) bpy Mesh."""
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

    layer = _uv_layer(mesh, uv_map)
    has_uv = layer is not None
    uvs = _corner_uvs(layer, n_corner) if has_uv else np.zeros((n_corner, 2), np.float32)
    mlayer = _uv_layer(mesh, modulation_uv_map) if modulation_uv_map else layer
    muvs = uvs if mlayer is None or mlayer == layer else _corner_uvs(mlayer, n_corner)
    return MeshArrays(
        np.ascontiguousarray(positions),
        normals.reshape(-1, 3),
        uvs,
        muvs,
        tris.reshape(-1, 3).astype(np.uint32),
        has_uv,
    )


def object_arrays(obj: Any, uv_map: str = "", modulation_uv_map: str = "") -> MeshArrays | None:
    """Arrays of an evaluated object (modifiers, deformation, geometry nodes applied); None: no surface."""
    if obj.type not in MESHABLE:
        return None
    if obj.type == "MESH" and obj.data is not None:
        return mesh_arrays(obj.data, uv_map, modulation_uv_map)
    try:
        mesh = obj.to_mesh()
    except RuntimeError:
        return None
    try:
        return _empty() if mesh is None else mesh_arrays(mesh, uv_map, modulation_uv_map)
    finally:
        obj.to_mesh_clear()


def box_uvs(positions: np.ndarray, normals: np.ndarray) -> np.ndarray:
    """CPU reference of the shader's box projection: per vertex the UV of its dominant axis plane."""
    ax = np.argmax(np.abs(normals), axis=1)
    planes = np.array([[1, 2], [0, 2], [0, 1]])
    return np.take_along_axis(positions, planes[ax], axis=1).astype(np.float32)


def make_batch(arrays: MeshArrays) -> Any | None:
    """A GPUBatch with attributes pos, nor, uv, muv; None for an empty mesh."""
    if arrays.empty:
        return None
    import gpu

    fmt = gpu.types.GPUVertFormat()
    fmt.attr_add(id="pos", comp_type="F32", len=3, fetch_mode="FLOAT")
    fmt.attr_add(id="nor", comp_type="F32", len=3, fetch_mode="FLOAT")
    fmt.attr_add(id="uv", comp_type="F32", len=2, fetch_mode="FLOAT")
    fmt.attr_add(id="muv", comp_type="F32", len=2, fetch_mode="FLOAT")
    vbo = gpu.types.GPUVertBuf(fmt, len(arrays.positions))
    vbo.attr_fill("pos", arrays.positions)
    vbo.attr_fill("nor", arrays.normals)
    vbo.attr_fill("uv", arrays.uvs)
    vbo.attr_fill("muv", arrays.muvs)
    ibo = gpu.types.GPUIndexBuf(type="TRIS", seq=arrays.indices)
    return gpu.types.GPUBatch(type="TRIS", buf=vbo, elem=ibo)
