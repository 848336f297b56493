"""Automatic generation: nesting, tone targets, determinism, styles, colour paths, bad input."""

import numpy as np
import pytest

from helpers.samples import COLOR_PALETTE, sample
from tam_hatching.core import measure, tamfile
from tam_hatching.core.generate import generate
from tam_hatching.core.palette import palette_color, parse_palette
from tam_hatching.core.raster import coverage, stroke_image
from tam_hatching.core.rebuild import rebuild_images
from tam_hatching.core.strokes import Stroke
from tam_hatching.core.styles import STYLES, StyleParams, propose, style_params, width_profile
from tam_hatching.core.tam import tone_tolerance


@pytest.mark.slow
@pytest.mark.parametrize("style", STYLES)
def test_every_style_nests_in_tone_and_scale(style):
    tam = sample(style)
    lighter = [
        (lv, j)
        for lv, img in enumerate(tam.images)
        for j in range(1, len(img))
        if (img[j].astype(int) > img[j - 1]).any()
    ]
    assert lighter == []  # no pixel gets lighter toward darker tones
    cols = tam.stroke_columns
    assert (cols[:, 1:] >= cols[:, :-1]).all()  # a coarse level's stroke is in the finer one, as early
    assert (cols[:, -1] < len(tam.tones)).sum() < (cols[:, 0] < len(tam.tones)).sum()  # coarse needs fewer
    # The stored images are exactly the strokes the membership rule puts in them.
    for stored, again in zip(tam.images, rebuild_images(tam), strict=True):
        np.testing.assert_array_equal(stored, again)


@pytest.mark.parametrize("style", STYLES)
def test_every_style_reaches_its_tones(style):
    tam = sample(style)
    err = np.abs(tam.achieved - tam.tones[None])
    for lv, size in enumerate(tam.sizes):
        assert err[lv].max() <= tone_tolerance(size), (size, err[lv].max())
    assert tam.reached.all()


@pytest.mark.slow
def test_default_tam_sizes_and_tones_hit_their_targets():
    tam = generate("hatch", tones=32, seed=5)
    assert tam.sizes == (512, 256, 128, 64, 32)
    err = np.abs(tam.achieved - tam.tones[None])
    assert err[:4].max() <= 0.01 and err[4].max() <= 0.02


def test_best_of_n_spaces_strokes_more_evenly_than_one_candidate():
    # The control: one random candidate per stroke, nothing to choose from. The measure must tell the two
    # apart, at the blur of the measure and at a wider one.
    best, one = sample("hatch"), sample("hatch", candidates=1)
    assert best.reached.all() and one.reached.all()
    for sigma in (4.0, 10.0):
        b = measure.spacing_unevenness(best, sigma=sigma)
        o = measure.spacing_unevenness(one, sigma=sigma)
        print(f"sigma {sigma}: best of N {b:.4f}, one candidate {o:.4f}, ratio {b / o:.3f}")
        assert b < 0.7 * o, (sigma, b, o)  # 0.585 and 0.551 measured
    # The level itself (0.037 here, as with one stroke per pass; 0.063 before candidates were cut to their
    # gaps and the largest hole was always tried, 0.067 with one candidate).
    assert measure.spacing_unevenness(best) < 0.045


@pytest.mark.slow
def test_strokes_keep_their_length_at_the_coarse_levels():
    """At 32 px a whole stroke of the default hatch is about two of 64 tones' steps: strokes that start
    there go in as prefixes of their path and grow over the next columns instead of being shortened to
    fit (which left dashes a tenth of the tile long: median 0.12 at the 32 px level).
    """
    tam = generate("hatch", tones=64, seed=1)
    strokes, extends = tam.strokes.to_strokes(), tam.strokes.extends
    cols = tam.stroke_columns
    n_tones = len(tam.tones)
    grown = np.flatnonzero(extends >= 0)
    assert len(grown) > 100
    for k in grown:  # each continues its prefix along the same path, longer, from a later column
        prior = strokes[extends[k]]
        np.testing.assert_allclose(strokes[k].points[0], prior.points[0], atol=1e-12)
        assert strokes[k].length > prior.length
        assert cols[k, 0] > cols[extends[k], 0]
    # Whole strokes: the last prefix of each (no later entry draws on it).
    last = np.setdiff1d(np.arange(len(strokes)), extends[grown])
    assert tam.stroke_count == len(last) < len(strokes)  # what the CLI and the UI report
    coarsest = (cols[last] < n_tones).sum(axis=1) - 1
    length = np.array([strokes[k].length for k in last])
    first_at_32 = length[coarsest == len(tam.sizes) - 1]
    assert len(first_at_32) > 50
    assert np.median(first_at_32) > 0.3, np.median(first_at_32)  # style length 0.35-0.8
    err = np.abs(tam.achieved - tam.tones[None])
    assert err.max() <= 0.5 / 64, err.max(axis=1)  # within half a tone step (0.0054 measured)


def _straight_bar_solid_share(style: str) -> float:
    """Solid share (as measure.solid_share counts it) of one long straight 45-degree bar with the style's
    width, tapered ends and pressure, exactly anti-aliased, averaged over sub-texel offsets: what a stroke
    of that shape can reach.
    """
    p = style_params(style)
    widths = p.width * width_profile(p, 33)
    shares = []
    for off in np.linspace(0.0, 1.0, 7, endpoint=False) / 128:
        pts = np.linspace([0.1 + off, 0.1], [0.6 + off, 0.6], 33)
        a = coverage(Stroke(pts, widths, np.ones(33), np.zeros(3), order=0), 128).alpha
        a = a[a > 0.02]
        shares.append(float((a >= measure.SOLID).mean()))
    return float(np.mean(shares))


def test_pen_strokes_have_solid_cores():
    # Solid ink with anti-aliased edges: inked texels are black but for the edges a stroke of its shape
    # must have (a thin bar is mostly edge: 0.23 of a 1.2-texel bar's texels are solid, 0.33 at 1.6, 0.48
    # at 2.4, before tapering).
    # Crosshatch is measured where it is crossed (past cross_from): at 0.12 it draws hatch's strokes.
    for style, tone in (("hatch", 0.12), ("crosshatch", 0.6)):
        tam = sample(style)
        bar = _straight_bar_solid_share(style)
        share = measure.solid_share(tam, tone=tone)
        print(f"{style} at tone {tone}: solid share {share:.3f}, a straight bar's {bar:.3f}")
        assert share > 0.8 * bar, (style, share, bar)
    # The crosshatch column measured holds two directions (the structure tensor sees no one direction).
    j = int(np.abs(sample("crosshatch").tones - 0.6).argmin())
    crossed = 1.0 - sample("crosshatch").images[0][j].astype(np.float64) / 255.0
    single = 1.0 - sample("hatch").images[0][j].astype(np.float64) / 255.0
    coherence = [float(np.median(measure.stroke_widths(d).coherence)) for d in (crossed, single)]
    print("coherence, crosshatch and hatch at tone 0.6:", coherence)
    assert coherence[0] < 0.5 < coherence[1]


def test_shape_parameters_shape_the_candidates():
    rng = np.random.default_rng(0)
    p = style_params("hatch", taper=0.2, taper_length=0.25, pressure=(1.0, 0.5), curvature=0.0, wobble=0.0)
    c = propose(p, rng, 50, 0.3)
    w = c.widths
    assert w.shape[1] == 9  # points at 0, 1/8, ... 1 along the stroke; the taper ends at 1/4 (index 2)
    # Pressure falls linearly from 1 to 0.5 along the stroke; the ends thin to the taper fraction of it.
    np.testing.assert_allclose(w[:, 0] / w[:, 2], 0.2 / 0.875, rtol=1e-6)
    np.testing.assert_allclose(w[:, 4] / w[:, 2], 0.75 / 0.875, rtol=1e-6)
    np.testing.assert_allclose(w[:, -1] / w[:, 0], 0.5, rtol=1e-6)
    # No curvature, no wobble: every point on the chord.
    chord = c.points[:, -1] - c.points[:, 0]
    rel = c.points - c.points[:, :1]
    cross = chord[:, None, 0] * rel[..., 1] - chord[:, None, 1] * rel[..., 0]
    assert np.abs(cross).max() < 1e-12
    length = np.linalg.norm(chord, axis=1)

    def sideways(**kw) -> np.ndarray:
        q = propose(style_params("hatch", **kw), np.random.default_rng(0), 50, 0.3)
        ch = q.points[:, -1] - q.points[:, 0]
        r = q.points - q.points[:, :1]
        off = (ch[:, None, 0] * r[..., 1] - ch[:, None, 1] * r[..., 0]) / np.linalg.norm(ch, axis=1)[:, None]
        return np.abs(off).max(axis=1) / np.linalg.norm(ch, axis=1)

    bent = sideways(curvature=0.05, wobble=0.0)
    assert bent.max() <= 0.05 + 1e-9 and bent.mean() > 0.015
    shaky = sideways(curvature=0.0, wobble=0.02)
    assert 0.002 < shaky.mean() < 0.02
    assert length.min() > 0


def test_strokes_widen_in_the_deep_shadows():
    # The pen presses harder from SHADOW_FROM on: at black the strokes are shadow_width times as wide.
    def widths(tone: float, **kw) -> np.ndarray:
        return propose(style_params("hatch", **kw), np.random.default_rng(0), 50, tone).widths

    np.testing.assert_array_equal(widths(0.5), widths(0.5, shadow_width=1.0))
    np.testing.assert_allclose(widths(0.9) / widths(0.5), 1.75, rtol=1e-12)
    np.testing.assert_allclose(widths(1.0) / widths(0.5), 2.5, rtol=1e-12)
    np.testing.assert_array_equal(widths(1.0, shadow_width=1.0), widths(0.5))
    # Thin strokes in the darkest tones land mostly on ink: wider ones reach black with far fewer strokes,
    # and the tones before the shadows are the same strokes.
    wide = generate("hatch", tones=16, sizes=(128, 64, 32), seed=3)
    thin = generate("hatch", tones=16, sizes=(128, 64, 32), seed=3, shadow_width=1.0)
    assert wide.reached.all() and thin.reached.all()
    light = int(np.searchsorted(wide.tones, 0.8))
    for a, b in zip(wide.images, thin.images, strict=True):
        np.testing.assert_array_equal(a[:light], b[:light])
    dark = [int((t.stroke_columns[:, 0] >= light).sum()) for t in (wide, thin)]
    assert dark[0] < 0.7 * dark[1], dark
    # A TAM's parameters say what drew it: those saved before this parameter existed drew one width.
    saved = wide.params
    assert StyleParams.from_json(saved) == style_params("hatch")
    older = {k: v for k, v in saved.items() if k != "shadow_width"}
    assert StyleParams.from_json(older).shadow_width == 1.0


def test_a_stroke_image_is_stretched_along_the_stroke(tmp_path):
    from PIL import Image

    # A mark that is solid at its start and fades out toward its end, and blank at its top and bottom rows.
    mark = np.full((16, 64), 255, np.uint8)
    mark[4:12] = np.linspace(0, 255, 64).astype(np.uint8)[None, :]
    path = tmp_path / "mark.png"
    Image.fromarray(mark).save(path)
    img = stroke_image(str(path))
    s = Stroke([[0.1, 0.5], [0.9, 0.5]], widths=6.0, opacity=1.0)
    tile = coverage(s, 64, image=img).tile()
    along = tile.sum(axis=0)
    assert along[10] > 2.5 and along[50] < along[10] / 2  # dark start, light end
    assert tile[:, 30].max() < 0.9 * tile[:, 10].max()
    # A TAM drawn with it reaches its tones and its images are its strokes.
    tam = generate("hatch", tones=4, sizes=(64, 32), image=str(path), width=4.0)
    assert tam.reached.all() and tam.params["image"] == str(path)
    for stored, again in zip(tam.images, rebuild_images(tam), strict=True):
        np.testing.assert_array_equal(stored, again)


def test_a_style_that_cannot_reach_a_tone_says_so():
    # Yellow ink cannot darken paper past yellow's own darkness (about 0.07).
    tam = generate("hatch", tones=[0.03, 0.5], sizes=(64, 32), palette="#ffff00")
    assert tam.reached[:, 0].all()
    assert not tam.reached[:, 1].any()
    assert tam.achieved[:, 1].max() < 0.08
    assert "cannot reach every tone" in measure.report(tam)


def test_same_parameters_give_the_same_bytes_and_the_seed_matters():
    a = generate("crosshatch", tones=8, sizes=(64, 32), seed=11)
    b = generate("crosshatch", tones=8, sizes=(64, 32), seed=11)
    c = generate("crosshatch", tones=8, sizes=(64, 32), seed=12)
    assert tamfile.to_bytes(a) == tamfile.to_bytes(b)
    assert not np.array_equal(a.images[0], c.images[0])


def _directions(tam):
    """Each stroke's end minus its start."""
    off = tam.strokes.offsets
    return tam.strokes.points[off[1:] - 1] - tam.strokes.points[off[:-1]]


def test_crosshatch_adds_its_second_direction_only_from_its_tone():
    tam = sample("crosshatch")
    d = _directions(tam)
    angle = np.degrees(np.arctan2(d[:, 1], d[:, 0])) % 180
    cross = np.abs(angle - 135) < 30
    first = tam.stroke_columns[:, 0]
    from_tone = tam.params["cross_from"]
    assert not cross[tam.tones[first] < from_tone].any()
    assert 0.3 < cross[tam.tones[first] >= from_tone].mean() < 0.7


def test_chalk_uses_chalk_compositing_and_one_direction_in_the_highlights():
    tam = sample("chalk")
    assert tam.params["compositing"] == "chalk"
    d = _directions(tam)
    angle = np.degrees(np.arctan2(d[:, 1], d[:, 0])) % 180
    light = tam.tones[tam.stroke_columns[:, 0]] < tam.params["cross_from"]
    assert np.abs(angle[light] - tam.params["angle"]).max() < 40


@pytest.mark.slow
def test_colour_tam_strokes_follow_the_palette_path():
    tam = sample("stipple", palette=COLOR_PALETTE)
    assert tam.is_color and tam.images[0].shape[-1] == 3
    pal = parse_palette(COLOR_PALETTE)
    first = tam.stroke_columns[:, 0]
    expected = np.array([palette_color(pal, tam.tones[j]) for j in first])
    np.testing.assert_allclose(tam.strokes.colors, expected)
    # Light tones carry the palette's light hue, dark tones its dark one.
    light, dark = tam.images[0][1].reshape(-1, 3), tam.images[0][-1].reshape(-1, 3)
    inked = lambda img: img[img.sum(axis=1) < 600].mean(axis=0)  # noqa: E731
    assert inked(light)[0] > inked(light)[2]  # warm ochre / vermilion strokes
    assert inked(dark).sum() < inked(light).sum()
    assert np.abs(tam.achieved - tam.tones).max() <= 0.02


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"tones": 0}, "tone count"),
        ({"tones": 256}, "tone count"),
        ({"tones": [0.5, 0.4]}, "increasing"),
        ({"tones": []}, "no tones"),
        ({"sizes": (100, 50)}, "powers of two"),
        ({"sizes": (32, 64)}, "decrease"),
        ({"sizes": (2048,)}, "powers of two"),
        ({"style": "watercolour"}, "unknown style"),
        ({"width": float("nan")}, "width"),
        ({"width": -1.0}, "width"),
        ({"candidates": 0}, "candidates"),
        ({"palette": "#12345"}, "rrggbb"),
        ({"spacing": 3}, "unknown style parameter"),
        ({"pressure": ()}, "pressure"),
        ({"pressure": (1.0, -1.0)}, "pressure"),
        ({"curvature": 0.9}, "curvature"),
        ({"wobble": float("nan")}, "wobble"),
        ({"taper_length": 0.7}, "taper length"),
        ({"shadow_width": 0.0}, "shadow width"),
        ({"shadow_width": float("inf")}, "shadow width"),
        ({"image": "/nonexistent/mark.png"}, "does not exist"),
        ({"style": "stipple", "image": "/nonexistent/mark.png"}, "line or arc"),
    ],
)
def test_bad_generation_input_is_refused(kwargs, message):
    kwargs = {"sizes": (32,), "tones": 2, **kwargs}
    with pytest.raises(ValueError, match=message):
        generate(**kwargs)
