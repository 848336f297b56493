"""Lapped patches: coordinates along the field at the requested scale, blend weights, cover, untidy input."""

import numpy as np
import pytest

from helpers import meshes
from helpers.meshes import untidy_mesh
from tam_hatching.core.direction_field import direction_field
from tam_hatching.core.lapped import lapped_patches
from tam_hatching.core.mesh_geometry import MeshGeometry

SCALE = 4.0  # tiles per unit


@pytest.fixture(scope="module")
def torus():
    p, t, _ = meshes.torus()
    geo = MeshGeometry.of(p, t)
    field = direction_field(geo)
    return geo, field, lapped_patches(geo, field, SCALE, spacing=0.3)


def _gradients(geo, values):
    """Per triangle, the gradient (F, 3) of the linear function with the given corner values (F, 3)."""
    p, t, n = geo.positions, geo.triangles, geo.face_normal
    g = 0
    for c in range(3):
        e = p[t[:, (c + 2) % 3]] - p[t[:, (c + 1) % 3]]
        g = g + np.cross(n, e) / (2 * geo.face_area)[:, None] * values[:, c : c + 1]
    return g


def _face_field(geo, field):
    """The field per triangle: its corners' directions, signs matched to the first, summed, in the plane."""
    d = field.direction[geo.triangles]
    d = d * np.where((d * d[:, :1]).sum(axis=2) < 0, -1.0, 1.0)[:, :, None]
    f = d.sum(axis=1)
    f -= (f * geo.face_normal).sum(axis=1, keepdims=True) * geo.face_normal
    return f / np.linalg.norm(f, axis=1, keepdims=True)


def _check_gradients(geo, field, lp, axis):
    """Median angle (deg) of grad(u or v) to the field and median |grad| / scale, over every used slot."""
    ff = _face_field(geo, field)
    angles, scales = [], []
    for k in range(lp.face_patch.shape[1]):
        used = lp.face_patch[:, k] >= 0
        g = _gradients(geo, lp.corner_uv[:, :, k, axis].astype(float))[used]
        norm = np.linalg.norm(g, axis=1)
        cos = np.abs((g * ff[used]).sum(axis=1)) / norm
        angles.append(np.degrees(np.arccos(np.clip(cos, 0, 1))))
        scales.append(norm / lp.tiles_per_unit)
    return np.concatenate(angles), np.concatenate(scales)


@pytest.mark.parametrize("iterations", [0, 20])
def test_torus_u_follows_the_field_at_the_requested_scale(torus, iterations):
    geo, field, lp = torus
    if iterations:
        lp = lapped_patches(geo, field, SCALE, spacing=0.3, iterations=iterations)
    assert lp.face_patch.shape == (len(geo.triangles), 3)
    assert (lp.face_patch[:, 0] >= 0).all()  # every triangle is covered
    angle, scale = _check_gradients(geo, field, lp, 0)
    assert np.median(angle) <= 10
    assert np.percentile(angle, 90) <= 20
    assert np.median(scale) == pytest.approx(1, abs=0.2)
    assert np.percentile(scale, 10) >= 0.8 and np.percentile(scale, 90) <= 1.2
    # v runs across the field at the same scale (angle to the field about 90 deg).
    angle_v, scale_v = _check_gradients(geo, field, lp, 1)
    assert np.median(angle_v) >= 80
    assert np.median(scale_v) == pytest.approx(1, abs=0.2)


def test_stroke_angle_turns_the_coordinates(torus):
    geo, field, _ = torus
    lp = lapped_patches(geo, field, SCALE, spacing=0.3, stroke_angle=np.pi / 2, slots=1)
    angle_v, scale_v = _check_gradients(geo, field, lp, 1)
    assert np.median(angle_v) <= 10
    assert np.median(scale_v) == pytest.approx(1, abs=0.2)


def test_cross_field_patches_follow_one_of_its_two_directions_throughout():
    p, t, tube = meshes.torus()
    geo = MeshGeometry.of(p, t)
    field = direction_field(geo, symmetry=4)
    lp = lapped_patches(geo, field, SCALE, spacing=0.3, slots=1)
    angle, scale = _check_gradients(geo, field, lp, 0)
    # To the nearer of the cross's two directions (the field's representative or its perpendicular).
    assert np.median(np.minimum(angle, 90 - angle)) <= 10
    assert np.median(scale) == pytest.approx(1, abs=0.2)
    # Within a patch, u keeps to one of them (around the tube or along the ring), never switching where
    # the field's representative turns by a quarter.
    grad = _gradients(geo, lp.corner_uv[:, :, 0, 0].astype(float))
    tube_f = tube[t].sum(axis=1)
    along_tube = np.abs((grad * tube_f).sum(axis=1)) / np.linalg.norm(tube_f, axis=1) > np.linalg.norm(
        grad, axis=1
    ) * np.sqrt(0.5)
    patch = lp.face_patch[:, 0]
    n_tube = np.bincount(patch, along_tube)
    n_all = np.bincount(patch)
    assert (np.maximum(n_tube, n_all - n_tube).sum() / n_all.sum()) >= 0.98


def test_weights_are_shares_that_sum_to_one_and_blend_at_borders(torus):
    geo, _, lp = torus
    w = lp.corner_weight
    assert w.dtype == np.float32 and w.shape == (len(geo.triangles), 3, 3)
    assert (w >= 0).all()
    assert np.allclose(w.sum(axis=2), 1, atol=1e-5)
    assert np.isfinite(lp.corner_uv).all()
    top = w.max(axis=2)
    # Most of the surface is one patch; borders blend softly (neither hard cuts nor an even mush).
    assert (top > 0.99).mean() > 0.3
    assert ((top > 0.55) & (top < 0.95)).mean() > 0.05
    # A splotch is 1 at its seed and falls to 0 within the patch; the layers above only take share away.
    assert (lp.pair_alpha[lp.pair_vertex == lp.seeds[lp.pair_patch]] == 1).all()
    assert lp.pair_alpha.min() == 0
    assert (lp.pair_share <= lp.pair_alpha + 1e-12).all()


def test_a_patch_has_one_coordinate_per_vertex_across_its_triangles(torus):
    geo, _, lp = torus
    # Corner (triangle, c, slot) -> (patch, vertex): every occurrence of a pair carries the same uv.
    patch = np.repeat(lp.face_patch[:, None, :], 3, axis=1).ravel()
    vertex = np.repeat(geo.triangles[:, :, None], 3, axis=2).ravel()
    uv = lp.corner_uv.reshape(-1, 2)
    key = patch.astype(np.int64) * len(geo.positions) + vertex
    order = np.argsort(key, kind="stable")
    same = key[order][1:] == key[order][:-1]
    assert same.any()
    assert np.abs(uv[order][1:][same] - uv[order][:-1][same]).max() == 0


def test_triangles_of_one_polygon_share_their_slots():
    p, t, _ = meshes.torus(nu=48, nv=16)
    geo = MeshGeometry.of(p, t)
    n_quads = len(t) // 2  # the grid's triangles (a, b, c) then (a, c, d) of each quad
    polygons = np.concatenate([np.arange(n_quads), np.arange(n_quads)])
    lp = lapped_patches(geo, direction_field(geo), SCALE, spacing=0.3, polygons=polygons)
    first, second = slice(0, n_quads), slice(n_quads, None)
    assert (lp.face_patch[first] == lp.face_patch[second]).all()
    # Shared corners a (corner 0 of both) and c (corner 2 of the first, 1 of the second) agree.
    for c1, c2 in ((0, 0), (2, 1)):
        assert np.array_equal(lp.corner_uv[first, c1], lp.corner_uv[second, c2])
        assert np.array_equal(lp.corner_weight[first, c1], lp.corner_weight[second, c2])


def test_untidy_mesh_is_covered_with_finite_output():
    p, t, _ = untidy_mesh()
    # A separate triangle far away: its own component needs its own seed.
    p = np.concatenate([p, [[9.0, 0, 0], [9.1, 0, 0], [9.0, 0.1, 0]]])
    t = np.concatenate([t, [[len(p) - 3, len(p) - 2, len(p) - 1]]])
    geo = MeshGeometry.of(p, t)
    lp = lapped_patches(geo, direction_field(geo, (0, 0, 1)), SCALE, spacing=0.3)
    assert np.isfinite(lp.corner_uv).all() and np.isfinite(lp.corner_weight).all()
    assert (lp.face_patch[:, 0] >= 0).all()
    assert np.allclose(lp.corner_weight.sum(axis=2), 1, atol=1e-5)
    assert (lp.corner_weight >= 0).all()


@pytest.mark.parametrize(
    ("positions", "triangles"),
    [
        ([[0, 0, 0], [1, 0, 0], [2, 0, 0], [3, 0, 0]], [[0, 1, 2], [1, 2, 3]]),  # collinear: no area at all
        ([[0, 0, 0]] * 3, [[0, 1, 2]]),  # one point
        ([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 0, 0]]),  # one vertex repeated, two loose
        ([[0, 0, 0], [1e-30, 0, 0], [0, 1e-30, 0]], [[0, 1, 2]]),  # below the area threshold
        ([[0, 0, 0], [1e30, 0, 0], [0, 1e30, 0]], [[0, 1, 2]]),  # 1e30 spacings across
    ],
)
def test_meshes_of_degenerate_faces_only_give_finite_covered_output(positions, triangles):
    geo = MeshGeometry.of(np.array(positions, float), np.array(triangles))
    field = direction_field(geo)
    lp = lapped_patches(geo, field, SCALE)
    assert np.isfinite(field.direction).all()
    assert np.isfinite(lp.corner_uv).all() and (lp.face_patch[:, 0] >= 0).all()
    assert np.allclose(lp.corner_weight.sum(axis=2), 1)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"tiles_per_unit": 0.0}, "tiles_per_unit"),
        ({"tiles_per_unit": float("nan")}, "tiles_per_unit"),
        ({"spacing": -1.0}, "spacing"),
        ({"slots": 0}, "slots"),
        ({"blend": 0.0}, "blend"),
        ({"stroke_angle": float("inf")}, "stroke_angle"),
        ({"polygons": np.zeros(3, int)}, "polygons"),
    ],
)
def test_bad_parameters_are_refused(kwargs, match):
    p, t, _ = meshes.torus(nu=12, nv=6)
    geo = MeshGeometry.of(p, t)
    args = {"tiles_per_unit": SCALE, **kwargs}
    with pytest.raises(ValueError, match=match):
        lapped_patches(geo, direction_field(geo), **args)


def test_a_field_of_another_mesh_is_refused():
    p, t, _ = meshes.torus(nu=12, nv=6)
    p2, t2, _ = meshes.torus(nu=14, nv=6)
    with pytest.raises(ValueError, match="field has 84 vertices, the mesh 72"):
        lapped_patches(MeshGeometry.of(p, t), direction_field(MeshGeometry.of(p2, t2)), SCALE)
