"""Meshes made in numpy with known differential geometry: torus, open cylinder, UV sphere (tests, benches)."""

from __future__ import annotations

import numpy as np


def _grid(nu: int, nv: int, wrap_u: bool, wrap_v: bool) -> np.ndarray:
    """Triangles (two per quad) of an nu x nv vertex grid, index i * nv + j, optionally closed in u and v."""
    iu = np.arange(nu if wrap_u else nu - 1)
    iv = np.arange(nv if wrap_v else nv - 1)
    i, j = (a.ravel() for a in np.meshgrid(iu, iv, indexing="ij"))
    a = i * nv + j
    b = ((i + 1) % nu) * nv + j
    c = ((i + 1) % nu) * nv + (j + 1) % nv
    d = i * nv + (j + 1) % nv
    return np.concatenate([np.column_stack([a, b, c]), np.column_stack([a, c, d])])


def torus(big: float = 1.0, small: float = 0.35, nu: int = 96, nv: int = 32):
    """A torus around Z: positions (V, 3), triangles (F, 3), and per vertex the unit direction around the
    tube (the small circles: the principal direction of larger |curvature| when big > 2 small).
    """
    u = np.arange(nu) * 2 * np.pi / nu  # around Z
    v = np.arange(nv) * 2 * np.pi / nv  # around the tube
    uu, vv = (a.ravel() for a in np.meshgrid(u, v, indexing="ij"))
    ring = big + small * np.cos(vv)
    pos = np.column_stack([ring * np.cos(uu), ring * np.sin(uu), small * np.sin(vv)])
    tube = np.column_stack([-np.sin(vv) * np.cos(uu), -np.sin(vv) * np.sin(uu), np.cos(vv)])
    return pos, _grid(nu, nv, True, True), tube


def cylinder(radius: float = 0.5, height: float = 2.0, nu: int = 64, nv: int = 40):
    """An open cylinder along Z: positions, triangles, and per vertex the unit direction around it."""
    u = np.arange(nu) * 2 * np.pi / nu
    z = np.linspace(-height / 2, height / 2, nv)
    uu, zz = (a.ravel() for a in np.meshgrid(u, z, indexing="ij"))
    pos = np.column_stack([radius * np.cos(uu), radius * np.sin(uu), zz])
    around = np.column_stack([-np.sin(uu), np.cos(uu), 0 * uu])
    return pos, _grid(nu, nv, True, False), around


def sphere(radius: float = 1.0, nu: int = 64, nv: int = 33):
    """A UV sphere (longitude x latitude, poles as single vertices): positions, triangles (no degenerate
    ones: the polar caps are fans).
    """
    lon = np.arange(nu) * 2 * np.pi / nu
    lat = np.linspace(-np.pi / 2, np.pi / 2, nv)[1:-1]
    uu, ll = (a.ravel() for a in np.meshgrid(lon, lat, indexing="ij"))
    body = radius * np.column_stack([np.cos(ll) * np.cos(uu), np.cos(ll) * np.sin(uu), np.sin(ll)])
    m = nv - 2
    tris = _grid(nu, m, True, False)
    south, north = nu * m, nu * m + 1
    i = np.arange(nu)
    caps_s = np.column_stack([np.full(nu, south), ((i + 1) % nu) * m, i * m])
    caps_n = np.column_stack([np.full(nu, north), i * m + m - 1, ((i + 1) % nu) * m + m - 1])
    pos = np.concatenate([body, [[0, 0, -radius], [0, 0, radius]]])
    return pos, np.concatenate([tris, caps_s, caps_n])


def untidy_mesh():
    """A torus (24 x 12, tube radius 0.35) with zero-area faces (repeated and collinear vertices), loose
    vertices, coincident vertices and a non-manifold fin (three faces on one edge).
    """
    p, t, _ = torus(nu=24, nv=12)
    n = len(p)
    extra_p = np.array([[5.0, 5, 5], [6, 6, 6], p[0], p[1] * 0.5 + p[2] * 0.5, [0.0, 0.0, 3.0]])
    extra_t = np.array(
        [
            [0, 0, 1],  # repeated vertex
            [1, 2, n + 3],  # n + 3 is the midpoint of edge (1, 2): zero area
            [0, n + 2, 1],  # n + 2 coincides with vertex 0
            [0, 1, n + 4],  # a fin on edge (0, 1): non-manifold
        ]
    )
    return np.concatenate([p, extra_p]), np.concatenate([t, extra_t]), n  # n: the torus' vertex count


def folded_strip(radius: float = 0.4, flat: float = 1.0, width: float = 2.0, step: float = 0.04):
    """A strip folded over a half cylinder (axis X): flat, a semicircle of the given radius, flat again,
    extruded along X. Positions, triangles, per vertex the unit direction across the fold (along the
    profile, in the Y-Z plane), and a mask of the vertices on the flat parts.
    """
    n_flat = round(flat / step)
    n_arc = round(np.pi * radius / step)
    y1 = np.linspace(-flat, 0, n_flat, endpoint=False)
    th = np.linspace(0, np.pi, n_arc, endpoint=False)
    y3 = np.linspace(0, -flat, n_flat + 1)
    py = np.concatenate([y1, radius * np.sin(th), y3])
    pz = np.concatenate([0 * y1, radius * (1 - np.cos(th)), 0 * y3 + 2 * radius])
    ty = np.concatenate([0 * y1 + 1, np.cos(th), 0 * y3 - 1])
    tz = np.concatenate([0 * y1, np.sin(th), 0 * y3])
    is_flat = np.concatenate([np.ones(n_flat, bool), np.zeros(n_arc, bool), np.ones(n_flat + 1, bool)])
    xs = np.linspace(-width / 2, width / 2, round(width / step) + 1)
    n_p = len(py)
    xx, k = (a.ravel() for a in np.meshgrid(xs, np.arange(n_p), indexing="ij"))
    pos = np.column_stack([xx, py[k], pz[k]])
    across = np.column_stack([0 * xx, ty[k], tz[k]])
    return pos, _grid(len(xs), n_p, False, False), across, is_flat[k]
