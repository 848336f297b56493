"""Measures of strokes that follow the form, shared by the lapped-patch tests of the engine and the EEVEE
group: the strokes' local direction from the darkness' structure tensor, the angle to a surface's
principal directions on a grid of pixels, the orientation disorder, and the snippet that ray-casts those
directions from Blender.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from helpers import meshes
from helpers.render_scene import blur
from helpers.snippets import snippet

# Snippet text (files under helpers/snippets/form/, which say what they define and need):
# PRINCIPAL_DIRECTIONS, principal_directions(ob, step, torus=True), the screen angles of a torus' principal
# directions per grid pixel; TORUS_VIEW, the form tests' orthographic view of a torus and add_torus(), with
# PRINCIPAL_DIRECTIONS after it; RIGGED_TUBE, the deformation tests' scene of a tube bound to a bone, with
# a shape key.
PRINCIPAL_DIRECTIONS = snippet("form/principal_directions_prelude")
TORUS_VIEW = snippet("form/torus_view_prelude") + PRINCIPAL_DIRECTIONS
RIGGED_TUBE = snippet("form/rigged_tube_prelude")


def tube_file(folder: Path) -> Path:
    """The RIGGED_TUBE snippet's tube (helpers.meshes.cylinder) as a JSON file in ``folder``."""
    p, t = meshes.cylinder(radius=0.5, height=2.0, nu=64, nv=40)[:2]
    path = folder / "tube.json"
    path.write_text(json.dumps({"positions": p.tolist(), "triangles": t.tolist()}))
    return path


def tube_inside(res: int, shift: float = 0.3) -> np.ndarray:
    """Pixels of a RIGGED_TUBE frame inside the tube at rest and moved ``shift`` m along x, 4 px from
    its outline (rows: z from the top, columns: x).
    """
    px = (np.arange(res) + 0.5 - res / 2) / 100.0
    inside_x = (px > -0.65 + shift + 0.04) & (px < 0.35 - 0.04)
    return (np.abs(px) < 1.0 - 0.04)[:, None] & inside_x[None, :]


def tensor(d: np.ndarray, sigma: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The darkness' structure tensor (Jxx, Jxy, Jyy) averaged over a Gaussian of sigma px."""
    gy, gx = np.gradient(d)
    return blur(gx * gx, sigma), blur(gx * gy, sigma), blur(gy * gy, sigma)


def stroke_angles(d: np.ndarray, sigma: float = 2.0) -> np.ndarray:
    """The strokes' local direction per pixel, degrees (image x right, y down): the structure tensor's weak
    axis, across the darkness' gradient.
    """
    jxx, jxy, jyy = tensor(d, sigma)
    return np.degrees(0.5 * np.arctan2(2 * jxy, jxx - jyy)) + 90.0


def disorder_map(d: np.ndarray, sigma: float = 4.0, spread: float = 6.0) -> np.ndarray:
    """1 - coherence of the doubled-angle stroke field (the structure tensor's direction at `sigma` px,
    as unit vectors) averaged over `spread` px, per pixel.
    """
    jxx, jxy, jyy = tensor(d, sigma)
    z = (jxx - jyy) + 2j * jxy
    z = z / np.maximum(np.abs(z), 1e-12)
    z = blur(z.real, spread) + 1j * blur(z.imag, spread)
    return 1.0 - np.abs(z)


def stroke_end_maps(d: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Per pixel: |darkness gradient| along the local stroke direction (large where strokes end) and across
    it (large on every stroke's sides); their ratio over a region counts its stroke ends against its strokes.
    """
    gy, gx = np.gradient(blur(d, 0.7))
    jxx, jxy, jyy = tensor(d, 3.0)
    a = 0.5 * np.arctan2(2 * jxy, jxx - jyy) + np.pi / 2
    return np.abs(gx * np.cos(a) + gy * np.sin(a)), np.abs(gy * np.cos(a) - gx * np.sin(a))


def hatched(d: np.ndarray, spread: float = 6.0) -> np.ndarray:
    """Pixels where strokes show: neither paper nor solid ink around them."""
    m = blur(d, spread)
    return (m > 0.08) & (m < 0.8) & (blur((d > 0.02).astype(float), spread) > 0.05)


def interior(hit: np.ndarray, cells: int = 4) -> np.ndarray:
    """Grid cells whose neighbours within `cells` are all on the surface (away from outlines, whose edge
    against the background is no stroke).
    """
    out = hit.copy()
    for dy in range(-cells, cells + 1):
        for dx in range(-cells, cells + 1):
            out &= np.roll(np.roll(hit, dy, axis=0), dx, axis=1)
    return out


def grid(a: np.ndarray, step: int, shape: tuple[int, ...]) -> np.ndarray:
    """Every `step`-th pixel (from step // 2), cut to the grid's shape."""
    return a[step // 2 :: step, step // 2 :: step][: shape[0], : shape[1]]


def angle_error(d: np.ndarray, directions: np.ndarray, mask: np.ndarray, step: int) -> np.ndarray:
    """Per grid pixel in mask: the angle between the strokes and the nearer of the two principal
    directions (degrees, 0 to 90).
    """
    a = grid(stroke_angles(d), step, mask.shape)
    diff = np.abs((a[None] - directions + 90.0) % 180.0 - 90.0)
    return diff.min(axis=0)[mask]
