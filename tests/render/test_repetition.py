"""Wallpaper repetition on a large surface, measured on real headless renders: the autocorrelation peak at
the tile period (core/measure.py ``repetition``) of a plane filling the frame at a mid tone, with the
repetition breaking (per-object tile offset and patches) off and on, through its UV map and through the
box projection.  And the patch borders: strokes must not all end on them (a seam), measured as the change
of darkness along the strokes on the borders against inside the patches.
"""

from __future__ import annotations

import zlib

import numpy as np
import pytest

from helpers.blender import run_bpy
from helpers.render_scene import SCENE_PRELUDE, darkness, tam_file
from helpers.snippets import snippet
from tam_hatching.core import measure

pytestmark = pytest.mark.blender

RES = 384
TILES = 6  # tiles across the frame: a period of 64 px

REPETITION = SCENE_PRELUDE + snippet("repetition/repetition")


def _hash22(p: np.ndarray) -> np.ndarray:
    """hatch_frag.glsl's hash22, in float32."""
    p = p.astype(np.float32)
    p3 = p[..., [0, 1, 0]] * np.array([0.1031, 0.1030, 0.0973], np.float32)
    p3 -= np.floor(p3)
    p3 += (p3 * (p3[..., [1, 2, 0]] + np.float32(33.33))).sum(-1, keepdims=True)
    h = (p3[..., [0, 0]] + p3[..., [1, 2]]) * p3[..., [2, 1]]
    return h - np.floor(h)


def _patches(st: np.ndarray, seed: float, patch: float = 2.0) -> tuple[np.ndarray, np.ndarray]:
    """A reference of hatch_frag.glsl's patch cells at stroke-space points, by a search of the 25 nearest
    sites of its jittered triangular lattice (the shader takes the three corners of the lattice triangle
    instead): the distance to the nearest border in tiles (half the gap of squared distances to the two
    nearest sites), and the parity of the nearest site's lattice position.
    """
    side = np.sqrt(2.0 / np.sqrt(3.0))
    row = side * np.sqrt(3.0) / 2.0
    p = st / patch
    p = p + 0.25 * np.sin(p[..., ::-1] * np.array([2.7, 2.3]) + seed)
    v = p[..., 1] / row
    c = np.floor(np.stack([p[..., 0] / side - 0.5 * v, v], axis=-1))
    d2, parity = [], []
    for j in range(-2, 3):
        for i in range(-2, 3):
            g = c + np.array([i, j])
            q = np.stack([side * (g[..., 0] + 0.5 * g[..., 1]), row * g[..., 1]], axis=-1)
            q = q + 0.1 * (2.0 * _hash22(g + seed) - 1.0)
            d2.append(((p - q) ** 2).sum(-1))
            parity.append((g.sum(-1) % 2).astype(int))
    d2, parity = np.stack(d2), np.stack(parity)
    order = np.argsort(d2, axis=0)
    near = np.take_along_axis(d2, order[:2], axis=0)
    return (near[1] - near[0]) / 2.0 * patch, np.take_along_axis(parity, order[:1], axis=0)[0]


def _along_strokes(d: np.ndarray) -> np.ndarray:
    """|change of darkness along the strokes| per pixel (their direction: the structure tensor's weak
    axis over the whole image): low along strokes, high where they end.
    """
    gy, gx = np.gradient(d)
    tensor = np.array([[np.mean(gx * gx), np.mean(gx * gy)], [np.mean(gx * gy), np.mean(gy * gy)]])
    u = np.linalg.eigh(tensor)[1][:, 0]
    return np.abs(gx * u[0] + gy * u[1])


def _seam(d: np.ndarray, dist_px: np.ndarray) -> float:
    """Change along the strokes within 1.5 px of a patch border over that inside the patches (1: no seam)."""
    a = _along_strokes(d)
    return float(a[dist_px < 1.5].mean() / a[dist_px > 0.3 * RES / TILES].mean())


@pytest.mark.slow
def test_repetition_drops_and_tone_is_kept(tmp_path, tmp_path_factory, blender_user_dirs):
    tam = tam_file(tmp_path_factory)
    run = run_bpy(
        REPETITION, args=[str(tam), str(tmp_path), str(RES), str(TILES)], user_dirs=blender_user_dirs
    )
    period = RES / TILES
    # Stroke space at pixel centres: UVs 0..1 (times the island's turn and offset), object xy -1..1.
    x = (np.arange(RES) + 0.5) / RES
    uv = np.stack(np.meshgrid(x, 1.0 - x), axis=-1)
    island = run.result["island"]
    st = {"uv": island[2] * uv * TILES + island[:2], "box": (2.0 * uv - 1.0) * (TILES / 2.0)}
    seed = np.random.default_rng([zlib.crc32(b"Plane"), 0]).random(3)[2] * 256.0  # pipeline.tile_vary
    for mapping in ("uv", "box"):
        off, on = (darkness(run.result[f"{mapping} {k}"]) for k in ("off", "on"))
        r_off, r_on = measure.repetition(off, period), measure.repetition(on, period)
        dist, parity = _patches(st[mapping], seed)
        dist_px = dist * period
        seam = _seam(on, dist_px)
        # The control: the render with the tiling off, cut on the same borders between two offsets.
        shifted = np.roll(off, (int(0.37 * period), int(0.61 * period)), axis=(0, 1))
        hard = _seam(np.where(parity == 0, off, shifted), dist_px)
        means = f"{off.mean():.4f}, {on.mean():.4f}"
        print(
            f"{mapping}: repetition off {r_off:.3f}, on {r_on:.3f}; seam {seam:.2f} (hard cut {hard:.2f}); "
            f"mean darkness {means}"
        )
        assert hard > 1.4  # the measure sees strokes cut on the borders
        assert seam < 1.3
        assert r_off > 0.8  # the control: one tile repeated across the plane
        assert r_on < 0.3 * r_off
        assert abs(on.mean() - off.mean()) < 0.02
        assert abs(on.mean() - 0.5) < 0.03
