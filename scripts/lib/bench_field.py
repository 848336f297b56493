"""Direction field and lapped patches: time per stage at 50k faces, and how well u follows the field
(figures printed, nothing asserted).
"""

from __future__ import annotations

import os
import platform
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "tests"))
from helpers import meshes
from tam_hatching.core.direction_field import direction_field
from tam_hatching.core.lapped import lapped_patches
from tam_hatching.core.mesh_geometry import MeshGeometry

TILES_PER_UNIT = 8.0


def _bumpy_sphere(nu: int, nv: int):
    """A sphere with low bumps: curvature directions that turn, so the field has curl."""
    p, t = meshes.sphere(1.0, nu, nv)
    r = np.linalg.norm(p, axis=1)
    lon, lat = np.arctan2(p[:, 1], p[:, 0]), np.arcsin(np.clip(p[:, 2] / r, -1, 1))
    return p * (1 + 0.12 * np.sin(3 * lon) * np.cos(2 * lat))[:, None], t


def _fit(geo, field, lp) -> str:
    """Median and 90th-percentile angle of grad u (slot 0) to the field, and |grad u| / scale p10-p90."""
    p, t, n = geo.positions, geo.triangles, geo.face_normal
    grad = 0
    for c in range(3):
        e = p[t[:, (c + 2) % 3]] - p[t[:, (c + 1) % 3]]
        grad = grad + np.cross(n, e) / (2 * geo.face_area)[:, None] * lp.corner_uv[:, c, 0, :1]
    d = field.direction[t]
    d = d * np.where((d * d[:, :1]).sum(axis=2) < 0, -1.0, 1.0)[:, :, None]
    f = d.sum(axis=1)
    f -= (f * n).sum(axis=1, keepdims=True) * n
    f /= np.linalg.norm(f, axis=1, keepdims=True)
    norm = np.linalg.norm(grad, axis=1)
    ang = np.degrees(np.arccos(np.clip(np.abs((grad * f).sum(axis=1)) / norm, 0, 1)))
    s10, s90 = np.percentile(norm / lp.tiles_per_unit, [10, 90])
    return f"{np.median(ang):5.2f} {np.percentile(ang, 90):6.2f}  {s10:.3f}-{s90:.3f}"


def _timed(fn, *args, **kwargs):
    """The result of fn, wall seconds and this process' CPU seconds (the CPU figure is the one that
    other processes sharing the machine inflate least).
    """
    w, c = time.perf_counter(), time.process_time()
    out = fn(*args, **kwargs)
    return out, time.perf_counter() - w, time.process_time() - c


def main() -> None:
    print(f"machine: {platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}")
    print(f"load average at start: {os.getloadavg()[0]:.1f} (a shared machine: wall times grow with it)")
    print(f"target: 50k faces, field + patches in 3 s or less; {TILES_PER_UNIT} tiles per unit")
    print("seconds as wall/CPU; angle of grad u (slot 0) to the field, degrees; |grad u| / scale p10-p90\n")
    cases = {
        "torus 400x64": meshes.torus(1.0, 0.35, 400, 64)[:2],
        "bumpy sphere": _bumpy_sphere(200, 130),
    }
    head = f"{'mesh':14s}{'faces':>6s}{'geometry':>11s}{'field':>11s}{'CG it':>6s}{'LSQ it':>7s}"
    print(f"{head}{'patches':>11s}{'patches':>8s}{'pairs/v':>8s}{'total':>11s}  angle med p90  |grad u|/s")
    for name, (pos, tris) in cases.items():
        geo, g_w, g_c = _timed(MeshGeometry.of, pos, tris)
        field, f_w, f_c = _timed(direction_field, geo, (0, 0, 1))
        for iterations in (0, 20):
            lp, l_w, l_c = _timed(lapped_patches, geo, field, TILES_PER_UNIT, iterations=iterations)
            print(
                f"{name:14s}{len(tris):6d}{g_w:6.2f}/{g_c:4.2f}{f_w:6.2f}/{f_c:4.2f}{field.iterations:6d}"
                f"{iterations:7d}{l_w:6.2f}/{l_c:4.2f}{len(lp.seeds):8d}{len(lp.pair_patch) / len(pos):8.2f}"
                f"{g_w + f_w + l_w:6.2f}/{g_c + f_c + l_c:4.2f}  {_fit(geo, field, lp)}"
            )
    print(f"\nload average at end: {os.getloadavg()[0]:.1f}")


if __name__ == "__main__":
    main()
