"""Mesh geometry: curvature against the analytic torus and sphere, validation, untidy meshes."""

import numpy as np
import pytest

from helpers import meshes
from helpers.meshes import untidy_mesh
from tam_hatching.core.mesh_geometry import MeshGeometry, validate


def _line_angle_deg(a, b):
    """Angle between unit rows as lines (sign-free), degrees."""
    return np.degrees(np.arccos(np.clip(np.abs((a * b).sum(axis=1)), 0, 1)))


def test_torus_curvatures_and_directions_match_the_analytic_ones():
    big, small = 1.0, 0.35
    p, t, tube = meshes.torus(big, small)
    c = MeshGeometry.of(p, t).curvature()
    # Around the tube |k| = 1/small; along the ring k = cos(v) / (big + small cos(v)).
    cos_v = (np.hypot(p[:, 0], p[:, 1]) - big) / small
    assert np.median(np.abs(c.major * small - 1)) < 0.02
    assert np.median(np.abs(c.minor - cos_v / (big + small * cos_v))) < 0.02
    assert np.median(_line_angle_deg(c.major_direction, tube)) < 2
    assert np.abs((c.major_direction * c.minor_direction).sum(axis=1)).max() < 1e-9


def test_sphere_is_isotropic_with_curvature_one_over_radius():
    p, t = meshes.sphere(radius=2.0)
    geo = MeshGeometry.of(p, t)
    c = geo.curvature()
    assert np.median(c.major) == pytest.approx(0.5, rel=0.02)
    assert np.median(c.minor) == pytest.approx(0.5, rel=0.02)
    assert (geo.normal * p).sum(axis=1).min() > 0  # outward
    assert geo.vertex_area.sum() == pytest.approx(4 * np.pi * 4, rel=0.01)


@pytest.mark.parametrize(
    ("positions", "triangles", "match"),
    [
        (np.zeros((0, 3)), np.zeros((0, 3), int), "empty mesh"),
        (np.zeros((3, 3)), np.zeros((0, 3), int), "empty mesh"),
        (np.array([[0, 0, 0], [1, 0, 0], [np.nan, 1, 0]]), [[0, 1, 2]], "NaN or infinite"),
        (np.eye(3), [[0, 1, 3]], r"indices must be in \[0, 2\]"),
        (np.eye(3), [[0, 1, -1]], r"indices must be in \[0, 2\]"),
        (np.eye(3)[:, :2], [[0, 1, 2]], r"shape \(V, 3\)"),
        (np.eye(3), [[0, 1]], r"shape \(F, 3\)"),
        (np.eye(3), [[0.0, 1.0, 2.0]], "integer"),
    ],
)
def test_bad_input_is_refused_with_a_clear_message(positions, triangles, match):
    with pytest.raises(ValueError, match=match):
        validate(positions, np.asarray(triangles))
    with pytest.raises(ValueError, match=match):
        MeshGeometry.of(positions, np.asarray(triangles))


def test_untidy_mesh_gives_finite_output():
    p, t, n = untidy_mesh()
    geo = MeshGeometry.of(p, t)
    c = geo.curvature()
    for a in (geo.normal, geo.e1, geo.e2, geo.edge_weight, c.major, c.minor, c.major_direction):
        assert np.isfinite(a).all()
    assert np.allclose(np.linalg.norm(geo.normal, axis=1), 1)
    assert geo.vertex_area[n] == 0 and geo.vertex_area[n + 1] == 0  # loose
    assert (geo.edge_weight >= 0).all()
    # The torus part keeps its curvature despite the clutter.
    assert np.median(np.abs(c.major[:n] * 0.35 - 1)) < 0.05


def _cube() -> tuple[np.ndarray, np.ndarray]:
    corners = np.array([[x, y, z] for x in (0, 1) for y in (0, 1) for z in (0, 1)], float)
    quads = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
    return corners, np.array([t for q in quads for t in ((q[0], q[1], q[2]), (q[0], q[2], q[3]))])


def test_split_creases_cuts_a_cube_into_its_faces_and_keeps_smooth_edges_joined():
    from tam_hatching.core.mesh_geometry import split_creases

    p, t = _cube()
    cut_p, cut_t, original = split_creases(p, t, np.radians(60))
    assert len(cut_p) == 24  # four corners per face
    assert np.array_equal(cut_p[cut_t], p[t]) and np.array_equal(original[cut_t], t)
    assert len(split_creases(p, t, np.radians(100))[0]) == 8  # no edge that sharp: nothing cut
    hard = np.zeros(t.shape, bool)
    assert len(split_creases(p, t, np.radians(60), hard)[0]) == 8  # creases, but none hard
    hard[0] = True  # one triangle's edges: the cube's edges among them are cut, its diagonal is smooth
    assert 8 < len(split_creases(p, t, np.radians(60), hard)[0]) < 24
    with pytest.raises(ValueError):
        split_creases(p, t, 1.0, np.zeros((3, 3), bool))


def test_uv_stretched_share_counts_the_area_a_uv_map_stretches_or_collapses():
    from tam_hatching.core.mesh_geometry import uv_stretched_share

    tri = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
    big = tri * 3.0  # nine times the area
    square = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]])
    assert uv_stretched_share(tri[None], square[None] * 5.0, 8.0) == 0.0  # scaled alike both ways
    assert uv_stretched_share(tri[None], (square * [1.0, 0.2])[None], 8.0) == 0.0  # 5 to 1
    assert uv_stretched_share(tri[None], (square * [1.0, 0.1])[None], 8.0) == 1.0  # 10 to 1
    assert uv_stretched_share(tri[None], (square * [1.0, 0.0])[None], 8.0) == 1.0  # collapsed
    # Weighted by area: the big triangle stretched, the small one not.
    share = uv_stretched_share(np.stack([tri, big]), np.stack([square, square * [1.0, 0.01]]), 8.0)
    assert share == pytest.approx(0.9)
    flat = np.stack([tri, tri * [1.0, 0.0, 0.0]])  # a zero-area face does not count
    assert uv_stretched_share(flat, np.stack([square, square * [1.0, 0.0]]), 8.0) == 0.0
