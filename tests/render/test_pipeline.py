"""The TAM_HATCHING engine through Blender's render pipeline: real headless renders, real pixels.

Stills and animations, farm determinism (a frame alone equals the same frame of a full run), the TAM
travelling inside the .blend, cameras (orthographic, shift, resolution %), depth between objects,
instances, no UVs / no lights / no camera / empty meshes, extreme resolutions, colour TAMs, per-pixel
modulation, shadows, paper colour and transparency.
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from helpers.blender import run_bpy
from helpers.render_scene import SCENE_PRELUDE, darkness, read_png, tam_file
from helpers.snippets import snippet

pytestmark = pytest.mark.blender

SUZANNE = SCENE_PRELUDE + snippet("pipeline/suzanne")


@pytest.mark.slow
@pytest.mark.smoke
def test_suzanne_all_schemes(tmp_path, blender_user_dirs):
    """Suzanne with the scene's default TAM in the three schemes (also run on bpy 4.5)."""
    run = run_bpy(SUZANNE, args=[str(tmp_path)], user_dirs=blender_user_dirs)
    print("bpy", run.result["version"])
    images = {}
    for scheme, path in run.result["files"].items():
        img = read_png(path)
        assert img.shape == (160, 160, 4)
        assert np.array_equal(img[..., 0], img[..., 1]) and np.array_equal(img[..., 1], img[..., 2])
        assert (img[:8, :8, :3] == 255).all()  # paper around the object, exactly
        d = darkness(path)
        on = d > 0.0
        assert 0.05 < on.mean() < 0.8  # the head covers part of the frame
        assert d.max() > 0.7 and np.percentile(d[on], 10) < 0.3  # ink and light both present
        images[scheme] = d
    assert not np.array_equal(images["VOLUME"], images["THRESHOLD"])
    assert not np.array_equal(images["VOLUME"], images["BLEND6"])
    # Per-vertex (Gouraud) tone: a different image with about the same tone on a finely tessellated head.
    gouraud = darkness(run.result["gouraud"])
    assert not np.array_equal(gouraud, images["VOLUME"])
    assert abs(gouraud.mean() - images["VOLUME"].mean()) < 0.03


ANIMATION_SAVE = SCENE_PRELUDE + snippet("pipeline/animation_save")

ANIMATION_ONE_FRAME = snippet("pipeline/animation_one_frame")


@pytest.mark.slow
def test_animation_and_farm_determinism(tmp_path, tmp_path_factory, blender_user_dirs):
    tam = tam_file(tmp_path_factory)
    blend = tmp_path / "anim.blend"
    out = tmp_path / "frames"
    out.mkdir()
    run = run_bpy(ANIMATION_SAVE, args=[str(tam), str(blend), str(out)], user_dirs=blender_user_dirs)
    assert run.result == [f"full_{f:04d}.png" for f in range(1, 5)]
    frames = [read_png(out / f"full_{f:04d}.png") for f in range(1, 5)]
    for a, b in itertools.pairwise(frames):
        assert not np.array_equal(a, b)  # the sphere moves

    # A new process that knows only the .blend renders frame 3 alone: identical pixels, and the TAM
    # came out of the file.
    run = run_bpy(ANIMATION_ONE_FRAME, args=[str(blend), str(out)], user_dirs=blender_user_dirs)
    assert run.result["sizes"] == [128, 64, 32] and run.result["tones"] == 63
    assert "anim" in run.result["carriers"]
    alone = read_png(out / "alone_3.png")
    assert np.array_equal(alone, frames[2])


EDGE_CASES = SCENE_PRELUDE + snippet("pipeline/edge_cases")


@pytest.mark.slow
def test_edge_cases(tmp_path, blender_user_dirs):
    run = run_bpy(EDGE_CASES, args=[str(tmp_path)], user_dirs=blender_user_dirs)
    r = run.result
    assert "camera" in r["no_camera"].lower()
    assert darkness(r["no_lights"]).max() == 0.0  # facing the headlight: paper
    tilted = darkness(r["no_lights_tilted"])
    assert 0.3 < tilted[tilted > 0].mean() < 0.7  # 1 - cos 60 = 0.5
    no_uv = darkness(r["no_uvs"])
    assert no_uv.max() > 0.5 and (no_uv > 0).mean() > 0.2
    assert np.array_equal(darkness(r["empty"]), no_uv)  # empty meshes add nothing
    assert read_png(r["one_pixel"]).shape[:2] == (1, 1)
    huge = read_png(r["huge"])
    assert huge.shape[:2] == (4096, 4096) and huge[..., :3].min() < 100


CAMERAS = SCENE_PRELUDE + snippet("pipeline/cameras")


def _centroid(path) -> tuple[float, float]:
    d = darkness(path)
    ys, xs = np.nonzero(d > 0.2)
    return float(xs.mean()), float(ys.mean())


def test_cameras(tmp_path, blender_user_dirs):
    r = run_bpy(CAMERAS, args=[str(tmp_path)], user_dirs=blender_user_dirs).result
    x, y = _centroid(r["ortho"])
    assert abs(x - 59.5) < 1.5 and abs(y - 39.5) < 1.5
    # Ortho scale 4 over 120 px: the 0.5-wide square spans 15 px.
    cols = np.nonzero((darkness(r["ortho"]) > 0.2).any(axis=0))[0]
    assert 13 <= len(cols) <= 17
    # Shift 0.25 of the larger dimension moves the view right: the square moves 30 px left.
    xs, ys = _centroid(r["ortho_shift"])
    assert abs(xs - (59.5 - 30.0)) < 1.5 and abs(ys - y) < 1.0
    xp, yp = _centroid(r["persp"])
    assert abs(xp - 59.5) < 1.5 and abs(yp - 39.5) < 1.5
    # Shift y -0.2 (of the larger dimension, 120 px) moves the view down: the square 24 px up (row 0 top).
    xq, yq = _centroid(r["persp_shift"])
    assert abs(yq - (39.5 - 24.0)) < 1.5 and abs(xq - xp) < 1.0
    assert read_png(r["half"]).shape[:2] == (40, 60)


DEPTH_INSTANCES = SCENE_PRELUDE + snippet("pipeline/depth_instances")


def test_depth_and_instances(tmp_path, blender_user_dirs):
    r = run_bpy(DEPTH_INSTANCES, args=[str(tmp_path)], user_dirs=blender_user_dirs).result
    d = darkness(r["depth"])
    assert d[45:55, 45:55].mean() > 0.8  # the front square
    assert d[15:25, 15:25].max() == 0.0  # the white back plane (ambient 1)
    assert darkness(r["hidden"])[45:55, 45:55].max() == 0.0
    inst = darkness(r["instances"]) > 0.5
    # 3 squares of 20 px in a row at y = 0 and again at y = +3 (rows 15..35 from the top)
    centres = [20, 50, 80]
    for cx in centres:
        assert inst[47:53, cx - 3 : cx + 3].mean() > 0.8, cx
        assert inst[17:23, cx - 3 : cx + 3].mean() > 0.8, cx
    assert inst[5:10, :].mean() < 0.05


LOOKS = SCENE_PRELUDE + snippet("pipeline/looks")


@pytest.mark.slow
def test_looks(tmp_path, tmp_path_factory, blender_user_dirs):
    grey = tam_file(tmp_path_factory)
    colour = tam_file(tmp_path_factory, tones=32, palette="#1b3a6b,#b5452b")
    r = run_bpy(LOOKS, args=[str(grey), str(colour), str(tmp_path)], user_dirs=blender_user_dirs).result

    c = read_png(r["colour"])[..., :3].astype(int)
    assert np.abs(c[..., 0] - c[..., 2]).max() > 40  # coloured strokes, not grey

    paper = read_png(r["paper"])
    assert tuple(paper[2, 2, :3]) == (255, 204, 153)  # 255 * (1, 0.8, 0.6)
    transparent = read_png(r["transparent"])
    assert transparent[2, 2, 3] == 0 and transparent[48, 48, 3] == 255

    plain, mod = darkness(r["unmodulated"]), darkness(r["modulated"])
    left, right = np.s_[:, 8:40], np.s_[:, 56:88]
    assert abs(plain[left].mean() - plain[right].mean()) < 0.05
    # Image black on the left: the light there is halved (strength 0.5), darkness 1 - 0.75 * 0.5.
    assert abs(mod[left].mean() - 0.625) < 0.05
    assert abs(mod[right].mean() - plain[right].mean()) < 0.02

    lit, shadowed = darkness(r["no_shadow"]), darkness(r["shadow"])
    strip = np.s_[36:60, 64:72]  # beside the small plane (x 0.3..0.55): in its shadow
    away = np.s_[4:20, 4:40]
    expected = 1.0 - 1.0 / np.sqrt(1.25)  # lit at cos = 1 / |(0.5, 0, -1)|
    assert abs(lit[strip].mean() - expected) < 0.05
    assert shadowed[strip].mean() > 0.9
    assert abs(shadowed[away].mean() - lit[away].mean()) < 0.01


LINES = SCENE_PRELUDE + snippet("pipeline/lines")


@pytest.mark.slow
def test_lines(tmp_path, blender_user_dirs):
    r = run_bpy(LINES, args=[str(tmp_path)], user_dirs=blender_user_dirs).result
    assert darkness(r["off"]).max() == 0.0
    sil, cre = darkness(r["silhouette"]) > 0.5, darkness(r["creases"]) > 0.5
    assert sil.sum() > 100  # the outline
    assert not sil[40:56, 40:56].any()  # the centre corner is inside the outline
    assert cre.sum() > sil.sum() + 40 and cre[40:56, 40:56].any()  # the crease crosses the middle
    red = read_png(r["red"])[..., :3].astype(int)
    assert ((red[..., 0] == 255) & (red[..., 1] < 60)).sum() > 100


# A plane filling the frame under a sun straight above (full light), modulated by stripes of 130 cycles
# across the image, 8 texels each: about one per pixel on screen. Sampled at full resolution they alias
# into two broad dark and light bands across the frame; filtered (mip levels picked from the UV
# derivatives) they read as their mean, like a flat image of that luminance.
MIP_STRIPES = SCENE_PRELUDE + snippet("pipeline/mip_stripes")


def test_a_modulation_image_small_on_screen_is_filtered(tmp_path, tmp_path_factory, blender_user_dirs):
    tam = tam_file(tmp_path_factory)
    r = run_bpy(MIP_STRIPES, args=[str(tmp_path), str(tam)], user_dirs=blender_user_dirs).result
    stripes, flat = darkness(r["stripes"]), darkness(r["flat"])
    # Tone in 16-pixel-wide columns: hatching averages out, the 64-pixel aliasing bands would not.
    bands = stripes.reshape(128, 8, 16).mean(axis=(0, 2))
    flat_bands = flat.reshape(128, 8, 16).mean(axis=(0, 2))
    assert abs(stripes.mean() - flat.mean()) < 0.03, (stripes.mean(), flat.mean())
    assert np.abs(bands - flat_bands).max() < 0.06, (bands, flat_bands)
