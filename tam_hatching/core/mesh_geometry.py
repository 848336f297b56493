"""Triangle-mesh geometry in numpy: validation, normals, edges, tangent frames and principal curvatures.

Everything takes vertex positions (V, 3) and triangles (F, 3) and returns arrays indexed like them. Meshes
as Blender hands them over are allowed to be untidy: non-manifold edges (any number of faces on an edge),
loose vertices (in no face) and zero-area faces give finite output, never NaN. Curvature follows
Rusinkiewicz, "Estimating Curvatures and Their Derivatives on Triangle Meshes" (3DPVT 2004): a second
fundamental form per face from the change of the vertex normals along its edges, carried into each
vertex's tangent frame and averaged there by area.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

_EPS = 1e-12
_COT_MAX = 1e3  # clamps the cotangent weight of sliver triangles, whose angles are numerically 0 or pi


def validate(positions: np.ndarray, triangles: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Positions as float64 (V, 3) and triangles as int64 (F, 3), or ValueError saying what is wrong."""
    p = np.asarray(positions)
    t = np.asarray(triangles)
    if p.ndim != 2 or p.shape[1] != 3:
        raise ValueError(f"positions must have shape (V, 3), got {p.shape}")
    if t.ndim != 2 or t.shape[1] != 3:
        raise ValueError(f"triangles must have shape (F, 3), got {t.shape}")
    if len(p) == 0 or len(t) == 0:
        raise ValueError(f"empty mesh: {len(p)} vertices, {len(t)} triangles")
    if not np.issubdtype(p.dtype, np.number) or np.iscomplexobj(p):
        raise ValueError(f"positions must be real numbers, got dtype {p.dtype}")
    if not np.issubdtype(t.dtype, np.integer):
        raise ValueError(f"triangles must be integer vertex indices, got dtype {t.dtype}")
    p = p.astype(np.float64)
    bad = ~np.isfinite(p).all(axis=1)
    if bad.any():
        raise ValueError(
            f"{int(bad.sum())} vertex positions are NaN or infinite (first: vertex {int(bad.argmax())})"
        )
    t = t.astype(np.int64)
    if t.min() < 0 or t.max() >= len(p):
        raise ValueError(
            f"triangle vertex indices must be in [0, {len(p) - 1}], got [{int(t.min())}, {int(t.max())}]"
        )
    return p, t


def _unit(v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Rows scaled to length 1 (zero rows stay zero), and the lengths."""
    n = np.linalg.norm(v, axis=-1)
    return v / np.maximum(n, _EPS)[..., None], n


def face_normals(positions: np.ndarray, triangles: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Unit face normals (F, 3) (counter-clockwise winding; zero for zero-area faces) and face areas (F,)."""
    p = positions[triangles]
    n, length = _unit(np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]))
    return n, 0.5 * length


def scatter_rows(index: np.ndarray, values: np.ndarray, n: int) -> np.ndarray:
    """Rows of values (N, k) summed into n rows by index (N,): np.add.at's result, by bincount (faster)."""
    return np.stack(
        [np.bincount(index, weights=values[:, k], minlength=n) for k in range(values.shape[1])], 1
    )


def vertex_normals(
    positions: np.ndarray, triangles: np.ndarray, normals: np.ndarray, areas: np.ndarray
) -> np.ndarray:
    """Area-weighted unit vertex normals (V, 3); +Z for vertices with no face of nonzero area."""
    w = np.repeat(normals * areas[:, None], 3, axis=0)
    out, length = _unit(scatter_rows(triangles.ravel(), w, len(positions)))
    out[length <= _EPS] = (0.0, 0.0, 1.0)
    return out


def tangent_frames(normals: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Two unit tangents (e1, e2), each (V, 3), with (e1, e2, n) right-handed, for unit normals (V, 3).

    e1 is the world axis least aligned with n, projected into the tangent plane: the frame jumps between
    neighbours where that axis changes, which the connection between frames (edge_transport) accounts for.
    """
    axis = np.zeros_like(normals)
    axis[np.arange(len(normals)), np.abs(normals).argmin(axis=1)] = 1.0
    e1, _ = _unit(axis - (axis * normals).sum(axis=1, keepdims=True) * normals)
    return e1, np.cross(normals, e1)


def mesh_edges(triangles: np.ndarray, n_vertices: int) -> tuple[np.ndarray, np.ndarray]:
    """Unique undirected edges (E, 2) with i < j (edges of repeated-vertex triangles that join a vertex to
    itself are left out), and for each triangle corner c the edge opposite it, (F, 3) indices into the edges.
    """
    a = triangles[:, [1, 2, 0]]
    b = triangles[:, [2, 0, 1]]
    lo, hi = np.minimum(a, b), np.maximum(a, b)
    key = (lo * n_vertices + hi).ravel()
    uniq, inverse = np.unique(key, return_inverse=True)
    edges = np.column_stack([uniq // n_vertices, uniq % n_vertices])
    keep = edges[:, 0] != edges[:, 1]
    remap = np.cumsum(keep) - 1
    remap[~keep] = -1
    return edges[keep], remap[inverse.reshape(-1)].reshape(triangles.shape)


def cotan_weights(
    positions: np.ndarray, triangles: np.ndarray, opposite: np.ndarray, n_edges: int
) -> np.ndarray:
    """Cotangent Laplacian weights (E,): half the sum of the cotangents of the angles facing each edge, each
    clamped to [0, _COT_MAX] so the weights stay positive on obtuse and sliver triangles; zero-area faces add
    nothing.
    """
    p = positions[triangles]
    cots = np.zeros(triangles.shape)
    for c in range(3):
        u = p[:, (c + 1) % 3] - p[:, c]
        v = p[:, (c + 2) % 3] - p[:, c]
        cross = np.linalg.norm(np.cross(u, v), axis=1)
        dot = (u * v).sum(axis=1)
        ok = cross > _EPS * np.maximum((u * u).sum(axis=1) + (v * v).sum(axis=1), _EPS)
        cots[:, c] = np.where(ok, np.clip(dot / np.where(ok, cross, 1.0), 0.0, _COT_MAX), 0.0)
    valid = opposite >= 0
    return 0.5 * np.bincount(opposite[valid], weights=cots[valid], minlength=n_edges)


def vertex_areas(triangles: np.ndarray, areas: np.ndarray, n_vertices: int) -> np.ndarray:
    """A third of the area of each face on a vertex, summed (V,): the lumped mass of the vertex."""
    return np.bincount(triangles.ravel(), weights=np.repeat(areas / 3.0, 3), minlength=n_vertices)


@dataclass(frozen=True)
class Curvature:
    """Principal curvatures per vertex (1 / mesh units; signed, positive where the surface bends away from
    its normal, as a sphere with outward normals) and their unit tangent directions (V, 3).

    `major` is the curvature of larger magnitude, `minor` the other; the directions are lines (sign
    arbitrary), perpendicular, in the vertex's tangent plane. Where curvature is isotropic (a sphere, a
    plane) the directions are arbitrary.
    """

    major: np.ndarray  # (V,) float64
    minor: np.ndarray  # (V,) float64
    major_direction: np.ndarray  # (V, 3) float64
    minor_direction: np.ndarray  # (V, 3) float64
    major_angle: np.ndarray  # (V,) float64: the major direction's angle from e1 towards e2 (radians)


def uv_stretched_share(corner_positions: np.ndarray, corner_uvs: np.ndarray, limit: float) -> float:
    """The share of a mesh's area whose UV map stretches more than ``limit`` times one way than the other
    (or collapses: zero UV area on a face of some area): triangles' corners (T, 3, 3) and UVs (T, 3, 2).
    """
    p = np.asarray(corner_positions, np.float64).reshape(-1, 3, 3)
    u = np.asarray(corner_uvs, np.float64).reshape(-1, 3, 2)
    e1, e2 = p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]
    x, len1 = _unit(e1)
    n, twice_area = _unit(np.cross(e1, e2))
    y = np.cross(n, x)
    # The map from the face's own plane (x, y) to UV: J = D P^-1, P the edges in the plane, D in UV.
    px, py = len1, np.einsum("ij,ij->i", e2, x)
    qy = np.einsum("ij,ij->i", e2, y)  # e1 = (px, 0), e2 = (py, qy)
    d1, d2 = u[:, 1] - u[:, 0], u[:, 2] - u[:, 0]
    ok = (
        (twice_area > _EPS * max(float(twice_area.max(initial=0.0)), _EPS))
        & (px > _EPS)
        & (np.abs(qy) > _EPS)
    )
    if not ok.any():
        return 0.0
    px, py, qy, d1, d2, area = px[ok], py[ok], qy[ok], d1[ok], d2[ok], twice_area[ok]
    j0 = d1 / px[:, None]  # J's first column
    j1 = (d2 - py[:, None] * j0) / qy[:, None]  # and second
    frob = (j0**2).sum(axis=1) + (j1**2).sum(axis=1)
    det = np.abs(j0[:, 0] * j1[:, 1] - j0[:, 1] * j1[:, 0])
    root = np.sqrt(np.maximum(frob**2 - 4.0 * det**2, 0.0))
    big, small = np.sqrt((frob + root) / 2.0), np.sqrt(np.maximum(frob - root, 0.0) / 2.0)
    stretched = small * limit < big  # collapsed UVs too (small 0)
    return float(area[stretched].sum() / area.sum())


def split_creases(
    positions: np.ndarray, triangles: np.ndarray, angle: float, hard: np.ndarray | None = None
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The mesh cut along its creases: (positions (V', 3), triangles (F, 3), each new vertex's original).

    An edge is a crease where its two faces' normals are more than ``angle`` radians apart and, given
    ``hard`` ((F, 3) bool: triangle edge k, from corner k to k + 1, may be cut), one of its two triangle
    edges is hard; an edge of other than two faces is always one. A vertex on creases becomes one vertex
    per fan of its faces between them (the corners of two faces across a smooth edge stay joined).
    Triangles keep their order, so anything per triangle corner made on the cut mesh holds for the whole
    one. Input as ``validate`` takes it.
    """
    p, t = validate(positions, triangles)
    if hard is not None and np.shape(hard) != t.shape:
        raise ValueError(f"hard must have the triangles' shape {t.shape}, got {np.shape(hard)}")
    n_f = len(t)
    fn, _ = face_normals(p, t)
    # Each triangle's edge k joins corner k to corner k + 1.
    a, b = t, t[:, [1, 2, 0]]
    lo, hi = np.minimum(a, b).ravel(), np.maximum(a, b).ravel()
    key = lo * len(p) + hi
    order = np.argsort(key, kind="stable")
    sk = key[order]
    start = np.concatenate([[True], sk[1:] != sk[:-1]])
    group = np.cumsum(start) - 1
    count = np.bincount(group)[group]
    first = order[np.flatnonzero(start)][group]  # the group's first half-edge, per sorted half-edge
    # Pairs of half-edges on edges of exactly two faces, the second of each against the first.
    pair = (count == 2) & ~start
    h1, h2 = first[pair], order[pair]
    f1, f2 = h1 // 3, h2 // 3
    smooth = np.einsum("ij,ij->i", fn[f1], fn[f2]) >= np.cos(angle)
    if hard is not None:
        cut = np.asarray(hard, bool).ravel()
        smooth |= ~(cut[h1] | cut[h2])
    h1, h2, f1, f2 = h1[smooth], h2[smooth], f1[smooth], f2[smooth]
    # Join the two faces' corners at each end of a smooth edge: corner (f, k) is 3 f + k.
    corner_of = np.full((n_f, 3), -1, np.int64)
    corner_of[:] = np.arange(3 * n_f).reshape(n_f, 3)
    ends = []
    for h, f in ((h1, f1), (h2, f2)):
        k = h % 3
        ends.append((corner_of[f, k], corner_of[f, (k + 1) % 3], t[f, k]))
    (c1a, c1b, v1a), (c2a, c2b, _v2a) = ends
    # The two half-edges run opposite ways on a consistently wound mesh, the same way otherwise.
    same = v1a == t[f2, h2 % 3]
    left = np.concatenate([c1a, c1b])
    right = np.concatenate([np.where(same, c2a, c2b), np.where(same, c2b, c2a)])
    label = np.arange(3 * n_f)
    while True:  # connected components of the corners: minimum labels, with pointer jumping
        m = np.minimum(label[left], label[right])
        new = label.copy()
        np.minimum.at(new, left, m)
        np.minimum.at(new, right, m)
        new = new[new]
        if np.array_equal(new, label):
            break
        label = new
    uniq, inverse = np.unique(label, return_inverse=True)
    original = t.ravel()[uniq]
    return p[original], inverse.reshape(n_f, 3).astype(np.int64), original


@dataclass(frozen=True)
class MeshGeometry:
    """What the direction field and the lapped patches need of a mesh, computed once.

    Lengths in mesh units; edges (E, 2) with i < j; `edge_weight` the clamped cotangent weights (E,);
    frames (e1, e2, normal) per vertex; `vertex_area` a third of the incident faces' areas (zero for loose
    vertices).
    """

    positions: np.ndarray  # (V, 3)
    triangles: np.ndarray  # (F, 3) int64
    face_normal: np.ndarray  # (F, 3)
    face_area: np.ndarray  # (F,)
    normal: np.ndarray  # (V, 3)
    e1: np.ndarray  # (V, 3)
    e2: np.ndarray  # (V, 3)
    vertex_area: np.ndarray  # (V,)
    edges: np.ndarray  # (E, 2)
    edge_weight: np.ndarray  # (E,)
    diagonal: float  # length of the bounding box's diagonal

    @classmethod
    def of(cls, positions: np.ndarray, triangles: np.ndarray) -> MeshGeometry:
        """Validate (ValueError on bad input) and compute."""
        p, t = validate(positions, triangles)
        fn, fa = face_normals(p, t)
        vn = vertex_normals(p, t, fn, fa)
        e1, e2 = tangent_frames(vn)
        edges, opposite = mesh_edges(t, len(p))
        used = np.unique(t)
        diag = float(np.linalg.norm(p[used].max(axis=0) - p[used].min(axis=0)))
        return cls(
            positions=p,
            triangles=t,
            face_normal=fn,
            face_area=fa,
            normal=vn,
            e1=e1,
            e2=e2,
            vertex_area=vertex_areas(t, fa, len(p)),
            edges=edges,
            edge_weight=cotan_weights(p, t, opposite, len(edges)),
            diagonal=diag if diag > 0 else 1.0,
        )

    def curvature(self) -> Curvature:
        """Principal curvatures and directions per vertex (Rusinkiewicz 2004); zero on loose vertices."""
        return principal_curvatures(self)


def _rotate_onto(x: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Rows of x rotated by the rotations taking unit a onto unit b (all (N, 3)); nearly opposite a and b
    leave x as it is (the face is folded over against the vertex normal: no meaningful rotation).
    """
    k = np.cross(a, b)
    c = (a * b).sum(axis=1, keepdims=True)
    kx = np.cross(k, x)
    scale = np.where(c > -0.99, 1.0 / np.maximum(1.0 + c, 1e-2), 0.0)
    return np.where(c > -0.99, x + kx + np.cross(k, kx) * scale, x)


def principal_curvatures(geo: MeshGeometry) -> Curvature:
    """Principal curvatures per vertex from per-face second fundamental forms (Rusinkiewicz 2004)."""
    p, t, vn = geo.positions, geo.triangles, geo.normal
    tf, _ = _unit(p[t[:, 1]] - p[t[:, 0]])
    bf = np.cross(geo.face_normal, tf)
    # Least squares per face for II = [[l, m], [m, n]] from II (e . t, e . b) = (dn . t, dn . b) on its edges.
    ata = np.zeros((len(t), 3, 3))
    atb = np.zeros((len(t), 3))
    for c in range(3):
        i, j = t[:, (c + 1) % 3], t[:, (c + 2) % 3]
        e, dn = p[j] - p[i], vn[j] - vn[i]
        eu, ev = (e * tf).sum(axis=1), (e * bf).sum(axis=1)
        nu, nv = (dn * tf).sum(axis=1), (dn * bf).sum(axis=1)
        for row, rhs in (((eu, ev, 0 * eu), nu), ((0 * eu, eu, ev), nv)):
            r = np.stack(row, axis=1)
            ata += r[:, :, None] * r[:, None, :]
            atb += r * rhs[:, None]
    trace = np.trace(ata, axis1=1, axis2=2)
    ok = (geo.face_area > _EPS * geo.diagonal**2) & (trace > _EPS)
    ata[~ok] = np.eye(3)
    atb[~ok] = 0.0
    # A relative ridge keeps nearly singular faces (two edges parallel in the solve) finite.
    ata += (1e-9 * trace)[:, None, None] * np.eye(3)
    sol = np.linalg.solve(ata, atb[:, :, None])[:, :, 0]
    fw = np.where(ok, geo.face_area, 0.0)

    n_v = len(p)
    acc = np.zeros((n_v, 3))
    wsum = np.zeros(n_v)
    for c in range(3):
        v = t[:, c]
        u1 = _rotate_onto(geo.e1[v], vn[v], geo.face_normal)
        u2 = _rotate_onto(geo.e2[v], vn[v], geo.face_normal)
        a0, a1 = (u1 * tf).sum(axis=1), (u1 * bf).sum(axis=1)
        c0, c1 = (u2 * tf).sum(axis=1), (u2 * bf).sum(axis=1)
        f_l, f_m, f_n = sol[:, 0], sol[:, 1], sol[:, 2]
        comp = np.stack(
            [
                f_l * a0 * a0 + 2 * f_m * a0 * a1 + f_n * a1 * a1,
                f_l * a0 * c0 + f_m * (a0 * c1 + a1 * c0) + f_n * a1 * c1,
                f_l * c0 * c0 + 2 * f_m * c0 * c1 + f_n * c1 * c1,
            ],
            axis=1,
        )
        acc += scatter_rows(v, comp * fw[:, None], n_v)
        wsum += np.bincount(v, weights=fw, minlength=n_v)
    acc /= np.maximum(wsum, _EPS)[:, None]
    a, b, cc = acc[:, 0], acc[:, 1], acc[:, 2]
    mean = 0.5 * (a + cc)
    rad = np.hypot(0.5 * (a - cc), b)
    k_hi, k_lo = mean + rad, mean - rad
    theta = 0.5 * np.arctan2(2 * b, a - cc)  # direction of k_hi
    hi_major = np.abs(k_hi) >= np.abs(k_lo)
    major_angle = np.where(hi_major, theta, theta + 0.5 * np.pi)
    d1 = np.cos(major_angle)[:, None] * geo.e1 + np.sin(major_angle)[:, None] * geo.e2
    return Curvature(
        major=np.where(hi_major, k_hi, k_lo),
        minor=np.where(hi_major, k_lo, k_hi),
        major_direction=d1,
        minor_direction=np.cross(vn, d1),
        major_angle=major_angle,
    )
