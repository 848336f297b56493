"""Packing for the three schemes, the threshold reference evaluator, and memory figures."""

import numpy as np
import pytest

from helpers.samples import COLOR_PALETTE, sample
from tam_hatching.core import measure, pack
from tam_hatching.core.tam import Tam, default_tones


def _fake(tones: int, sizes: tuple[int, ...]) -> Tam:
    """A TAM of the right shape whose pixels are irrelevant (memory and layout checks)."""
    imgs = [np.full((tones, s, s), 255, np.uint8) for s in sizes]
    return Tam(sizes=sizes, tones=default_tones(tones), images=imgs)


def test_full_volume_keeps_every_tone_at_every_level():
    tam = sample("hatch")
    v = pack.volume(tam, "full")
    for lv, s in enumerate(tam.sizes):
        assert v.levels[lv].shape == (16, s, s, 1)
        np.testing.assert_array_equal(v.levels[lv][..., 0], tam.images[lv])
        np.testing.assert_array_equal(v.tones[lv], tam.tones)


def test_paper_layout_puts_each_tone_in_exactly_one_level():
    tam = _fake(127, (256, 128, 64, 32))
    v = pack.volume(tam, "paper")
    assert [lv.shape[0] for lv in v.levels] == [64, 32, 16, 8]
    np.testing.assert_allclose(v.tones[0], np.arange(1, 128, 2) / 128)  # 1/128, 3/128 ... 127/128
    np.testing.assert_allclose(v.tones[1], np.arange(1, 64, 2) / 64)  # 1/64, 3/64 ... 63/64
    all_tones = np.concatenate(v.tones)
    assert len(np.unique(all_tones)) == len(all_tones) == 120


def test_colour_volume_holds_rgb():
    tam = sample("stipple", palette=COLOR_PALETTE)
    v = pack.volume(tam)
    assert v.levels[0].shape[-1] == 3
    assert v.gpu_bytes == sum(16 * s * s * 4 for s in tam.sizes)


def test_threshold_packing_layout_and_bins():
    tam = sample("hatch")
    tp = pack.thresholds(tam)
    edges = tp.bin_edges
    assert len(edges) == 8 and edges[0] == 0 and edges[-1] == 1
    widths = np.diff(edges)
    assert (np.diff(widths) < 0).all()  # narrower toward the dark end
    for lv, s in enumerate(tam.sizes):
        tex = tp.levels[lv]
        assert tex.shape == (4, s, s, 4) and tex.dtype == np.uint8
        x = np.concatenate([tex[0], tex[1][..., :3]], axis=-1) / 255
        h = np.concatenate([tex[2], tex[3][..., :3]], axis=-1)
        # One transition per bin, lying in that bin. Empty bins too hold a position in the bin (borrowed
        # from neighbours), so that the GPU's blend of positions never drags a real transition late.
        for b in range(7):
            assert ((x[..., b] >= edges[b] - 1.5 / 255) & (x[..., b] <= edges[b + 1] + 1.5 / 255)).all()
        # Heights add up to the darkest image's darkness exactly (integer steps of 1/255).
        np.testing.assert_array_equal(h.sum(axis=-1), 255 - tam.images[lv][-1].astype(int))
        assert (tex[1][..., 3] == 255).all() and (tex[3][..., 3] == 255).all()  # mask channels


def test_empty_bins_borrow_their_neighbours_positions():
    tam = sample("hatch")
    tex = pack.thresholds(tam).levels[0]
    x = np.concatenate([tex[0], tex[1][..., :3]], axis=-1).astype(float)
    h = np.concatenate([tex[2], tex[3][..., :3]], axis=-1)
    b = 1
    empty = h[..., b] == 0
    assert empty.any() and (~empty).any()
    # Where an empty texel touches a used one, it takes (about) the used neighbours' position.
    up = np.roll(np.where(empty, np.nan, x[..., b]), 1, axis=0)
    near = empty & ~np.isnan(up)
    bin_width = 255 * (pack.bin_edges()[2] - pack.bin_edges()[1])
    assert np.nanmean(np.abs(x[..., b][near] - up[near])) < 0.25 * bin_width


def test_threshold_evaluator_is_exact_at_the_ends():
    tam = sample("hatch")
    tp = pack.thresholds(tam)
    for lv in range(len(tam.sizes)):
        assert pack.evaluate_thresholds(tp.levels[lv], 0.0).max() == 0  # paper at tone 0
        darkest = 1 - tam.images[lv][-1] / 255
        np.testing.assert_allclose(pack.evaluate_thresholds(tp.levels[lv], 1.0), darkest, atol=1e-6)


@pytest.mark.slow
@pytest.mark.parametrize("style", ["hatch", "stipple"])
def test_magnified_strokes_cut_at_their_lookup_tone_keep_the_tone_and_lose_their_grey(style):
    """Magnified 4x (a pixel grid finer than the texels, unlike the random places the lookup tones are
    measured at), the taps' blend looked up at edge_tones(d) and cut at EDGE_INK covers d's share;
    the plain blend is mostly grey.  The lookup tone rises with d, so ink still grows with darkness.
    """
    tam = sample(style, tones=32)
    tp = pack.thresholds(tam)
    assert tp.edge_tones.shape == (len(tam.sizes), pack.EDGE_SAMPLES)  # each level its own
    worst = []
    for level, lookup in zip(tp.levels, tp.edge_tones, strict=True):
        assert lookup[0] == 0 and (np.diff(lookup) >= 0).all()
        s = level.shape[1]
        g = (np.arange(4 * s) + 0.5) / 4 - 0.5
        points = np.stack(np.meshgrid(g, g), axis=-1).reshape(-1, 2)
        errors = []
        for tone in np.linspace(0.05, 0.95, 37):
            share = np.clip(pack.evaluate_thresholds(level, tone), 0, 1).mean()
            at = float(np.interp(tone, np.linspace(0, 1, len(lookup)), lookup))
            errors.append((pack.magnified_ink(level, at, points) > pack.EDGE_INK).mean() - share)
            if tone < 0.8 and s == tam.sizes[0]:
                blend = pack.magnified_ink(level, tone, points)
                inked = blend > 0.15
                assert ((blend < 0.85) & inked).sum() > 0.5 * inked.sum()  # a plain magnified lookup
        # Both sides step from column to column, at different tones: each within about a column step
        # (1/32), on average far less.  Measured, both styles: finest level 0.028 at most, 0.010-0.011
        # mean, under 0.001 overall; the 32-texel level (1024 texels) 0.036 at most, 0.013 mean.
        err = np.asarray(errors)
        print(s, np.abs(err).max().round(4), np.abs(err).mean().round(4), err.mean().round(4))
        worst.append(np.abs(err).max())
        assert np.abs(err).mean() < 0.015 and abs(err.mean()) < 0.004
    assert worst[0] < 1 / 32 and max(worst) < 0.04


@pytest.mark.parametrize("style", ["hatch", "stipple", "chalk"])
def test_threshold_reconstruction_error_is_bounded(style):
    tam = sample(style)
    tp = pack.thresholds(tam)
    err = measure.threshold_errors(tam, tp)
    print(
        f"\n{style}: mean |thresholds - volume| per level",
        err.mean(axis=1).round(4),
        "worst",
        err.max().round(4),
    )
    for lv in range(len(tam.sizes)):
        dark = 1 - tam.images[lv].astype(np.float64) / 255
        tones = pack.level_tones(255 - tam.images[lv].astype(np.int16))
        mids = pack.transition_tones(tones)
        for j, t in enumerate(tones):
            # A texel can only be wrong by the ink its tone's bin holds: the bin's transitions were merged
            # into one, placed at one of them. So the mean error is at most the darkness the bin spans.
            b = np.searchsorted(tp.bin_edges, t, side="right") - 1
            in_bin = np.nonzero((mids >= tp.bin_edges[b]) & (mids < tp.bin_edges[b + 1]))[0]
            lo = dark[in_bin[0] - 1] if in_bin[0] > 0 else np.zeros_like(dark[0])
            span = (dark[in_bin[-1]] - lo).mean()
            assert err[lv, j] <= span + 1e-6
    # In practice far less: strokes rarely cross a texel twice within one bin. 0.03 is a fifth of a
    # bin's mean span at 16 tones, and twice what these styles measure.
    assert err.mean() < 0.03


def test_six_tone_packing():
    tam = sample("hatch")
    six = pack.six_tone(tam)
    assert len(six.tones) == 6 and (np.diff(six.tones) > 0).all() and six.tones[-1] == tam.tones[-1]
    for lv, s in enumerate(tam.sizes):
        assert six.levels[lv].shape == (2, s, s, 3)
        np.testing.assert_array_equal(six.levels[lv][1][..., 2], tam.images[lv][six.columns[5]])


def test_memory_targets_for_the_default_tam():
    rows = dict(pack.memory_table(_fake(64, (256, 128, 64, 32))))
    assert rows["volume (full)"] == 64 * (256**2 + 128**2 + 64**2 + 32**2) < 6_000_000
    assert rows["thresholds (7 bins)"] == 16 * (256**2 + 128**2 + 64**2 + 32**2) <= 1_800_000
    assert rows["six-tone"] == 8 * (256**2 + 128**2 + 64**2 + 32**2)


def test_memory_before_generation_is_what_the_packs_take():
    # The figure the interface shows for a size not yet generated: the real packs' bytes, grey and colour,
    # with the paper layout where the tones allow it.
    for tam in (sample("hatch"), sample("stipple", palette=COLOR_PALETTE), _fake(15, (64, 32, 16, 8))):
        paper = pack.paper_layout_error(len(tam.tones), len(tam.sizes)) is None
        packs = {f"volume ({lay})": pack.volume(tam, lay) for lay in pack.LAYOUTS if paper or lay == "full"}
        packs["thresholds (7 bins)"] = pack.thresholds(tam)
        packs["six-tone"] = pack.six_tone(tam)
        want = {name: p.gpu_bytes for name, p in packs.items()}
        assert dict(pack.memory(tam.sizes, len(tam.tones), tam.is_color)) == want, tam.sizes
    assert pack.memory_text((256, 128, 64, 32), 64) == "5.6 MB volume, 1.4 MB thresholds"
    assert pack.memory_text((512, 256, 128, 64, 32), 64) == "22.3 MB volume, 5.6 MB thresholds"


def test_paper_layout_needs_enough_tones():
    with pytest.raises(ValueError, match="paper layout"):
        pack.volume(_fake(3, (64, 32, 16)), "paper")
    # 64 tones on 4 levels: the interleave would leave out the darkest column (64) and others.
    with pytest.raises(ValueError, match=r"2\^k - 1 tones.*has 64"):
        pack.volume(_fake(64, (256, 128, 64, 32)), "paper")
    assert "volume (paper)" not in dict(pack.memory_table(_fake(64, (256, 128, 64, 32))))


def test_paper_layout_with_2_to_the_levels_minus_1_tones_keeps_every_column():
    v = pack.volume(_fake(15, (64, 32, 16, 8)), "paper")
    assert [len(t) for t in v.tones] == [8, 4, 2, 1]
    np.testing.assert_allclose(np.sort(np.concatenate(v.tones)), default_tones(15))


def test_thresholds_switch_at_the_measured_tones_as_the_volume_does():
    # A halftone TAM that misses its targets: measured 0.1, 0.15, 0.5, 0.85 against 0.2, 0.4, 0.6, 0.8.
    # Each column must appear at its measured tone in both schemes (the volume's slices are looked up by
    # measured darkness), not at its target.
    r = np.random.default_rng(0).random((64, 64))
    r = (np.argsort(np.argsort(r.ravel())).reshape(64, 64) + 0.5) / 4096  # exact quantiles
    measured = np.array([0.1, 0.15, 0.5, 0.85])
    imgs = [np.where(r[None] < measured[:, None, None], 0, 255).astype(np.uint8)]
    tam = Tam(sizes=(64,), tones=np.array([0.2, 0.4, 0.6, 0.8]), images=imgs)
    np.testing.assert_allclose(tam.achieved[0], measured, atol=1e-3)
    tp = pack.thresholds(tam)
    for j, t in enumerate(tam.achieved[0]):
        out = pack.evaluate_thresholds(tp.levels[0], t + 1e-4)
        np.testing.assert_allclose(out.mean(), measured[j], atol=1e-3)
    assert measure.threshold_errors(tam, tp).max() < 1e-6
    with pytest.raises(ValueError, match="layout"):
        pack.volume(_fake(4, (64,)), "diagonal")


@pytest.mark.parametrize("style", ["hatch", "color"])
def test_volume_atlas_tiles_borders_and_tones(style):
    """Tile k of a level's atlas is slice k - 1 (tile 0 paper), rows flipped to count from the bottom, with a
    one-texel border copied from the opposite edge; its tone is the slice's measured darkness.
    """
    tam = sample("hatch", palette=COLOR_PALETTE) if style == "color" else sample("hatch")
    atlases = pack.volume_atlas(tam)
    vp = pack.volume(tam)
    for lv, (atlas, stack) in enumerate(zip(atlases, vp.levels, strict=True)):
        s, p = atlas.size, atlas.size + 2
        assert atlas.tiles == len(tam.tones) + 1 and atlas.cols * atlas.rows >= atlas.tiles
        assert atlas.image.shape == (atlas.rows * p, atlas.cols * p, stack.shape[3])
        for k in (0, 1, atlas.tiles - 1):
            r, c = divmod(k, atlas.cols)
            tile = atlas.image[r * p : (r + 1) * p, c * p : (c + 1) * p]
            want = np.full_like(stack[0], 255) if k == 0 else stack[k - 1]
            np.testing.assert_array_equal(tile[1:-1, 1:-1], want[::-1])
            np.testing.assert_array_equal(tile[0, 1:-1], tile[-2, 1:-1])  # wrapped border
            np.testing.assert_array_equal(tile[1:-1, -1], tile[1:-1, 1])
        np.testing.assert_allclose(atlas.tones, tam.achieved[lv], atol=1e-9)
        assert atlas.tones.max() > 0.5 and s == tam.sizes[lv]
