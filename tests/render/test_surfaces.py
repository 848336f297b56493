"""What EEVEE does not draw as a surface, and shadows of point and spot lights: each case rendered by EEVEE
(1 sample) and by the engine in the same Blender, compared by masks.

- a fog box (Volume output only) around the scene: the engine draws the same image as without it, and
  its tone against EEVEE's is no worse than without the box;
- holdout (a hole in the film, alpha 0, as EEVEE), Transparent BSDF, hidden from camera rays (still
  casting its shadow): what changes against the scene without the object is where EEVEE changes;
- backface culling of an open box, a checker alpha image cutting a plane (Closest and Linear), and a
  mesh with a transparent second material slot: coverage masks (film alpha) against EEVEE's;
- shadows of a point and a spot light on the floor: the region darkened by switching the light's shadow
  on, against EEVEE's.
"""

from __future__ import annotations

import numpy as np
import pytest

from helpers.blender import run_bpy
from helpers.render_scene import SCENE_PRELUDE, read_png
from helpers.snippets import snippet

pytestmark = pytest.mark.blender

COMMON = SCENE_PRELUDE + snippet("surfaces/common")

SURFACES = COMMON + snippet("surfaces/surfaces")


def _gray(path: str) -> np.ndarray:
    img = read_png(path).astype(np.float64) / 255.0
    return img[..., :3] @ np.array([0.2126, 0.7152, 0.0722])


def _alpha(path: str) -> np.ndarray:
    return read_png(path)[..., 3] > 127


def _blur(a: np.ndarray, sigma: float) -> np.ndarray:
    """Separable Gaussian blur, edges extended."""
    r = max(int(3 * sigma + 0.5), 1)
    k = np.exp(-0.5 * (np.arange(-r, r + 1) / sigma) ** 2)
    k /= k.sum()
    a = np.pad(a, r, mode="edge")
    a = np.apply_along_axis(np.convolve, 0, a, k, mode="valid")
    return np.apply_along_axis(np.convolve, 1, a, k, mode="valid")


def _iou(a: np.ndarray, b: np.ndarray) -> float:
    union = np.count_nonzero(a | b)
    return np.count_nonzero(a & b) / union if union else 1.0


def _tone_error(eevee: str, engine: str) -> float:
    """Mean blurred tone (display luminance) difference where EEVEE shows a surface."""
    e, t = _gray(eevee), _gray(engine)
    sigma = 0.015 * e.shape[1]
    return float(np.abs(_blur(e, sigma) - _blur(t, sigma))[_alpha(eevee)].mean())


@pytest.mark.slow
def test_surfaces_against_eevee(tmp_path, blender_user_dirs):
    run = run_bpy(SURFACES, args=[str(tmp_path)], user_dirs=blender_user_dirs)
    r = run.result

    # Fog box: not drawn.  Against EEVEE the tone error stays what it is without the box.
    plain_e, plain_t = r["plain"]
    fog_e, fog_t = r["fog"]
    assert np.abs(_gray(fog_t) - _gray(plain_t)).max() == 0.0
    err_plain, err_fog = _tone_error(plain_e, plain_t), _tone_error(fog_e, fog_t)
    print(f"tone error against EEVEE: without the fog box {err_plain:.3f}, with it {err_fog:.3f}")
    assert err_fog <= err_plain + 0.02
    surface = _alpha(plain_e)  # EEVEE too shows the scene through the fog
    assert np.abs(_gray(fog_e) - _gray(plain_e))[surface].mean() < 0.03

    # Holdout: a hole in the film where EEVEE has one (over the surfaces).
    hole_e, hole_t = (~_alpha(p) & _alpha(q) for p, q in zip(r["holdout"], r["plain"], strict=True))
    print("holdout hole IoU", _iou(hole_e, hole_t), np.count_nonzero(hole_e))
    assert np.count_nonzero(hole_e) > 200 and _iou(hole_e, hole_t) > 0.85

    # Transparent: nothing changes; hidden from camera: only its shadow shows, where EEVEE's does.
    for case in ("transparent", "hidden"):
        changed = []
        for case_png, plain_png in zip(r[case], r["plain"], strict=True):
            diff = _blur(_gray(case_png) - _gray(plain_png), 1.0)
            changed.append(np.abs(diff) > 0.1)
        print(
            case,
            "changed pixels EEVEE / engine:",
            [int(np.count_nonzero(c)) for c in changed],
            "IoU",
            _iou(*changed),
        )
        if case == "transparent":
            assert np.count_nonzero(changed[1]) == 0 and np.count_nonzero(changed[0]) < 20
        else:
            assert np.count_nonzero(changed[0]) > 100 and _iou(*changed) > 0.6

    # Coverage: backface culling, alpha images, material slots.
    open_e, open_t = (_alpha(p) for p in r["box_open"])
    culled_t = _alpha(r["box_culled"][1])
    assert _iou(open_e, open_t) > 0.9
    assert np.count_nonzero(open_t & ~culled_t) > 1000  # culling opened the view into the box
    for name in ("box_culled", "alpha_Closest", "two_slots"):
        e, t = (_alpha(p) for p in r[name])
        print(name, "coverage IoU", round(_iou(e, t), 3), "pixels", np.count_nonzero(e), np.count_nonzero(t))
        assert _iou(e, t) > 0.85, name
    plane = _alpha(r["two_slots"][0]).sum() * 2  # the whole plane, both halves
    for name in ("alpha_Closest", "two_slots"):  # about half of the plane is cut away
        assert 0.35 < _alpha(r[name][1]).sum() / plane < 0.65
    # Linear interpolation: fractional alpha at the cell edges, dithered (EEVEE with noise, the engine with
    # an ordered pattern): compare coverage densities, which differ from the Closest ones.
    density = {
        k: [_blur(_alpha(p).astype(float), 1.5) for p in r[k]] for k in ("alpha_Closest", "alpha_Linear")
    }
    linear = float(np.abs(density["alpha_Linear"][0] - density["alpha_Linear"][1]).mean())
    closest = float(np.abs(density["alpha_Linear"][0] - density["alpha_Closest"][1]).mean())
    print(f"linear alpha coverage density error {linear:.3f} (against the closest cut: {closest:.3f})")
    assert linear < 0.05 and linear < 0.6 * closest


SHADOWS = COMMON + snippet("surfaces/shadows")


@pytest.mark.slow
@pytest.mark.parametrize("kind", ["POINT", "SPOT"])
def test_point_and_spot_shadows_against_eevee(kind, tmp_path, blender_user_dirs):
    """The region a light's shadow darkens (its shadow on against off) matches EEVEE's."""
    run = run_bpy(SHADOWS, args=[str(tmp_path), kind], user_dirs=blender_user_dirs)
    r = run.result
    e_on, t_on = (_gray(p) for p in r["shadow"])
    e_off, t_off = (_gray(p) for p in r["none"])
    # Where the shadow takes more than half of the light away; the engine's tone blurred (hatching is no
    # shadow).
    eevee = (e_off > 0.05) & (e_on < 0.5 * e_off)
    t_on, t_off = _blur(t_on, 1.5), _blur(t_off, 1.5)
    engine = (t_off > 0.05) & (t_on < 0.5 * t_off)
    iou = _iou(eevee, engine)
    print(
        kind,
        "shadow pixels EEVEE / engine:",
        np.count_nonzero(eevee),
        np.count_nonzero(engine),
        f"IoU {iou:.3f}",
    )
    assert np.count_nonzero(eevee) > 400
    # 0.81-0.87 at 192 px with two TAM generators' strokes (at 128 px it was 0.69-0.74, held to 0.7: the
    # border pixels, where hatching and a shadow edge cannot agree, were too large a share).
    assert iou > 0.75
