"""One pen width at every distance: beyond the TAM's levels the renderer reads finer or coarser octaves of
it (hatch_frag.glsl, infinite zoom), blended so that tone is kept, strokes stay crisp and nothing pops.

One Blender process renders every scene (helpers/snippets/octave_scenes.py) with the test TAM (three
levels, 128 to 32 texels: a footprint range of 4); stroke width is measured directly, as the ink across
the strokes (measure.stroke_widths), and the World stroke size (the levels alone, as earlier versions drew)
is the control that shows each measure can fail.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from helpers.blender import run_bpy
from helpers.render_scene import SCENE_PRELUDE, darkness, read_png, tam_file
from helpers.snippets import snippet
from tam_hatching.core.measure import mid_grey_share, stroke_widths

pytestmark = pytest.mark.blender

SCRIPT = SCENE_PRELUDE + snippet("octave_scenes")
DARK = 0.35  # octave_scenes.DARK


@pytest.fixture(scope="module")
def renders(tmp_path_factory) -> dict[str, str]:
    out = tmp_path_factory.mktemp("octaves")
    tam = tam_file(tmp_path_factory)
    return run_bpy(SCRIPT, args=[str(tam), str(out)]).result


def _width(path: str, mask: np.ndarray | None = None, block: int = 32, ink_from: float = 0.05) -> float:
    return float(np.median(stroke_widths(darkness(path), mask, block=block, ink_from=ink_from).widths))


def _blocks(d: np.ndarray, b: int = 16) -> np.ndarray:
    h, w = d.shape
    return d[: h // b * b, : w // b * b].reshape(h // b, b, w // b, b).mean(axis=(1, 3))


def test_one_stroke_width_and_the_tone_over_a_256x_range_of_distances(renders):
    lods = sorted((k for k in renders if k.startswith("lod")), key=lambda k: float(k[3:]))
    assert len(lods) == 16
    widths = np.array([_width(renders[k]) for k in lods])
    means = np.array([darkness(renders[k]).mean() for k in lods])
    print("widths:", widths.round(2), "darkness:", means.round(3))
    target = math.exp(np.log(widths).mean())
    assert np.all(widths <= 1.5 * target) and np.all(widths >= target / 1.5)
    assert np.all(np.abs(means - DARK) <= 0.02)
    # Control: the levels alone draw 4.6x wider strokes 8x closer than the range (8.8 px measured).
    assert _width(renders["world-3.000"]) > 1.5 * target


def test_a_close_up_that_fills_the_frame_keeps_the_pen(renders):
    ref = math.exp(np.mean([math.log(_width(renders[k])) for k in renders if k.startswith("lod")]))
    d = darkness(renders["closeup"])
    print("close-up width", _width(renders["closeup"]), "reference", ref, "darkness", d.mean())
    assert ref / 1.5 <= _width(renders["closeup"]) <= 1.5 * ref
    assert abs(d.mean() - DARK) <= 0.03
    # Control: the levels alone draw the whole frame as one or two strokes (no blocks with 4 runs).
    assert len(stroke_widths(darkness(renders["closeup_world"])).widths) == 0


def test_no_popping_between_camera_positions_1_percent_apart(renders):
    changes = {}
    for lod in ("-1.0", "-1.5", "+0.0", "+1.0", "+2.0", "+3.0"):
        a, b = darkness(renders[f"pair{lod}_0"]), darkness(renders[f"pair{lod}_1"])
        changes[lod] = float(np.abs(_blocks(a) - _blocks(b)).max())
    print("largest change of a 16 px block at 1 % closer:", changes)
    # Octave blends (-1.5) swap strokes faster than a level blend (+1.0: 0.012 measured), about 0.03.
    assert max(changes.values()) <= 0.045
    # Control: an octave switched at once (octave 0, the World size, against octave 1 at the same
    # footprint) changes blocks by far more.
    a, b = darkness(renders["pair-1.0_0"]), darkness(renders["world-1.000"])
    assert float(np.abs(_blocks(a) - _blocks(b)).max()) > 2 * 0.045


def test_threshold_output_stays_binary_at_every_octave_blend_weight(renders):
    grey = {w: mid_grey_share(1.0 - darkness(renders[f"threshold{w:.2f}"])) for w in (0, 0.25, 0.5, 0.75, 1)}
    print("mid-grey share of inked pixels by octave blend weight:", grey)
    assert max(grey.values()) <= grey[0] + 0.08
    for w in (0.25, 0.5, 0.75):
        assert abs(darkness(renders[f"threshold{w:.2f}"]).mean() - DARK) <= 0.06
    # Control: a linear blend of the two octaves greys the strokes.
    mix = 0.5 * (darkness(renders["threshold0.00"]) + darkness(renders["threshold1.00"]))
    assert mid_grey_share(1.0 - mix) > grey[0] + 0.3


def test_a_large_floor_is_drawn_with_the_pen_of_the_sphere_on_it(renders):
    sphere = read_png(renders["sphere_alone"])[..., 3] > 250
    floor = (read_png(renders["floor_alone"])[..., 3] > 250) & ~sphere
    # Runs end where the ink falls below 0.15: the floor's strokes, foreshortened, lie closer together
    # than the sphere's, and at 0.05 the anti-aliased edges of neighbours join them into one run (1.60 px
    # against the sphere's 1.05; at 0.15: 1.10 and 1.04, the World control 3.3 and 1.1).
    w = {
        size: tuple(_width(renders[f"floor_{size}"], m, 16, ink_from=0.15) for m in (floor, sphere))
        for size in ("RELATIVE", "WORLD")
    }
    print("(floor, sphere) stroke width:", w)
    floor_w, sphere_w = w["RELATIVE"]
    assert sphere_w / 1.5 <= floor_w <= 1.5 * sphere_w
    floor_w, sphere_w = w["WORLD"]
    assert floor_w > 2.0 * sphere_w  # control: the levels alone draw the floor in bars


def test_broken_uv_maps_render_the_tone_without_black(renders):
    img = read_png(renders["broken_uvs"])[..., :3].astype(np.float64) / 255.0
    assert np.isfinite(img).all()
    d = 1.0 - img.mean(axis=2)
    print("broken UVs: mean darkness", d.mean(), "black share", (d > 0.99).mean())
    assert 0.05 <= d.mean() <= 0.6
    assert (_blocks(d, 8) > 0.95).sum() == 0  # no solid black patch
