"""Direction fields: principal directions on a torus and a cylinder, smoothness and the guide on a sphere."""

import numpy as np
import pytest

from helpers import meshes
from helpers.meshes import untidy_mesh
from tam_hatching.core.direction_field import axis_guide, direction_field
from tam_hatching.core.mesh_geometry import MeshGeometry


def _line_angle_deg(a, b):
    return np.degrees(np.arccos(np.clip(np.abs((a * b).sum(axis=1)), 0, 1)))


def _edge_change_deg(geo, field):
    """The field's change across each edge, degrees: a direction carried to the neighbour by projecting it
    onto the neighbour's tangent plane, compared as lines (cross fields: modulo a quarter turn).
    """
    i, j = geo.edges[:, 0], geo.edges[:, 1]
    d = field.direction[i] - (field.direction[i] * geo.normal[j]).sum(axis=1, keepdims=True) * geo.normal[j]
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    c = np.abs((d * field.direction[j]).sum(axis=1))
    if field.symmetry == 4:
        c = np.maximum(c, np.sqrt(np.clip(1 - c**2, 0, 1)))
    return np.degrees(np.arccos(np.clip(c, 0, 1)))


def test_torus_field_runs_around_the_tube():
    p, t, tube = meshes.torus()
    f = direction_field(MeshGeometry.of(p, t))
    ang = _line_angle_deg(f.direction, tube)
    assert np.median(ang) <= 10
    assert np.percentile(ang, 95) <= 20


def test_cylinder_field_runs_around_it_even_with_a_guide_along_it():
    p, t, around = meshes.cylinder()
    geo = MeshGeometry.of(p, t)
    for guide in (None, (0, 0, 1)):
        f = direction_field(geo, guide)
        assert np.median(_line_angle_deg(f.direction, around)) <= 10


def test_sphere_field_with_a_guide_is_smooth_and_follows_the_guide():
    p, t = meshes.sphere()
    geo = MeshGeometry.of(p, t)
    f = direction_field(geo, (0, 0, 1))
    assert np.abs((f.direction * geo.normal).sum(axis=1)).max() < 1e-9
    assert np.allclose(np.linalg.norm(f.direction, axis=1), 1)
    # Neighbouring vertices of this sphere are 5.6 degrees apart; a random field would change by 45.
    assert _edge_change_deg(geo, f).mean() <= 4
    meridian = np.array([0, 0, 1.0]) - p[:, 2:3] * p / (p * p).sum(axis=1, keepdims=True)
    away = np.abs(p[:, 2]) < 0.8
    meridian = meridian[away] / np.linalg.norm(meridian[away], axis=1, keepdims=True)
    assert np.median(_line_angle_deg(f.direction[away], meridian)) <= 10


def test_sphere_field_around_an_axis_runs_in_rings():
    p, t = meshes.sphere()
    geo = MeshGeometry.of(p, t)
    away = np.abs(p[:, 2]) < 0.8
    ring = np.cross([0, 0, 1.0], p[away])
    ring /= np.linalg.norm(ring, axis=1, keepdims=True)
    around = direction_field(geo, axis_guide(geo, "Z", around=True))
    assert np.median(_line_angle_deg(around.direction[away], ring)) <= 10
    assert _edge_change_deg(geo, around).mean() <= 4
    # Control: the same guide along the axis gives meridians, across the rings.
    along = direction_field(geo, axis_guide(geo, "Z", around=False))
    assert np.median(_line_angle_deg(along.direction[away], ring)) >= 80


def test_a_per_vertex_guide_acts_only_where_it_is_given():
    p, t = meshes.sphere()
    geo = MeshGeometry.of(p, t)
    ring = axis_guide(geo, "Z", around=True)
    east = p[:, 0] > 0.2
    half = np.where(east[:, None], ring, 0.0)  # zero rows: no guide on the west
    f = direction_field(geo, half, guide_weight=4.0)
    ring_unit = ring / np.maximum(np.linalg.norm(ring, axis=1, keepdims=True), 1e-12)
    band = east & (np.abs(p[:, 2]) < 0.8)
    assert np.median(_line_angle_deg(f.direction[band], ring_unit[band])) <= 10
    assert np.isfinite(f.direction).all()
    assert np.allclose(np.linalg.norm(f.direction, axis=1), 1)


def test_rings_about_a_planes_normal_fall_back_to_the_default_guide():
    # A flat grid in the xy plane: rings about Z have no direction anywhere on it.
    n = 8
    x, y = np.meshgrid(np.arange(n + 1.0), np.arange(n + 1.0))
    p = np.column_stack([x.ravel(), y.ravel(), np.zeros(x.size)])
    i = np.arange(n * (n + 1)).reshape(n, n + 1)[:, :n].ravel()
    t = np.concatenate([np.column_stack([i, i + 1, i + n + 2]), np.column_stack([i, i + n + 2, i + n + 1])])
    geo = MeshGeometry.of(p, t)
    assert np.abs(axis_guide(geo, "Z", around=True)).max() < 1e-9
    f = direction_field(geo, axis_guide(geo, "Z", around=True))
    assert np.isfinite(f.direction).all()
    assert np.allclose(np.linalg.norm(f.direction, axis=1), 1)


def test_cross_field_on_the_torus_follows_both_principal_directions():
    p, t, tube = meshes.torus()
    f = direction_field(MeshGeometry.of(p, t), symmetry=4)
    c = np.abs((f.direction * tube).sum(axis=1))
    s = np.sqrt(np.clip(1 - c**2, 0, 1))
    ang = np.degrees(np.arccos(np.clip(np.maximum(c, s), 0, 1)))  # to the nearer of tube and ring
    assert np.median(ang) <= 10
    assert _edge_change_deg(MeshGeometry.of(p, t), f).mean() <= 5


def test_untidy_mesh_gives_a_finite_unit_field():
    p, t, _ = untidy_mesh()
    f = direction_field(MeshGeometry.of(p, t), (0, 0, 1))
    assert np.isfinite(f.direction).all() and np.isfinite(f.angle).all()
    assert np.allclose(np.linalg.norm(f.direction, axis=1), 1)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"symmetry": 3}, "symmetry"),
        ({"smoothing": 0.0}, "smoothing"),
        ({"smoothing": float("nan")}, "smoothing"),
        ({"guide": (0, 0, 0)}, "guide"),
        ({"guide": (0, np.nan, 1)}, "guide"),
        ({"guide": (1, 0)}, "guide"),
        ({"guide_weight": -1.0}, "guide_weight"),
        ({"guide": np.zeros((5, 3))}, "guide"),
        ({"guide": np.full((12 * 6, 3), np.nan)}, "guide"),
    ],
)
def test_bad_parameters_are_refused(kwargs, match):
    p, t, _ = meshes.torus(nu=12, nv=6)
    with pytest.raises(ValueError, match=match):
        direction_field(MeshGeometry.of(p, t), **kwargs)


def test_field_is_carried_smoothly_onto_flat_parts_without_a_guide():
    p, t, across, flat = meshes.folded_strip()
    geo = MeshGeometry.of(p, t)
    f = direction_field(geo)
    assert np.median(f.anisotropy[flat]) < 0.1 < np.median(f.anisotropy[~flat])
    # The flat parts have no target of their own: they take the fold's direction, across the strip.
    assert np.median(_line_angle_deg(f.direction[flat], across[flat])) <= 10
    assert np.median(_line_angle_deg(f.direction[~flat], across[~flat])) <= 10
    assert _edge_change_deg(geo, f).mean() <= 2
