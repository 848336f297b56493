"""A smooth line field (or cross field) on a triangle mesh for strokes that follow the form.

Each vertex holds one complex number z in its tangent frame (e1, e2): z = r exp(i n phi) for a direction at
angle phi from e1, with n = 2 for a line field (phi and phi + pi are the same line) and n = 4 for a cross
field (phi + pi/2 too). The field minimises, over all z (Knoeppel, Crane, Pinkall, Schroeder, "Globally
Optimal Direction Fields", SIGGRAPH 2013, with prescribed alignment as in Hertzmann and Zorin, "Illustrating
Smooth Surfaces", SIGGRAPH 2000)

    sum over edges  w_ij |z_j - r_ij z_i|^2  +  sum over vertices  m_i |z_i - q_i|^2

where w_ij are cotangent weights, r_ij = exp(i n rho_ij) is the discrete parallel transport between the two
vertices' frames (the angle between the edge and each frame), q_i the target and m_i its weight:

- the principal direction of larger |curvature|, weighted by the vertex's area and its anisotropy squared
  ((|k_major| - |k_minor|) / (|k_major| + |k_minor| + k0)). Hatching traditionally runs across the form,
  around a cylinder or a limb rather than along it: around is where the surface bends most, so the major
  direction. On a cylinder the strokes then read as the cross-section's curve, as an illustrator draws them.
- where a guide is given, its projection onto the tangent plane, weighted by the area, (1 - anisotropy)^2
  and how far the guide lies in the plane (not along the normal).

The quadratic is solved by conjugate gradients (Jacobi-preconditioned) on the mesh's edge list; the result
is normalised per vertex. Where no vertex has a usable target (a sphere without a guide), world +Z serves
as the guide.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .mesh_geometry import MeshGeometry

SYMMETRIES = (2, 4)
_DEFAULT_GUIDE = (0.0, 0.0, 1.0)
_DEFAULT_GUIDE_WEIGHT = 0.5  # the fallback's own weight, whatever the given guide's (0 would leave none)


@dataclass(frozen=True)
class DirectionField:
    """A line field (symmetry 2) or cross field (4) per vertex.

    `direction` (V, 3) is a unit tangent vector per vertex, one representative of the line (or cross): its
    sign (and, for a cross field, a quarter turn) is arbitrary; the perpendicular, `normal x direction`, is
    the field's second direction. `angle` (V,) is the representative's angle from the frame's e1 towards e2.
    `strength` (V,) in [0, 1] is |z| before normalisation: near 0 at the field's singularities, where the
    direction is least defined. `anisotropy` (V,) the curvature's one-wayness that weighted the target.
    """

    direction: np.ndarray  # (V, 3) float64
    angle: np.ndarray  # (V,) float64
    strength: np.ndarray  # (V,) float64
    anisotropy: np.ndarray  # (V,) float64
    symmetry: int
    iterations: int  # conjugate-gradient iterations the solve took


def edge_transport(geo: MeshGeometry, symmetry: int) -> np.ndarray:
    """exp(i n rho) per edge (E,) complex: carries z at an edge's first vertex into its second's frame."""
    i, j = geo.edges[:, 0], geo.edges[:, 1]
    e = geo.positions[j] - geo.positions[i]
    ai = np.arctan2((e * geo.e2[i]).sum(axis=1), (e * geo.e1[i]).sum(axis=1))
    aj = np.arctan2((e * geo.e2[j]).sum(axis=1), (e * geo.e1[j]).sum(axis=1))
    out: np.ndarray = np.exp(1j * symmetry * (aj - ai))
    return out


class _ConnectionLaplacian:
    """y = (L + diag(m)) z for the energy above, as a sum over each row's half-edges."""

    def __init__(self, geo: MeshGeometry, transport: np.ndarray, mass: np.ndarray) -> None:
        i, j = geo.edges[:, 0], geo.edges[:, 1]
        w = geo.edge_weight
        self.n = len(mass)
        # E = sum w |z_j - r z_i|^2: dE/dz_j* = w (z_j - r z_i), dE/dz_i* = w (z_i - conj(r) z_j). The
        # half-edges are sorted by their row, so one add.reduceat sums each row (faster than a bincount
        # per component).
        src = np.concatenate([i, j])
        dst = np.concatenate([j, i])
        order = np.argsort(dst, kind="stable")
        self.src = src[order]
        self.coef = np.concatenate([w * transport, w * np.conj(transport)])[order]
        dst = dst[order]
        self.starts = np.flatnonzero(np.concatenate([[True], dst[1:] != dst[:-1]])) if len(dst) else dst
        self.rows = dst[self.starts]
        self.every_row = len(self.rows) == self.n  # no loose vertex: row k's sum is the k-th
        self.diag: np.ndarray = mass + np.bincount(src, np.concatenate([w, w]), self.n)

    def __call__(self, z: np.ndarray) -> np.ndarray:
        out: np.ndarray = self.diag * z
        if len(self.src) == 0:
            return out
        off = np.add.reduceat(self.coef * z[self.src], self.starts)
        if self.every_row:
            out -= off
        else:
            out[self.rows] -= off
        return out


def _pcg(
    op: _ConnectionLaplacian, b: np.ndarray, x: np.ndarray, tol: float, max_iter: int
) -> tuple[np.ndarray, int]:
    """Jacobi-preconditioned conjugate gradients for the Hermitian positive definite op."""
    inv = 1.0 / op.diag
    r = b - op(x)
    zr = inv * r
    p = zr.copy()
    rz = np.vdot(r, zr).real
    stop = tol * max(float(np.linalg.norm(b)), 1e-300)
    it = 0
    x = x.copy()
    # In place: the vector updates cost about as much as the product with op at this size.
    while it < max_iter:
        it += 1
        ap = op(p)
        alpha = rz / max(np.vdot(p, ap).real, 1e-300)
        x += alpha * p
        ap *= alpha
        r -= ap
        if np.vdot(r, r).real <= stop * stop:
            break
        np.multiply(inv, r, out=zr)
        rz_new = np.vdot(r, zr).real
        p *= rz_new / max(rz, 1e-300)
        p += zr
        rz = rz_new
    return x, it


def _guide_in_frames(
    geo: MeshGeometry, guide: tuple[float, float, float] | np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """A guide's components (V,) along each vertex's e1 and e2: one direction (3,) for all vertices (unit
    length), or one per vertex (V, 3) whose length, at most 1, is its strength there (zero rows: none).
    """
    g = np.asarray(guide, dtype=np.float64)
    n_v = len(geo.positions)
    if g.shape == (3,):
        if not np.isfinite(g).all() or np.linalg.norm(g) == 0:
            raise ValueError(f"guide must be a finite nonzero 3D vector, got {guide!r}")
        g = np.broadcast_to(g / np.linalg.norm(g), (n_v, 3))
    elif g.shape == (n_v, 3):
        if not np.isfinite(g).all():
            raise ValueError(f"{int((~np.isfinite(g).all(axis=1)).sum())} guide vectors are NaN or infinite")
        g = g / np.maximum(np.linalg.norm(g, axis=1), 1.0)[:, None]
    else:
        raise ValueError(f"guide must be a 3D vector or one per vertex ({n_v}, 3), got shape {g.shape}")
    return (geo.e1 * g).sum(axis=1), (geo.e2 * g).sum(axis=1)


AXES = {"X": (1.0, 0.0, 0.0), "Y": (0.0, 1.0, 0.0), "Z": (0.0, 0.0, 1.0)}


def axis_guide(geo: MeshGeometry, axis: str, around: bool) -> np.ndarray:
    """A per-vertex guide (V, 3) from a mesh axis ("X", "Y" or "Z"): along it, or around it (axis x
    normal: rings about the axis, as latitude lines about a globe's, fading where the normal turns to the
    axis, where rings have no direction).
    """
    if axis not in AXES:
        raise ValueError(f"axis must be one of {sorted(AXES)}, got {axis!r}")
    a = np.array(AXES[axis])
    if not around:
        return np.broadcast_to(a, geo.normal.shape).copy()
    out: np.ndarray = np.cross(a, geo.normal)
    return out


def direction_field(
    geo: MeshGeometry,
    guide: tuple[float, float, float] | np.ndarray | None = None,
    *,
    symmetry: int = 2,
    smoothing: float | None = None,
    guide_weight: float = 0.5,
    tol: float = 1e-4,
    max_iter: int = 2000,
) -> DirectionField:
    """The smooth field on geo following the major curvature direction where the curvature is one-way.

    guide: a 3D direction (object axis, world up) for flat and sphere-like parts, or one per vertex (V, 3)
    (axis_guide, a painted attribute), or None (the field there is filled in from the curved parts; +Z
    where nothing is curved one way).
    symmetry: 2 for a line field, 4 for a cross field (cross-hatching).
    smoothing: the length (mesh units) over which the field is smoothed against its targets; default 5 %
    of the bounding box's diagonal. Longer is smoother and follows the curvature less closely.
    guide_weight: the guide's target weight relative to the curvature's (both also weighted as above).
    """
    if symmetry not in SYMMETRIES:
        raise ValueError(f"symmetry must be one of {SYMMETRIES}, got {symmetry}")
    ell = 0.05 * geo.diagonal if smoothing is None else float(smoothing)
    if not np.isfinite(ell) or ell <= 0:
        raise ValueError(f"smoothing must be a positive length, got {smoothing}")
    if not (np.isfinite(guide_weight) and guide_weight >= 0):
        raise ValueError(f"guide_weight must be >= 0, got {guide_weight}")
    curv = geo.curvature()
    k1, k2 = np.abs(curv.major), np.abs(curv.minor)
    aniso = (k1 - k2) / (k1 + k2 + 1.0 / geo.diagonal)
    mu = geo.vertex_area / ell**2
    m_curv = mu * aniso**2
    b = m_curv * np.exp(1j * symmetry * curv.major_angle)
    mass = m_curv.copy()

    def guided(g: tuple[float, float, float] | np.ndarray, weight: float) -> tuple[np.ndarray, np.ndarray]:
        """The target's and the mass' terms of guide g at its weight."""
        gu, gv = _guide_in_frames(geo, g)
        m_guide = weight * mu * (1 - aniso) ** 2 * (gu**2 + gv**2)
        return m_guide * np.exp(1j * symmetry * np.arctan2(gv, gu)), m_guide

    if guide is not None:
        db, dm = guided(guide, guide_weight)
        b, mass = b + db, mass + dm
    # Where (nearly) no vertex has a target (a sphere, or rings about a plane's normal), +Z as the guide.
    if mass.sum() < 1e-3 * mu.sum():
        db, dm = guided(_DEFAULT_GUIDE, _DEFAULT_GUIDE_WEIGHT)
        b, mass = b + db, mass + dm

    op = _ConnectionLaplacian(geo, edge_transport(geo, symmetry), mass)
    # A small ridge makes the system definite where no vertex has a target and the transport has no
    # holonomy (a flat plane without a guide); rows with nothing on the diagonal (loose vertices, meshes
    # of zero-area faces only) get 1 there, and z = 0.
    mean = float(op.diag.mean())
    op.diag = np.where(op.diag > 1e-12 * mean, op.diag + 1e-9 * mean, 1.0)
    x0 = b / op.diag
    z, iters = _pcg(op, b, x0, tol, max_iter)
    mag = np.abs(z)
    angle = np.angle(z) / symmetry
    direction = np.cos(angle)[:, None] * geo.e1 + np.sin(angle)[:, None] * geo.e2
    return DirectionField(
        direction=direction,
        angle=angle,
        strength=np.clip(mag, 0.0, 1.0),
        anisotropy=aniso,
        symmetry=symmetry,
        iterations=iters,
    )
