"""Tone reproduction of the rendering schemes, measured on real headless renders.

- fidelity: a plane facing the camera, one sun at the angle giving darkness d (1 - cos theta), at three
  distances so that three TAM levels are used; mean rendered darkness within 0.02 of d;
- coherence: raising darkness by 1/64 never makes a pixel lighter by more than 1/255;
- Figure 4 of Webb et al. 2002: grey strokes are most frequent with the six-tone blend, least with
  thresholds;
- strokes keep their size on screen while the object moves away (level of detail from UV derivatives).
"""

from __future__ import annotations

import numpy as np
import pytest

from helpers.blender import run_bpy
from helpers.render_scene import SCENE_PRELUDE, darkness, enlarged, stroke_spacing, stroke_width, tam_file
from helpers.snippets import snippet

pytestmark = pytest.mark.blender

# Visible width of a 50 mm lens on a 36 mm sensor at distance 1: 36 / 50.
WIDTH_PER_DISTANCE = 36.0 / 50.0

FIDELITY = SCENE_PRELUDE + snippet("tone/fidelity")


@pytest.mark.slow
@pytest.mark.parametrize("scheme", ["VOLUME", "THRESHOLD", "VOLUME:paper", "BLEND6"])
def test_tone_fidelity(scheme, tmp_path, tmp_path_factory, blender_user_dirs):
    """Rendered darkness against the target, at column tones and between columns. The paper layout (Webb
    2002's interleaved tones) reaches only its level's darkest slice: with 63 tones 63/64 at level 0, 62/64
    at level 1, 60/64 at level 2 (its loss of tone range, Sec. 3.1). The six-tone blend mixes two of its
    six images, whose tones are measured: its tone too is the target's.
    """
    tam = tam_file(tmp_path_factory)
    run = run_bpy(FIDELITY, args=[str(tam), scheme, str(tmp_path)], user_dirs=blender_user_dirs)
    rows = np.array(run.result)
    target = rows[:, 1].copy()
    errors = np.abs(rows[:, 2] - target)
    if scheme.endswith(":paper"):
        # Where two octaves of the TAM are blended (a footprint just past the coarsest level, as at
        # distance 4) their darkest slices multiply and reach past one level's: between cap and target.
        darkest = {1.0: 63 / 64, 2.0: 62 / 64, 4.0: 60 / 64}
        capped = np.minimum(target, [darkest[d] for d in rows[:, 0]])
        errors = np.maximum(capped - rows[:, 2], rows[:, 2] - target).clip(0.0)
    for dist in (1.0, 2.0, 4.0):
        sel = rows[:, 0] == dist
        print(scheme, f"distance {dist}:", " ".join(f"{d:.3f}->{m:.3f}" for _, d, m in rows[sel]))
    print(scheme, "max |error|", errors.max())
    assert errors.max() < 0.02, rows[errors.argmax()]
    # Between columns the error stays below one column step (1/64): the volume blends the two columns; the
    # threshold scheme switches each texel midway between them, so it may show either (half a step, plus
    # what merging transitions into 7 bins costs at the coarse levels).
    between = np.isclose((rows[:, 1] * 128) % 8, 1.0)
    assert between.sum() == 3 * 16
    assert errors[between].max() < 1 / 64, rows[between][errors[between].argmax()]
    # Pure paper at darkness 0 at every level.
    assert np.all(rows[rows[:, 1] == 0.0, 2] == 0.0)


COHERENCE = SCENE_PRELUDE + snippet("tone/coherence")


@pytest.mark.parametrize("scheme", ["VOLUME", "THRESHOLD"])
def test_tone_coherence(scheme, tmp_path, tmp_path_factory, blender_user_dirs):
    tam = tam_file(tmp_path_factory)
    run = run_bpy(COHERENCE, args=[str(tam), scheme, str(tmp_path)], user_dirs=blender_user_dirs)
    worst = 0.0
    for before, after in run.result:
        d0, d1 = darkness(before), darkness(after)
        assert d1.mean() > d0.mean()  # the offset took effect
        worst = max(worst, float((d0 - d1).max()))
    print(scheme, "largest lightening of a pixel:", worst * 255, "/ 255")
    assert worst <= 1.0 / 255.0 + 1e-9


FIGURE4 = SCENE_PRELUDE + snippet("tone/figure4")


FIG4_BIAS = 0.0


def test_figure4_grey_strokes(tmp_path, tmp_path_factory, blender_user_dirs):
    """Among inked pixels (darkness > 0.15) where the local tone is about 0.5 (Gaussian-blurred darkness
    in 0.3..0.7), the share of mid-grey ones (darkness 0.15..0.85): blend6 > volume > thresholds.
    """
    from PIL import Image, ImageFilter

    tam = tam_file(tmp_path_factory)
    run = run_bpy(FIGURE4, args=[str(tam), str(tmp_path), str(FIG4_BIAS)], user_dirs=blender_user_dirs)
    fractions, local = {}, {}
    for scheme, png in run.result.items():
        grey_img = Image.open(png).convert("L")
        d = 1.0 - np.asarray(grey_img, np.float64) / 255.0
        blurred = 1.0 - np.asarray(grey_img.filter(ImageFilter.GaussianBlur(5)), np.float64) / 255.0
        mid_tone = (blurred > 0.3) & (blurred < 0.7)
        inked = mid_tone & (d > 0.15)
        grey = inked & (d < 0.85)
        fractions[scheme] = float(grey.sum() / max(inked.sum(), 1))
        local[scheme] = float(d[mid_tone].mean())
    print("mid-grey share of inked pixels at tone ~0.5:", {k: round(v, 3) for k, v in fractions.items()})
    print("mean darkness of those regions:", {k: round(v, 3) for k, v in local.items()})
    assert fractions["BLEND6"] > fractions["VOLUME"] > fractions["THRESHOLD"]


STROKE_SIZE = SCENE_PRELUDE + snippet("tone/stroke_size")


def test_constant_stroke_size(tmp_path, tmp_path_factory, blender_user_dirs):
    tam = tam_file(tmp_path_factory)
    run = run_bpy(STROKE_SIZE, args=[str(tam), str(tmp_path)], user_dirs=blender_user_dirs)
    images = [darkness(p) for p in run.result]
    closest, near, far = (stroke_spacing(d) for d in images)
    print(f"stroke spacing: {closest:.2f} px at distance 0.25, {near:.2f} px at 1, {far:.2f} px at 4")
    w_closest, w_near, w_far = (stroke_width(d) for d in images)
    w_enlarged = stroke_width(enlarged(images[1]))
    print(
        f"stroke width: {w_closest:.2f} px at distance 0.25, {w_near:.2f} px at 1, {w_far:.2f} px at 4; "
        f"the distance-1 image enlarged 2x {w_enlarged:.2f} px"
    )
    # From 1 to 4 the shader moves two levels coarser: strokes keep their size on screen (widths 1.39 and
    # 1.40 px, spacing 4.6 and 5.0 px). Closer than 1 there is no finer level: the finest is read at a finer
    # octave (hatch_frag.glsl), and strokes keep their size there too (1.33 px, spacing 4.6 px; before the
    # octaves they grew 4x on screen: the width read 3.2x, the spacing 2.4x).
    assert max(w_closest, w_near, w_far) / min(w_closest, w_near, w_far) < 1.4
    assert max(closest, near, far) / min(closest, near, far) < 1.5
    # Control for the width measure: a level of detail one level off draws the strokes 2x as wide, which it
    # reads as 1.9x, past its bound (the spacing measure reads such a 2x change as about 1.4x, which its
    # bound of 1.5 lets through).
    assert w_enlarged / w_near > 1.4 * 1.2
