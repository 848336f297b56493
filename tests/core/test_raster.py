"""Coverage and compositing: areas, wrap-around, supersampling, constant width across levels."""

import numpy as np
import pytest

from tam_hatching.core import raster
from tam_hatching.core.strokes import Stroke


def _tile(stroke: Stroke, size: int) -> np.ndarray:
    return raster.coverage(stroke, size).tile()


def test_area_of_a_straight_stroke_is_its_capsule_area():
    size, width = 256, 3.0
    s = Stroke([[0.2, 0.3], [0.7, 0.5]], widths=width, opacity=1.0)
    length_px = s.length * size
    expected = length_px * width + np.pi * (width / 2) ** 2
    assert _tile(s, size).sum() == pytest.approx(expected, rel=0.01)


def _brute(stroke: Stroke, size: int, ss: int = 16) -> np.ndarray:
    """Area coverage by brute force: ss x ss samples per pixel, inside the union of the polyline's tapered
    capsules (the stroke's outline), times the opacity at the nearest point.
    """
    xy = np.column_stack([stroke.points[:, 0] * size, (1 - stroke.points[:, 1]) * size])
    hw, op = stroke.widths / 2, stroke.opacity
    c = (np.arange(size * ss) + 0.5) / ss
    x, y = np.meshgrid(c, c)
    ink = np.zeros_like(x)
    for k in range(max(len(xy) - 1, 1)):
        a, b = xy[k], xy[min(k + 1, len(xy) - 1)]
        d = b - a
        l2 = d @ d
        t = np.clip(((x - a[0]) * d[0] + (y - a[1]) * d[1]) / l2, 0, 1) if l2 > 0 else np.zeros_like(x)
        j = min(k + 1, len(xy) - 1)
        inside = np.hypot(x - a[0] - t * d[0], y - a[1] - t * d[1]) <= hw[k] + t * (hw[j] - hw[k])
        ink = np.maximum(ink, np.where(inside, op[k] + t * (op[j] - op[k]), 0))
    return ink.reshape(size, ss, size, ss).mean(axis=(1, 3))


@pytest.mark.parametrize(
    "stroke",
    [
        Stroke([[0.1, 0.1], [0.3, 0.25], [0.45, 0.2]], widths=[1.0, 2.2, 0.8], opacity=[0.9, 1.0, 0.7]),
        Stroke([[0.2, 0.3], [0.7, 0.5]], widths=3.0, opacity=1.0),  # long diagonal: the bounding box is large
        Stroke([[0.1, 0.5], [0.9, 0.52]], widths=1.0, opacity=1.0),  # thinner than a pixel's diagonal
        Stroke([[0.5, 0.5]], widths=3.0, opacity=1.0),  # a dot
        Stroke(
            np.column_stack([np.linspace(0.1, 0.6, 9), 0.3 + 0.03 * np.sin(np.linspace(0, 3, 9))]),
            widths=2.4 * np.array([0.3, 0.7, 1, 1, 1, 1, 1, 0.7, 0.3]),
            opacity=1.0,
        ),  # curved, tapered
    ],
)
def test_coverage_is_the_area_inside_the_outline(stroke):
    size = 64
    tile, brute = _tile(stroke, size), _brute(stroke, size)
    err = np.abs(tile - brute)
    # Exact for straight edges; the round ends are taken as their tangent lines, a few percent of a pixel off
    # for the thinnest strokes; ink in total within a few percent.
    assert err.mean() < 5e-4
    assert np.count_nonzero(err > 0.05) <= 4
    assert err.max() < 0.2
    assert tile.sum() == pytest.approx(brute.sum(), rel=0.05)


def test_strokes_wrap_around_the_tile():
    size = 64
    a = Stroke([[0.8, 0.9], [1.2, 1.05]], widths=2.0, opacity=1.0)  # crosses the right and top edges
    b = Stroke(a.points - 0.5, widths=2.0, opacity=1.0)  # the same stroke half a tile away
    ta, tb = _tile(a, size), _tile(b, size)
    np.testing.assert_allclose(np.roll(tb, (-size // 2, size // 2), axis=(0, 1)), ta, atol=1e-6)
    assert ta[0].sum() > 0 and ta[:, 0].sum() > 0  # ink on both sides of the seam


def test_width_stays_in_texels_and_length_scales_with_the_level():
    s = Stroke([[0.2, 0.5], [0.6, 0.5]], widths=2.0, opacity=1.0)
    fine, coarse = _tile(s, 256), _tile(s, 64)
    # Horizontal stroke: ink per column is its width in texels, at both levels.
    assert fine[:, 80].sum() == pytest.approx(2.0, abs=0.05)
    assert coarse[:, 25].sum() == pytest.approx(2.0, abs=0.05)
    span = lambda t: np.count_nonzero(t.sum(axis=0) > 1.0)  # noqa: E731
    assert span(fine) == pytest.approx(4 * span(coarse), abs=4)


def test_ink_darkens_overlaps_and_chalk_does_not():
    v = np.ones((1, 1, 1), np.float32)
    a = np.full((1, 1), 0.5, np.float32)
    black = np.zeros(1)
    ink = raster.composite(raster.composite(v, a, black, "ink"), a, black, "ink")
    chalk = raster.composite(raster.composite(v, a, black, "chalk"), a, black, "chalk")
    assert 1 - ink.item() == pytest.approx(0.75)  # 1 - (1 - a)(1 - b)
    assert 1 - chalk.item() == pytest.approx(0.5)  # max(a, b)


def test_a_stroke_drawn_on_inks_what_the_longer_stroke_alone_would():
    short = Stroke([[0.1, 0.3], [0.4, 0.45]], widths=1.6, opacity=1.0)
    long = Stroke([[0.1, 0.3], [0.5, 0.5], [0.8, 0.65]], widths=1.6, opacity=1.0)
    size, black = 64, np.zeros(1)
    a, b = raster.coverage(short, size), raster.coverage(long, size)

    def draw(*patches: raster.Patch) -> np.ndarray:
        v = np.ones((size * size, 1), np.float32)
        for patch in patches:
            v[patch.index] = raster.composite(v[patch.index], patch.alpha, black, "ink")
        return v

    alone = draw(b)
    np.testing.assert_allclose(draw(a, raster.drawn_on(b, a, "ink")), alone, atol=1e-6)
    # The control: the longer stroke composited over the shorter inks the shared edges twice.
    assert (alone - draw(a, b)).max() > 0.1
    # Chalk does not darken overlaps: drawn on, a stroke is its own coverage.
    assert raster.drawn_on(b, a, "chalk") is b


@pytest.mark.parametrize(
    "kwargs",
    [
        {"points": [[0, 0], [np.nan, 1]], "widths": 1, "opacity": 1},
        {"points": [[0, 0], [1, 1]], "widths": -1, "opacity": 1},
        {"points": [[0, 0], [1, 1]], "widths": 1, "opacity": 2},
        {"points": np.zeros((0, 2)), "widths": 1, "opacity": 1},
    ],
)
def test_bad_strokes_are_refused(kwargs):
    with pytest.raises(ValueError):
        Stroke(**kwargs)
