"""Lapped patches: a form-following texture parameterization made of small overlapping patches.

After Praun, Finkelstein and Hoppe, "Lapped Textures" (SIGGRAPH 2000), as Praun et al. "Real-Time Hatching"
(2001) used it for hatching, with the parts done the way a numpy pipeline does them fast:

- Seeds about `spacing` apart (mesh units): one vertex per cell of a grid over the bounding box, then more
  seeds (the vertex farthest from the seeds so far, per cell) where the patches leave vertices with little
  cover, and last every vertex still outside all splotches, so every vertex of a triangle has some.
- Patches grown from all seeds at once over the edge graph (shortest edge paths, a label-correcting
  search on (patch, vertex) pairs), out to the splotch's largest radius and one ring more, so that every
  face touching a vertex the splotch covers lies wholly in the patch.
- Coordinates per patch: integrated along the growth's shortest-path tree from the field's direction
  (sign, or quarter turn for a cross field, chosen to agree with the tree parent), much as a discrete
  exponential map (Schmidt, Grimm, Wyvill, "Interactive Decal Compositing with Discrete Exponential
  Maps", SIGGRAPH 2006) but in the field's frame: grad u runs along the field rotated by the stroke
  angle, grad v across it, s tiles per mesh unit. Optionally (`iterations` > 0) refined by block
  conjugate gradients on the least-squares problem sum over the patch's faces of w * area *
  (|grad u - s a|^2 + |grad v - s b|^2), w the faces' splotch alpha, a and b the targets above. The
  least squares lowers that energy (unweighted: 17x in 20 steps on a bumpy sphere) by spreading the misfit of
  the tree's cuts over the patch, which leaves more of the visible triangles off the field than the
  tree integration does (share-weighted triangles more than 20 deg or 30 % off: 7 % without, 9 to 11 %
  with 5 to 40 steps), so it is off by default; but rendered, its strokes are the more orderly (the
  engine's patches take 10 steps: render/unwrap.py). Only the face pairs kept in a slot are refined (where
  the patch shows), chosen by the splotches before it. Each patch is shifted by its own random tile offset.
- A splotch mask per patch: 1 inside, falling smoothly to 0 at a radius (geodesic, along edges) that
  wobbles with the angle around the seed, so borders are irregular, not circles.
- The patches are layered in a random order, as the paper pastes them, each over those below with its mask
  as alpha; a patch's share at a vertex is its alpha times the transparency of those above it.

Per-vertex attributes would interpolate a patch's coordinates across a triangle into a vertex where that
patch has none, so the output is per face corner: every triangle keeps the K patches that hold all three
of its corners and have the largest shares on it, and stores at each corner those patches' coordinates and
their shares there renormalised to sum to 1. Across the triangle each slot then interpolates coordinates of
one patch (a linear map of the surface) and the weights still sum to 1. Triangles of one polygon (`polygons`)
choose together, so a loop (face corner) of a quad or n-gon has one value for both of its triangles.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .direction_field import DirectionField
from .mesh_geometry import MeshGeometry

_NOISE_HARMONICS = np.array([1.0, 0.5, 0.25])  # amplitudes of the splotch radius' wobble around the seed
_SEED_CELL = 1.0  # the seed grid's cell, a fraction of the spacing
_RADIUS = 0.8  # the splotch's radius, a fraction of the spacing
DELTA = 2.0  # the distance band expanded at a time, in median edge lengths
_SEED_ROUNDS = 4  # rounds of seeding where the cover is thin, before seeding every vertex left uncovered


@dataclass(frozen=True)
class LappedPatches:
    """The patches' texture coordinates and blend weights per triangle corner.

    corner_uv (F, 3, K, 2) float32: at corner c of triangle f, slot k's tile coordinates (u along the
    stroke direction's counterpart in the tile, tiles_per_unit tiles per mesh unit; the TAM repeats with
    period 1). corner_weight (F, 3, K) float32: the slots' shares at the corner, >= 0, summing to 1 (unused
    slots 0). face_patch (F, K) int32: each slot's patch (-1 unused). seeds (P,) int64: each patch's seed
    vertex. The pair arrays describe every (patch, vertex) membership: its patch, vertex, coordinates, mask
    alpha and share (alpha times the transparency of the patches layered above).
    """

    corner_uv: np.ndarray
    corner_weight: np.ndarray
    face_patch: np.ndarray
    seeds: np.ndarray
    pair_patch: np.ndarray  # (N,) int64
    pair_vertex: np.ndarray  # (N,) int64
    pair_uv: np.ndarray  # (N, 2) float64
    pair_alpha: np.ndarray  # (N,) float64
    pair_share: np.ndarray  # (N,) float64
    tiles_per_unit: float
    spacing: float


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Row-wise cross product (np.cross is slow on many short rows)."""
    return np.stack(
        [
            a[:, 1] * b[:, 2] - a[:, 2] * b[:, 1],
            a[:, 2] * b[:, 0] - a[:, 0] * b[:, 2],
            a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0],
        ],
        axis=1,
    )


def _unit(v: np.ndarray) -> np.ndarray:
    n = np.linalg.norm(v, axis=1, keepdims=True)
    out: np.ndarray = v / np.maximum(n, 1e-300)
    return out


class _Grower:
    """Shortest edge-path growth of many patches at once, carrying each pair's aligned field direction and
    coordinates along the path tree.
    """

    def __init__(self, geo: MeshGeometry, field: DirectionField, scale: float, stroke_angle: float) -> None:
        e = geo.edges
        src = np.concatenate([e[:, 0], e[:, 1]])
        dst = np.concatenate([e[:, 1], e[:, 0]])
        order = np.argsort(src, kind="stable")
        self.dst = dst[order]
        self.src = src[order]
        self.length = np.linalg.norm(geo.positions[self.dst] - geo.positions[self.src], axis=1)
        self.deg = np.bincount(src, minlength=len(geo.positions))
        self.ptr = np.concatenate([[0], np.cumsum(self.deg)])
        self.geo = geo
        self.dirs = field.direction
        self.perp = _cross(geo.normal, field.direction)
        self.cross_field = field.symmetry == 4
        self.scale = scale
        self.cos, self.sin = np.cos(stroke_angle), np.sin(stroke_angle)
        self.delta = float(np.median(self.length)) * DELTA if len(self.length) else 1.0

    def _expand(self, vertex: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """For each entry's vertex, its outgoing half-edges: (entry index, half-edge index) pairs."""
        counts = self.deg[vertex]
        rep = np.repeat(np.arange(len(vertex)), counts)
        start = np.repeat(self.ptr[vertex] - (np.cumsum(counts) - counts), counts)
        return rep, start + np.arange(len(rep))

    def _step(
        self, t_from: np.ndarray, uv_from: np.ndarray, v_from: np.ndarray, v_to: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """The field direction at v_to aligned with t_from (its representative nearest), and the
        coordinates at v_to from those at v_from, integrated along the edge.
        """
        d, q = self.dirs[v_to], self.perp[v_to]
        dd = (d * t_from).sum(axis=1)
        if self.cross_field:
            dq = (q * t_from).sum(axis=1)
            use_q = np.abs(dq) > np.abs(dd)
            d = np.where(use_q[:, None], q, d)
            dd = np.where(use_q, dq, dd)
        t_to = d * np.where(dd < 0, -1.0, 1.0)[:, None]
        geo = self.geo
        t = _unit(t_from + t_to)
        n = _unit(geo.normal[v_from] + geo.normal[v_to])
        e = geo.positions[v_to] - geo.positions[v_from]
        a = (t * e).sum(axis=1)
        b = (_cross(n, t) * e).sum(axis=1)
        du = self.scale * (self.cos * a - self.sin * b)
        dv = self.scale * (self.sin * a + self.cos * b)
        return t_to, uv_from + np.column_stack([du, dv])

    def grow(self, seeds: np.ndarray, radius: float) -> dict[str, np.ndarray]:
        """(patch, vertex) pairs within radius of each seed along edges, plus one ring more.

        Pairs are expanded in order of distance, a band `delta` (about an edge) wide at a time, so that few
        are expanded again on finding a shorter path, as a ring-by-ring search does. The pairs' arrays have
        room to grow into (doubled when full), so a step costs what it finds, not what was found before.
        """
        nv = len(self.geo.positions)
        n = len(seeds)
        buf = _Pairs(n)
        buf.append(
            np.arange(n, dtype=np.int64),
            seeds.astype(np.int64),
            np.zeros(n),
            self.dirs[seeds],
            np.zeros((n, 2)),
        )
        skeys, sidx = buf.patch[:n] * nv + buf.vertex[:n], np.arange(n)  # sorted: patch ascending
        delta = self.delta
        extra_ring = False
        while True:
            size = buf.size
            patch, vertex, dist, tdir, uv, pending = buf.views()
            if extra_ring:
                frontier = np.arange(size)
            else:
                waiting = np.flatnonzero(pending)
                if len(waiting) == 0:
                    extra_ring = True
                    continue
                near = dist[waiting]
                frontier = waiting[near <= near.min() + delta]  # the nearest at least
                pending[frontier] = False
            rep, he = self._expand(vertex[frontier])
            src_entry = frontier[rep]
            cd = dist[src_entry] + self.length[he]
            if not extra_ring:
                ok = cd < radius
                src_entry, he, cd = src_entry[ok], he[ok], cd[ok]
            ck = patch[src_entry] * nv + self.dst[he]
            # Drop what cannot improve a pair found already, then keep the shortest of each new pair.
            pos = np.minimum(np.searchsorted(skeys, ck), len(skeys) - 1)
            exists = skeys[pos] == ck
            tab = sidx[pos]
            if extra_ring:
                keep = ~exists
            else:
                keep = ~exists | (cd < dist[tab] * (1 - 1e-12))
            sel = np.flatnonzero(keep)[_shortest_per_key(ck[keep], cd[keep])]
            ck, cd, src_entry, he, tab, exists = (a[sel] for a in (ck, cd, src_entry, he, tab, exists))
            new, better = ~exists, exists
            t_new, uv_new = self._step(tdir[src_entry], uv[src_entry], vertex[src_entry], self.dst[he])
            upd = tab[better]
            dist[upd] = cd[better]
            tdir[upd] = t_new[better]
            uv[upd] = uv_new[better]
            pending[upd] = True
            k_new = int(new.sum())
            buf.append(patch[src_entry[new]], self.dst[he[new]], cd[new], t_new[new], uv_new[new])
            ins = np.searchsorted(skeys, ck[new])
            skeys = np.insert(skeys, ins, ck[new])
            sidx = np.insert(sidx, ins, size + np.arange(k_new))
            if extra_ring:
                break
        patch, vertex, dist, tdir, uv, _ = buf.views()
        return {"patch": patch, "vertex": vertex, "dist": dist, "t": tdir, "uv": uv}


class _Pairs:
    """The growth's (patch, vertex) pairs in arrays with spare room at the end."""

    def __init__(self, capacity: int) -> None:
        self.size = 0
        self._alloc(max(capacity, 1024))

    def _alloc(self, cap: int) -> None:
        old = None if self.size == 0 else self.views()
        self.patch = np.empty(cap, np.int64)
        self.vertex = np.empty(cap, np.int64)
        self.dist = np.empty(cap)
        self.tdir = np.empty((cap, 3))
        self.uv = np.empty((cap, 2))
        self.pending = np.zeros(cap, bool)
        if old is not None:
            for dst, src in zip(self._arrays(), old, strict=True):
                dst[: self.size] = src

    def _arrays(self) -> tuple[np.ndarray, ...]:
        return self.patch, self.vertex, self.dist, self.tdir, self.uv, self.pending

    def views(self) -> tuple[np.ndarray, ...]:
        """patch, vertex, dist, tdir, uv and pending of the pairs so far (views: writes go through)."""
        return tuple(a[: self.size] for a in self._arrays())

    def append(
        self, patch: np.ndarray, vertex: np.ndarray, dist: np.ndarray, tdir: np.ndarray, uv: np.ndarray
    ) -> None:
        n, k = self.size, len(patch)
        if n + k > len(self.patch):
            self._alloc(2 * (n + k))
        for a, values in zip(self._arrays(), (patch, vertex, dist, tdir, uv, True), strict=True):
            a[n : n + k] = values
        self.size = n + k


def _shortest_per_key(key: np.ndarray, cost: np.ndarray) -> np.ndarray:
    """Indices of one entry per distinct key, one of least cost (argsort and reduceat: lexsort is slower)."""
    if len(key) == 0:
        return np.zeros(0, np.int64)
    order = np.argsort(key, kind="stable")
    k, c = key[order], cost[order]
    starts = np.flatnonzero(np.concatenate([[True], k[1:] != k[:-1]]))
    group = np.repeat(np.arange(len(starts)), np.diff(np.append(starts, len(k))))
    hit = np.flatnonzero(c == np.minimum.reduceat(c, starts)[group])
    hit = hit[np.concatenate([[True], group[hit][1:] != group[hit][:-1]])]
    out: np.ndarray = order[hit]
    return out


def _grid_seeds(
    positions: np.ndarray, candidates: np.ndarray, far: np.ndarray, cell: float, rng: np.random.Generator
) -> np.ndarray:
    """One candidate vertex per occupied grid cell: the one farthest from the seeds so far (far, per
    candidate), ties (no seeds yet) going to the one nearest the cell's centre.
    """
    p = positions[candidates]
    # At most 2^20 cells a side, so cell keys fit in int64 whatever the mesh's size against the spacing.
    cell = max(cell, float((p.max(axis=0) - p.min(axis=0)).max()) / 2**20)
    origin = p.min(axis=0) - rng.random(3) * cell
    g = (p - origin) / cell
    cells = np.floor(g).astype(np.int64)
    off = g - cells - 0.5
    dims = cells.max(axis=0) + 1
    key = (cells[:, 0] * dims[1] + cells[:, 1]) * dims[2] + cells[:, 2]
    order = np.lexsort(((off * off).sum(axis=1), -np.minimum(far, 1e300), key))
    first = np.concatenate([[True], key[order][1:] != key[order][:-1]])
    out: np.ndarray = candidates[order[first]]
    return out


def _face_pairs(
    triangles: np.ndarray, pair_patch: np.ndarray, pair_vertex: np.ndarray, n_vertices: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Every (triangle, patch) where the patch holds all three corners: triangle (M,), patch (M,) and the
    three corners' pair indices (M, 3).
    """
    pkey = pair_patch * n_vertices + pair_vertex
    porder = np.argsort(pkey)
    pkeys = pkey[porder]
    by_vertex = np.argsort(pair_vertex, kind="stable")
    counts = np.bincount(pair_vertex, minlength=n_vertices)
    ptr = np.concatenate([[0], np.cumsum(counts)])
    c0 = triangles[:, 0]
    k = counts[c0]
    face = np.repeat(np.arange(len(triangles)), k)
    first = by_vertex[np.repeat(ptr[c0] - (np.cumsum(k) - k), k) + np.arange(len(face))]
    patch = pair_patch[first]
    corners = [first]
    keep = np.ones(len(face), bool)
    for c in (1, 2):
        key = patch * n_vertices + triangles[face, c]
        pos = np.minimum(np.searchsorted(pkeys, key), len(pkeys) - 1)
        keep &= pkeys[pos] == key
        corners.append(porder[pos])
    return face[keep], patch[keep], np.stack(corners, axis=1)[keep]


def _refine(
    geo: MeshGeometry,
    pairs: dict[str, np.ndarray],
    fp_face: np.ndarray,
    fp_corner: np.ndarray,
    weight: np.ndarray,
    scale: float,
    stroke_angle: float,
    iterations: int,
) -> np.ndarray:
    """Pair coordinates (N, 2) minimising each patch's least-squares gradient misfit, by block CG (one set of
    CG scalars per patch: the patches' systems are independent), started from the tree integration.
    """
    if iterations == 0:
        return pairs["uv"]
    p, t = geo.positions, geo.triangles
    fn, area = geo.face_normal, geo.face_area
    grads = []
    for c in range(3):
        e = p[t[:, (c + 2) % 3]] - p[t[:, (c + 1) % 3]]
        grads.append(_cross(fn, e) / np.maximum(2 * area, 1e-300)[:, None])
    grad = np.stack(grads, axis=1)  # (F, 3, 3): gradient of each corner's hat function
    grad[area <= 1e-14 * geo.diagonal**2] = 0.0
    stiff = area[:, None, None] * np.einsum("fik,fjk->fij", grad, grad)

    tdir = pairs["t"][fp_corner].sum(axis=1)
    n_f = fn[fp_face]
    tdir = _unit(tdir - (tdir * n_f).sum(axis=1, keepdims=True) * n_f)
    perp = _cross(n_f, tdir)
    ca, sa = np.cos(stroke_angle), np.sin(stroke_angle)
    g_u = scale * (ca * tdir - sa * perp)
    g_v = scale * (sa * tdir + ca * perp)
    gf = grad[fp_face]
    fw = area[fp_face] * weight
    w = fw[:, None]
    rhs_local = w[:, :, None] * np.stack(
        [(gf * g_u[:, None, :]).sum(axis=2), (gf * g_v[:, None, :]).sum(axis=2)], axis=2
    )  # (M, 3, 2)
    n = len(pairs["patch"])
    flat = fp_corner.ravel()

    def gather(local: np.ndarray) -> np.ndarray:
        """Per-corner rows (M, 3, 2) summed into their pairs (N, 2)."""
        rows = local.reshape(-1, 2)
        return np.column_stack([np.bincount(flat, rows[:, 0], n), np.bincount(flat, rows[:, 1], n)])

    b = gather(rhs_local)
    k_fp = stiff[fp_face] * weight[:, None, None]
    diag = np.bincount(flat, np.diagonal(k_fp, axis1=1, axis2=2).ravel(), n)
    # The system's matrix over pairs: its diagonal, and each edge's entry (symmetric) summed over the
    # edge's faces once, so that a step reads about 3 entries a pair, not 9 per face pair.
    end0, end1 = fp_corner, fp_corner[:, [1, 2, 0]]
    key = (np.minimum(end0, end1) * n + np.maximum(end0, end1)).ravel()
    entry, which = np.unique(key, return_inverse=True)
    k_row, k_col = entry // n, entry % n
    k_val = np.bincount(which.ravel(), k_fp[:, [0, 1, 2], [1, 2, 0]].ravel(), len(entry))
    # A weak pull towards the tree integration fixes each patch's free translation.
    anchor = (1e-6 * np.maximum(diag, 1e-300) + 1e-300)[:, None]
    x = pairs["uv"].copy()
    b = b + anchor * x
    inv = 1.0 / (diag[:, None] + anchor)
    patch = pairs["patch"]
    n_patch = int(patch.max()) + 1

    def op(v: np.ndarray) -> np.ndarray:
        to_row, to_col = k_val[:, None] * v[k_col], k_val[:, None] * v[k_row]
        off = [np.bincount(k_row, to_row[:, i], n) + np.bincount(k_col, to_col[:, i], n) for i in range(2)]
        out: np.ndarray = (diag[:, None] + anchor) * v + np.column_stack(off)
        return out

    def per_patch(v: np.ndarray) -> np.ndarray:
        """Dot products per patch and coordinate (n_patch, 2) of (N, 2) products."""
        return np.column_stack([np.bincount(patch, v[:, 0], n_patch), np.bincount(patch, v[:, 1], n_patch)])

    r = b - op(x)
    z = r * inv
    d = z.copy()
    rz = per_patch(r * z)
    for _ in range(iterations):
        ad = op(d)
        dad = per_patch(d * ad)
        x = x + np.where(dad > 0, rz / np.maximum(dad, 1e-300), 0.0)[patch] * d
        r = r - np.where(dad > 0, rz / np.maximum(dad, 1e-300), 0.0)[patch] * ad
        z = r * inv
        rz_new = per_patch(r * z)
        d = z + np.where(rz > 0, rz_new / np.maximum(rz, 1e-300), 0.0)[patch] * d
        rz = rz_new
    return x


def _smoothstep(x: np.ndarray) -> np.ndarray:
    x = np.clip(x, 0.0, 1.0)
    out: np.ndarray = x * x * (3 - 2 * x)
    return out


def lapped_patches(
    geo: MeshGeometry,
    field: DirectionField,
    tiles_per_unit: float,
    *,
    spacing: float | None = None,
    stroke_angle: float = 0.0,
    slots: int = 3,
    polygons: np.ndarray | None = None,
    blend: float = 0.3,
    wobble: float = 0.1,
    iterations: int = 0,
    seed: int = 0,
) -> LappedPatches:
    """Lapped patches over geo laid along field (see the module's docstring).

    tiles_per_unit: TAM tiles per mesh unit along u and v (the coordinates' scale).
    spacing: about the distance between seeds (the seed grid's cell), mesh units; a splotch's radius is
    0.8 of it; default 3 tiles (3 / tiles_per_unit), at most the bounding box's diagonal (tiles as large
    as the object would make one patch of it all, its coordinates laid along one path tree, whose cuts
    and stretch show: the demo's Suzanne at 0.375 tiles per unit drew 0.396 of its threshold strokes'
    pixels mid-grey with 3 patches, 0.382 with 5, the box projection 0.378).
    stroke_angle: radians from the tile's +u axis towards +v of the TAM's strokes; the field's direction
    maps onto it (0: +u follows the field).
    slots: K, the patches kept per triangle (2 or 3 suit a renderer; 1 gives hard patch borders).
    polygons: (F,) polygon id of each triangle, so a polygon's triangles keep the same slots; default each
    triangle its own.
    blend: the width of the splotch's soft border as a fraction of its radius; wobble: how far the radius
    wanders with the angle around the seed, a fraction of it. iterations: least-squares CG steps refining
    each patch's coordinates (0: the tree integration as it is). seed: the random layering order, seed
    grid offset, tile offsets and splotch shapes.
    """
    n_v, n_f = len(geo.positions), len(geo.triangles)
    if len(field.direction) != n_v:
        raise ValueError(f"field has {len(field.direction)} vertices, the mesh {n_v}")
    scale = float(tiles_per_unit)
    if not np.isfinite(scale) or scale <= 0:
        raise ValueError(f"tiles_per_unit must be a positive number, got {tiles_per_unit}")
    spacing = min(3.0 / scale, geo.diagonal) if spacing is None else float(spacing)
    if not np.isfinite(spacing) or spacing <= 0:
        raise ValueError(f"spacing must be a positive length, got {spacing}")
    if not 1 <= slots <= 8:
        raise ValueError(f"slots must be 1 to 8, got {slots}")
    if not (0 < blend <= 1 and 0 <= wobble < 1):
        raise ValueError(f"blend must be in (0, 1] and wobble in [0, 1), got {blend}, {wobble}")
    if not np.isfinite(stroke_angle):
        raise ValueError(f"stroke_angle must be finite, got {stroke_angle}")
    group = None
    if polygons is not None:
        group = np.asarray(polygons)
        if group.shape != (n_f,) or not np.issubdtype(group.dtype, np.integer):
            raise ValueError(f"polygons must be ({n_f},) integer ids, got {group.shape} {group.dtype}")
        group = np.unique(group, return_inverse=True)[1].reshape(-1)
    rng = np.random.default_rng(seed)

    grower = _Grower(geo, field, scale, stroke_angle)
    used = np.unique(geo.triangles)
    radius = _RADIUS * spacing
    grow_r = radius * (1 + wobble)
    sure_r = radius * (1 - wobble - 0.5 * blend)  # within it every splotch's alpha is >= 0.5
    parts: list[dict[str, np.ndarray]] = []
    best = np.full(n_v, np.inf)
    candidates, n_patch = used, 0
    for round_ in range(_SEED_ROUNDS + 1):
        if round_ < _SEED_ROUNDS:
            seeds = _grid_seeds(geo.positions, candidates, best[candidates], spacing * _SEED_CELL, rng)
        else:
            seeds = candidates
        part = grower.grow(seeds, grow_r)
        part["patch"] = part["patch"] + n_patch
        part["seed"] = seeds
        n_patch += len(seeds)
        parts.append(part)
        np.minimum.at(best, part["vertex"], part["dist"])
        # The last round seeds every vertex still outside all splotches (alpha 0 there).
        limit = sure_r if round_ < _SEED_ROUNDS - 1 else radius * (1 - wobble) * (1 - 1e-9)
        candidates = used[best[used] > limit]
        if len(candidates) == 0:
            break
    pairs = {k: np.concatenate([p[k] for p in parts]) for k in ("patch", "vertex", "dist", "t", "uv")}
    seeds_all = np.concatenate([p["seed"] for p in parts]).astype(np.int64)

    fp_face, fp_patch, fp_corner = _face_pairs(geo.triangles, pairs["patch"], pairs["vertex"], n_v)
    # The misfit counts where the patch shows: faces weighted by their corners' splotch alpha (without
    # the wobble), so the path tree's cuts near the patch border do not pull the interior out of line.
    a0 = _smoothstep((radius - pairs["dist"]) / (blend * radius))
    face_w = a0[fp_corner].mean(axis=1) + 1e-3
    uv = pairs["uv"]

    patch = pairs["patch"]
    seed_pair = np.flatnonzero(pairs["dist"] == 0)
    seed_pair = seed_pair[pairs["vertex"][seed_pair] == seeds_all[patch[seed_pair]]]
    seed_uv = np.zeros((n_patch, 2))
    seed_uv[patch[seed_pair]] = uv[seed_pair]
    rel = uv - seed_uv[patch]
    phi = np.arctan2(rel[:, 1], rel[:, 0])
    harm = np.arange(1, len(_NOISE_HARMONICS) + 1)
    phase = rng.random((n_patch, len(harm))) * 2 * np.pi
    wob = (_NOISE_HARMONICS * np.sin(harm * phi[:, None] + phase[patch])).sum(axis=1) / _NOISE_HARMONICS.sum()
    r_splotch = radius * (1 + wobble * wob)
    alpha = _smoothstep((r_splotch - pairs["dist"]) / (blend * radius))
    offset = rng.random((n_patch, 2))[patch]

    # Layering: shares from the top (last pasted) down, per vertex.
    layer = rng.permutation(n_patch)[patch]
    order = np.lexsort((-layer, pairs["vertex"]))
    lt = np.log(np.maximum(1 - alpha[order], 1e-30))
    cs = np.cumsum(lt)
    vs = pairs["vertex"][order]
    starts = np.concatenate([[True], vs[1:] != vs[:-1]])
    seg = np.cumsum(starts) - 1
    # The running sum spans all vertices, so its rounding (about 1e-16 of its size) is clipped off.
    before = np.minimum((cs - lt) - (cs - lt)[np.flatnonzero(starts)][seg], 0.0)
    share = np.empty_like(alpha)
    share[order] = alpha[order] * np.exp(before)

    corner_w, face_patch, kept, slot = _slots(fp_face, fp_patch, fp_corner, group, n_f, share, slots)
    if iterations:
        # Refined where the patches show, the face pairs kept in a slot (half of them or fewer: the rest lie
        # under other patches), which the layering picks from the splotches alone.
        uv = _refine(
            geo, pairs, fp_face[kept], fp_corner[kept], face_w[kept], scale, stroke_angle, iterations
        )
    uv = uv + offset
    corner_uv = np.zeros((n_f, 3, slots, 2), np.float32)
    for c in range(3):
        corner_uv[fp_face[kept], c, slot] = uv[fp_corner[kept, c]]
    return LappedPatches(
        corner_uv=corner_uv,
        corner_weight=corner_w,
        face_patch=face_patch,
        seeds=seeds_all,
        pair_patch=patch,
        pair_vertex=pairs["vertex"],
        pair_uv=uv,
        pair_alpha=alpha,
        pair_share=share,
        tiles_per_unit=scale,
        spacing=spacing,
    )


def _slots(
    fp_face: np.ndarray,
    fp_patch: np.ndarray,
    fp_corner: np.ndarray,
    group: np.ndarray | None,
    n_f: int,
    share: np.ndarray,
    k: int,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The K best patches per polygon (those holding all its triangles, by summed share; group None: each
    triangle its own polygon; a polygon no single patch holds whole chooses per triangle instead): their
    renormalised shares per corner (F, 3, K), the patch per slot (F, K), and the face pairs kept (indices
    into fp_face) with each one's slot, for their coordinates.
    """
    n_patch = int(fp_patch.max()) + 1
    score = share[fp_corner].sum(axis=1)
    index = np.arange(len(fp_face))
    if group is None:
        # (triangle, patch) rows are distinct already: each row is its own (polygon, patch) row.
        g_row, g_score, row_of = fp_face, score, np.arange(len(fp_face))
    else:
        tri_count = np.bincount(group)
        gkey = group[fp_face] * n_patch + fp_patch
        _, inv, cnt = np.unique(gkey, return_inverse=True, return_counts=True)
        whole = cnt[inv.reshape(-1)] == tri_count[group[fp_face]]
        split = ~(np.bincount(group[fp_face][whole], minlength=len(tri_count)) > 0)[group]
        group = np.where(split, len(tri_count) + np.arange(n_f), group)
        valid = split[fp_face] | whole
        fp_face, fp_patch, fp_corner, score = fp_face[valid], fp_patch[valid], fp_corner[valid], score[valid]
        index = index[valid]
        ukey, row_of = np.unique(group[fp_face] * n_patch + fp_patch, return_inverse=True)
        row_of = row_of.reshape(-1)
        g_row, g_score = ukey // n_patch, np.bincount(row_of, score)
    order = np.lexsort((-g_score, g_row))
    starts = np.concatenate([[True], g_row[order][1:] != g_row[order][:-1]])
    rank = np.empty(len(order), np.int64)
    rank[order] = np.arange(len(order)) - np.flatnonzero(starts)[np.cumsum(starts) - 1]
    fr = rank[row_of]
    keep = fr < k
    f, s, corner = fp_face[keep], fr[keep], fp_corner[keep]
    face_patch = np.full((n_f, k), -1, np.int32)
    face_patch[f, s] = fp_patch[keep]
    corner_w = np.zeros((n_f, 3, k))
    for c in range(3):
        corner_w[f, c, s] = share[corner[:, c]]
    total = corner_w.sum(axis=2, keepdims=True)
    empty = total[..., 0] <= 0
    corner_w = np.where(total > 0, corner_w / np.maximum(total, 1e-300), 0.0)
    corner_w[..., 0] = np.where(empty, 1.0, corner_w[..., 0])
    return corner_w.astype(np.float32), face_patch, index[keep], s
