"""The three schemes look as the paper's Figure 4 describes them: the threshold scheme's strokes are solid
ink with grey only at their edges, the six-tone blend greys whole strokes (the demo scene, small).

The figure measured is the mid-grey share of inked pixels (core/measure.py). Anti-aliased edges are part
of it, and they are most of a thin pen line's pixels: the TAM's own finest level, exactly anti-aliased at
one texel per pixel, already has that share, and on this still texels are no larger than pixels. So the
threshold render is held to the TAM's own share (it adds no grey of its own), and the blends above it.
The default 1.2-texel strokes are nearly all edge, so the six-tone blend's greying of whole strokes is
measured with strokes that have cores (2.4 texels), as well.

Close up, where texels are larger than pixels, the volume and threshold schemes cut strokes to solid ink
(glsl/lib_edge.glsl): measured on a plane at one, two and four pixels per texel, in grey and in colour.
"""

from __future__ import annotations

import numpy as np
import pytest
from PIL import Image

from helpers.render_scene import SCENE_PRELUDE, darkness, tam_file
from helpers.samples import COLOR_PALETTE
from helpers.snippets import snippet
from tam_hatching.core import measure

pytestmark = pytest.mark.blender

SCRIPT = snippet("crispness/script")


@pytest.mark.slow
def test_threshold_strokes_are_crisp_and_the_six_tone_blend_greys_them(bpy_run, tmp_path):
    res = bpy_run(SCRIPT, args=[str(tmp_path)]).result
    tam, wide = res.pop("tam"), res.pop("wide tam")
    share = {k: v["mid_grey"] for k, v in res.items()}
    print({k: round(v, 3) for k, v in share.items()}, "TAMs' own:", round(tam, 3), round(wide, 3))
    for scheme in res.values():
        assert scheme["ink"] > 0.01  # the models are hatched
    for strokes, own in (("default", tam), ("wide", wide)):
        # No grey beyond the strokes' own anti-aliasing (render 0.549 against the TAM's 0.567 with the
        # default strokes, 0.379 against 0.385 with the wide ones).
        assert share[f"{strokes} THRESHOLD"] <= own
        # The volume blends two columns: no crisper than the thresholds, which show one. Strokes grow
        # (core/generate.py), so neighbouring columns differ mostly at the ends of growing strokes and
        # the blend greys little more (0.555 against 0.549 with the default strokes).
        assert share[f"{strokes} VOLUME"] > share[f"{strokes} THRESHOLD"] - 0.005
        assert share[f"{strokes} VOLUME"] < share[f"{strokes} BLEND6"]
    # The six-tone blend greys whole strokes that the threshold scheme draws solid, where strokes have
    # cores to grey: 1.18x here (with the default 1.2-texel strokes edges dominate both: 1.03x).
    assert share["wide BLEND6"] >= 1.15 * share["wide THRESHOLD"]


CLOSE_UP = SCENE_PRELUDE + snippet("crispness/close_up")


def test_magnified_strokes_are_solid_ink_with_pixel_wide_edges(bpy_run, tmp_path, tmp_path_factory):
    """Close up, where a texel covers several pixels, the GPU's bilinear blend of a 1.2-texel stroke is a
    grey ramp: the six-tone blend shows it (Figure 4's grey strokes); the threshold and volume schemes cut
    it at 0.5, looked up at a darkness that keeps the tone (pack.edge_tones, pack.volume_edge_tones),
    leaving grey only at the edges.
    """
    tam = tam_file(tmp_path_factory)
    paths = bpy_run(CLOSE_UP, args=[str(tmp_path), str(tam), "VOLUME,THRESHOLD,BLEND6"]).result
    share = {k: measure.mid_grey_share(np.asarray(Image.open(p).convert("L"))) for k, p in paths.items()}
    dark = {k: float(darkness(p).mean()) for k, p in paths.items()}
    print({k: round(v, 3) for k, v in share.items()}, {k: round(v, 4) for k, v in dark.items()})
    # One texel per pixel: nothing to cut, every scheme shows the TAM's own anti-aliasing.
    assert abs(share["THRESHOLD 1"] - share["BLEND6 1"]) < 0.03
    assert abs(share["VOLUME 1"] - share["BLEND6 1"]) < 0.03
    for mag in (2, 4):
        for scheme in ("THRESHOLD", "VOLUME"):
            cut = share[f"{scheme} {mag}"]
            assert cut <= 0.35  # 0.79 before strokes were cut (as the six-tone blend's)
            assert share[f"BLEND6 {mag}"] >= 1.5 * cut
            # The cut keeps the tone: against the same scheme one texel per pixel, and the six-tone blend.
            assert abs(dark[f"{scheme} {mag}"] - dark[f"{scheme} 1"]) < 0.02
            assert abs(dark[f"{scheme} {mag}"] - dark[f"BLEND6 {mag}"]) < 0.02
        assert share[f"THRESHOLD {mag}"] <= share[f"VOLUME {mag}"] + 0.02  # the thresholds show one column
    for scheme in ("THRESHOLD", "VOLUME"):
        assert share[f"{scheme} 4"] < share[f"{scheme} 2"]  # the edges stay a pixel wide as strokes widen


@pytest.mark.slow
def test_colour_tams_keep_their_colours_close_up(bpy_run, tmp_path, tmp_path_factory):
    """A colour TAM's light inks are solid strokes with little darkness: a cut by darkness would take them
    away (the mean blue rose from 67 to 111 of 255 at 4 pixels per texel when it did), so colour TAMs
    are not cut.
    """
    tam = tam_file(tmp_path_factory, palette=COLOR_PALETTE)
    paths = bpy_run(CLOSE_UP, args=[str(tmp_path), str(tam), "VOLUME"]).result
    mean = {
        k: np.asarray(Image.open(p).convert("RGB"), np.float64).reshape(-1, 3).mean(axis=0)
        for k, p in paths.items()
    }
    print({k: v.round(1) for k, v in mean.items()})
    assert np.abs(mean["VOLUME 4"] - mean["VOLUME 1"]).max() < 8


STILL = snippet("crispness/still")


@pytest.mark.slow
def test_the_schemes_still_twice_the_size_is_the_same_drawing_with_crisp_strokes(bpy_run, tmp_path):
    """The demo's schemes still is rendered at twice the frame size.  With Relative stroke size (the
    default) strokes are drawn twice as wide there, a level's texels two pixels across, so the volume and
    threshold schemes cut them (lib_edge.glsl): the same drawing as at the frame size, sharper, with solid
    strokes, and the six-tone blend's strokes grey beside them, as in the paper's Figure 4.  With Absolute
    stroke size the larger still draws finer strokes instead, mostly edge.
    """
    paths = bpy_run(STILL, args=[str(tmp_path)]).result
    share = {k: measure.mid_grey_share(np.asarray(Image.open(p).convert("L"))) for k, p in paths.items()}
    dark = {k: darkness(p) for k, p in paths.items()}
    small = dark["RELATIVE 100 THRESHOLD"]

    def halved(d):  # a 2x still, averaged 2 x 2 down to the frame size
        return d.reshape(d.shape[0] // 2, 2, d.shape[1] // 2, 2).mean(axis=(1, 3))

    models = small > 0.05  # around the models (the paper is white)
    models |= np.roll(models, 3, 0) | np.roll(models, -3, 0) | np.roll(models, 3, 1) | np.roll(models, -3, 1)

    def strokes(d):  # the strokes without the light and shade: less the mean of 7 x 7 pixels around
        shifted = [np.roll(d, (y, x), (0, 1)) for y in range(-3, 4) for x in range(-3, 4)]
        return (d - np.mean(shifted, axis=0))[models]

    same = {
        k: float(np.corrcoef(strokes(halved(d)), strokes(small))[0, 1]) for k, d in dark.items() if "200" in k
    }
    tone = {k: float(halved(d)[models].mean()) for k, d in dark.items() if "200" in k}
    print(
        {k: round(v, 3) for k, v in share.items()},
        "against the frame size:",
        {k: round(v, 3) for k, v in same.items()},
    )
    print(
        "darkness around the models:",
        round(float(small[models].mean()), 4),
        {k: round(v, 4) for k, v in tone.items()},
    )
    for scheme in ("THRESHOLD", "VOLUME"):
        assert share[f"RELATIVE 200 {scheme}"] <= 0.35  # 0.55 at the frame size (strokes there are edge)
        assert share["RELATIVE 200 BLEND6"] >= 1.5 * share[f"RELATIVE 200 {scheme}"]
        # The tone kept (0.508 against 0.519 with the volume; 0.510 before the octaves and the continuous
        # anisotropic level of detail).
        assert abs(tone[f"RELATIVE 200 {scheme}"] - small[models].mean()) < 0.02
    # The same drawing: the larger still's strokes, brought down to the frame size, are the frame-size
    # still's; Absolute draws other, finer strokes.
    # (Measured, strokes' correlation with the frame-size still's: 0.84 Relative, 0.72 Absolute, whose finer
    # levels hold the coarser ones' strokes too: TAM levels nest.)
    assert (
        same["RELATIVE 200 THRESHOLD"] > 0.8
        and same["ABSOLUTE 200 THRESHOLD"] < same["RELATIVE 200 THRESHOLD"] - 0.06
    )
    assert share["ABSOLUTE 200 THRESHOLD"] > 0.38  # finer strokes, mostly edge (the cut is not what does it)
