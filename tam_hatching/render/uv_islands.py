"""UV islands of a mesh and a random tile placement per island (plain numpy; no bpy).

An island is a set of faces joined through edges whose two corners on either side have the same UV
coordinates, so strokes run on across those edges. Each island gets its own random offset in stroke
space (in tiles) and a turn of 0 or 180 degrees, which keeps stroke directions; the shader applies them
with the repetition breaking on (hatch_frag.glsl). Computed from the evaluated mesh's arrays, never
stored in the mesh, and cached by the arrays' content, so an unchanged mesh is done once.
"""

from __future__ import annotations

import hashlib
from collections import OrderedDict

import numpy as np

# Offsets span this many tiles: the patches (about 2 tiles across) differ between islands too.
ISLAND_SPAN = 16.0
# UVs closer than this (in UV units) are the same point: the join of two faces along an edge.
UV_QUANTUM = 1.0 / (1 << 16)
_SEED = 0x7A11
_CACHE: OrderedDict[str, np.ndarray] = OrderedDict()
_CACHE_SIZE = 64


def face_islands(corner_vert: np.ndarray, loop_total: np.ndarray, uvs: np.ndarray) -> np.ndarray:
    """(n_faces,) island index of each face, numbered by the island's first face (0, 1, ...)."""
    n_faces = len(loop_total)
    n = len(corner_vert)
    if n_faces == 0 or n == 0:
        return np.zeros(n_faces, np.int64)
    start = np.concatenate([[0], np.cumsum(loop_total)[:-1]]).astype(np.int64)
    face = np.repeat(np.arange(n_faces, dtype=np.int64), loop_total)
    nxt = np.arange(1, n + 1, dtype=np.int64)
    last = start + loop_total.astype(np.int64) - 1
    nxt[last] = start
    uv_f = np.nan_to_num(np.asarray(uvs, np.float64), nan=0.0, posinf=0.0, neginf=0.0)
    q = np.round(np.clip(uv_f, -1e9, 1e9) / UV_QUANTUM).astype(np.int64)
    a, b = corner_vert.astype(np.int64), corner_vert[nxt].astype(np.int64)
    qa, qb = q, q[nxt]
    swap = a > b
    a, b = np.where(swap, b, a), np.where(swap, a, b)
    qa, qb = np.where(swap[:, None], qb, qa), np.where(swap[:, None], qa, qb)
    uv = np.column_stack([qa, qb])
    # Sort by the edge, then by a hash of its UVs (sorting on one or two int64 keys is fast), and join
    # neighbours in that order whose edge and UVs are exactly equal.
    edge = a * (int(corner_vert.max()) + 1) + b
    mix = (uv * np.array([0x9E3779B1, 0x85EBCA77, 0xC2B2AE3D, 0x27D4EB2F], np.int64)).sum(axis=1)
    order = np.lexsort((mix, edge))
    e, u = edge[order], uv[order]
    same = (e[1:] == e[:-1]) & np.all(u[1:] == u[:-1], axis=1)
    f0, f1 = face[order][:-1][same], face[order][1:][same]
    return _components(n_faces, f0, f1)


def _components(n: int, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Connected components of n nodes joined by the pairs (a, b): label = smallest node, renumbered."""
    label = np.arange(n, dtype=np.int64)
    while True:
        la, lb = label[a], label[b]
        if np.array_equal(la, lb):
            break
        # Hook the larger root under the smaller, then jump pointers until every node names its root.
        np.minimum.at(label, np.maximum(la, lb), np.minimum(la, lb))
        while True:
            nl = label[label]
            if np.array_equal(nl, label):
                break
            label = nl
    _, inverse = np.unique(label, return_inverse=True)
    return inverse.astype(np.int64)


def island_placement(corner_vert: np.ndarray, loop_total: np.ndarray, uvs: np.ndarray) -> np.ndarray:
    """(n_corners, 3) float32 per face corner: the island's tile offset u, v (tiles) and turn (+1 or -1)."""
    h = hashlib.blake2b(digest_size=16)
    for arr in (corner_vert, loop_total, uvs):
        arr = np.ascontiguousarray(arr)
        h.update(f"{arr.dtype}{arr.shape}".encode())
        h.update(arr.tobytes())
    key = h.hexdigest()
    hit = _CACHE.get(key)
    if hit is not None:
        _CACHE.move_to_end(key)
        return hit
    islands = face_islands(corner_vert, loop_total, uvs)
    k = int(islands.max()) + 1 if len(islands) else 0
    r = np.random.default_rng(_SEED).random((k, 3))
    per_island = np.column_stack([r[:, :2] * ISLAND_SPAN, np.where(r[:, 2] < 0.5, -1.0, 1.0)])
    out = per_island[np.repeat(islands, loop_total)].astype(np.float32)
    _CACHE[key] = out
    if len(_CACHE) > _CACHE_SIZE:
        _CACHE.popitem(last=False)
    return out


# An island this many times denser or sparser than the object's median (texels per unit length) is noted.
DENSITY_NOTE = 2.0


def island_density(
    corner_vert: np.ndarray, loop_total: np.ndarray, uvs: np.ndarray, face_area: np.ndarray
) -> np.ndarray:
    """(n_islands,) each UV island's texel density relative to the object's median: sqrt(UV area / surface
    area) over the island, divided by the area-weighted median of all islands (1 = as dense as most of the
    surface).  Islands of no area read 1.
    """
    n_faces = len(loop_total)
    if n_faces == 0:
        return np.ones(0)
    islands = face_islands(corner_vert, loop_total, uvs)
    start = np.concatenate([[0], np.cumsum(loop_total)[:-1]]).astype(np.int64)
    uv = np.nan_to_num(np.asarray(uvs, np.float64), nan=0.0, posinf=0.0, neginf=0.0)
    nxt = np.arange(1, len(uv) + 1)
    nxt[start + loop_total - 1] = start
    face = np.repeat(np.arange(n_faces), loop_total)
    cross = uv[:, 0] * uv[nxt, 1] - uv[nxt, 0] * uv[:, 1]  # the shoelace formula, face by face
    uv_area = np.abs(np.bincount(face, cross, n_faces)) / 2
    k = int(islands.max()) + 1
    a_uv = np.bincount(islands, uv_area, k)
    a_3d = np.bincount(islands, np.asarray(face_area, np.float64), k)
    ok = (a_uv > 0) & (a_3d > 0)
    if not ok.any():
        return np.ones(k)
    dens = np.sqrt(a_uv[ok] / a_3d[ok])
    order = np.argsort(dens)
    cum = np.cumsum(a_3d[ok][order])
    median = dens[order][np.searchsorted(cum, cum[-1] / 2)]
    out = np.ones(k)
    out[ok] = dens / median
    return out
