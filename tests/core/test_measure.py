"""The image measures of core/measure.py on synthetic images whose answer is known."""

from __future__ import annotations

import numpy as np
import pytest

from tam_hatching.core import measure


def _tile(period: int, rng: np.random.Generator) -> np.ndarray:
    return rng.random((period, period))


def test_tiled_pattern_repeats_noise_does_not():
    rng = np.random.default_rng(3)
    tiled = np.tile(_tile(32, rng), (8, 8))[:250, :250]  # 7.8 tiles: not a whole number of periods
    assert measure.repetition(tiled, 32) > 0.98
    assert abs(measure.repetition(rng.random((250, 250)), 32)) < 0.05
    # Halfway between periods a tiled random pattern is uncorrelated.
    assert abs(measure.autocorrelation(tiled)[0, 16]) < 0.05


def test_repetition_finds_a_period_off_the_integer_and_along_y_only():
    rng = np.random.default_rng(4)
    # Rows repeat every 40 px, columns not at all: the measure is the larger of the two axes.
    stripes = np.tile(rng.random((40, 1)), (6, 240)) + 0.1 * rng.random((240, 240))
    assert measure.repetition(stripes, 40) > 0.9
    assert measure.autocorrelation(stripes)[0, 40] > 0.9  # constant along x: every x lag correlates
    # A period of 40.4 px is found within the search window.
    assert measure.repetition(stripes, 40.4) > 0.9


def test_half_replaced_tiles_halve_the_peak_and_the_mask_limits_the_pixels():
    rng = np.random.default_rng(5)
    tiled = np.tile(_tile(32, rng), (8, 8))
    mixed = tiled.copy()
    mixed[:, 128:] = rng.random((256, 128))  # the right half does not repeat
    r = measure.repetition(mixed, 32)
    assert 0.3 < r < 0.7
    # Masked to the left half, the image repeats again.
    mask = np.zeros(mixed.shape, bool)
    mask[:, :128] = True
    assert measure.repetition(mixed, 32, mask=mask) > 0.98


def test_bad_input():
    with pytest.raises(ValueError):
        measure.repetition(np.zeros((50, 50)), 30)  # two periods do not fit
    with pytest.raises(ValueError):
        measure.autocorrelation(np.zeros((8, 8)), mask=np.zeros((4, 4)))
    assert measure.repetition(np.ones((64, 64)), 16) == 0.0  # flat: nothing to correlate


def _lines(
    width: float, angle: float, period: float = 24.0, size: int = 256, offset: float = 0.3
) -> np.ndarray:
    """Parallel lines `width` px wide every `period` px at `angle` degrees to the x axis, anti-aliased
    (each pixel's darkness is its area inside a line, from 8 x 8 samples).
    """
    ss = 8
    c = (np.arange(size * ss) + 0.5) / ss
    y, x = np.meshgrid(c, c, indexing="ij")
    t = np.deg2rad(angle)
    across = np.mod(-x * np.sin(t) + y * np.cos(t) + offset, period)
    ink = np.abs(across - period / 2) < width / 2
    return ink.reshape(size, ss, size, ss).mean(axis=(1, 3))


ANGLES = (0, 10, 30, 45, 60, 117)


@pytest.mark.parametrize("angle", ANGLES)
def test_stroke_widths_read_the_width_of_lines_at_any_angle(angle):
    found = {}
    for width in (1, 2, 4, 8):
        r = measure.stroke_widths(_lines(width, angle))
        assert len(r.widths) >= 32  # of the 64 blocks: lines 8 px wide across blocks' edges are left out
        assert np.all(r.coherence > 0.9)
        found[width] = float(np.median(r.widths))
    print(f"{angle} degrees:", {w: round(v, 3) for w, v in found.items()})
    for width, got in found.items():
        assert got == pytest.approx(width, rel=0.04)
    assert found[8] / found[2] == pytest.approx(4.0, rel=0.04)
    assert found[4] / found[1] == pytest.approx(4.0, rel=0.04)


@pytest.mark.parametrize("angle", (0, 30, 45))
def test_a_line_narrower_than_a_pixel_reads_its_ink_not_the_pixels_it_greys(angle):
    # 0.5 px: one pixel at darkness 0.5, or two at about 0.25, depending on where the line falls.
    for offset in (0.0, 0.25, 0.5):
        got = float(np.median(measure.stroke_widths(_lines(0.5, angle, offset=offset)).widths))
        assert got == pytest.approx(0.5, rel=0.08)


@pytest.mark.parametrize("angle", (0, 30, 80))
def test_an_image_enlarged_twice_reads_twice_as_wide(angle):
    img = _lines(1.5, angle, period=12.0)
    big = np.kron(img[:128, :128], np.ones((2, 2)))
    ratio = np.median(measure.stroke_widths(big).widths) / np.median(measure.stroke_widths(img).widths)
    assert ratio == pytest.approx(2.0, rel=0.05)


def test_stroke_widths_in_a_mask_and_blocks_without_strokes():
    img = _lines(2, 20)
    img[:, 128:] = 0.0  # paper: no block there
    r = measure.stroke_widths(img)
    assert len(r.widths) == 32 and np.all(r.centres[:, 1] < 128)
    # The left half masked off and a 6 px line on the right, inside the mask: only it is measured.
    img[:, 128:] = _lines(6, 20)[:, 128:]
    mask = np.zeros(img.shape, bool)
    mask[:, 128:] = True
    r = measure.stroke_widths(img, mask=mask)
    assert len(r.widths) > 0 and np.all(r.centres[:, 1] > 128)
    assert np.median(r.widths) == pytest.approx(6.0, rel=0.04)
    # Crossed lines have no single direction.
    crossed = np.maximum(_lines(2, 0), _lines(2, 90))
    assert np.median(measure.stroke_widths(crossed).coherence) < 0.2


def test_stroke_widths_bad_input():
    with pytest.raises(ValueError, match="2D"):
        measure.stroke_widths(np.zeros((8, 8, 3)))
    with pytest.raises(ValueError, match="mask"):
        measure.stroke_widths(np.zeros((64, 64)), mask=np.zeros((32, 32), bool))
    with pytest.raises(ValueError, match="no block"):
        measure.stroke_widths(np.zeros((16, 64)))
    assert len(measure.stroke_widths(np.zeros((64, 64))).widths) == 0
