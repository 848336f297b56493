"""Render cost of the TAM engine against Workbench and EEVEE on the same scene (figures printed only).

Suzanne of the demo (subdivision level 2, about 15.7k triangles) at 512x512 and 1024x1024, and at
level 4 (about 250k triangles); then GPU texture memory per scheme against the paper's figures.
"""

from __future__ import annotations

import os
import platform
import sys
import time

from _blender import enable_addon

REPEATS = 3


def _time_engine(bpy, scene, engine: str) -> float:
    scene.render.engine = engine
    bpy.ops.render.render()  # warm-up: shader compilation, texture upload, caches
    t0 = time.perf_counter()
    for _ in range(REPEATS):
        bpy.ops.render.render()
    return (time.perf_counter() - t0) / REPEATS


def main() -> int:
    import bpy

    enable_addon()
    from tam_hatching import demo_scene

    print(f"machine: {platform.machine()}, {os.cpu_count()} cores; GPU: Blender's OpenGL context "
          f"(llvmpipe where there is no GPU); {REPEATS} frames after one warm-up, seconds per frame")
    scene = demo_scene.build(frames=2, resolution=(512, 512))
    for name in ("Globe",):
        bpy.data.objects.remove(bpy.data.objects[name])
    suzanne = bpy.data.objects["Suzanne"]
    scene.eevee.taa_render_samples = 1
    print(f"\n{'case':34s}{'TAM':>8s}{'Workbench':>11s}{'EEVEE':>8s}{'TAM/WB':>8s}{'TAM/EEVEE':>10s}")
    cases = [("Suzanne 15.7k tris, 512x512", 2, 512), ("Suzanne 15.7k tris, 1024x1024", 2, 1024),
             ("Suzanne 248k tris, 512x512", 4, 512)]
    for label, level, res in cases:
        suzanne.modifiers["Subdivision"].levels = suzanne.modifiers["Subdivision"].render_levels = level
        scene.render.resolution_x = scene.render.resolution_y = res
        tam = _time_engine(bpy, scene, "TAM_HATCHING")
        wb = _time_engine(bpy, scene, "BLENDER_WORKBENCH")
        ev = _time_engine(bpy, scene, "BLENDER_EEVEE")
        print(f"{label:34s}{tam:8.3f}{wb:11.3f}{ev:8.3f}{tam / wb:8.2f}{tam / ev:10.2f}")
    print("target: TAM at most 1.0x Workbench at 512x512 (aim 0.5x)")

    from tam_hatching import engine, gpu_textures
    from tam_hatching.core import measure

    tam = engine.default_tam("hatch", 64, 256, 4, 1)
    scene.render.engine = "TAM_HATCHING"
    bpy.ops.render.render()  # a GPU context is there after a render
    print("\nGPU texture memory, default TAM (64 tones, 256..32):")
    for scheme in ("VOLUME", "THRESHOLD", "BLEND6"):
        tex = gpu_textures.build_textures(tam, scheme)
        print(f"  {scheme:10s}{tex.gpu_bytes / 1e6:8.2f} MB")
    p = measure.PAPER_BYTES
    print(f"  paper (2002): volume {p['volume'] / 1e6:.1f} MB "
          f"({p['volume with alpha'] / 1e6:.1f} with alpha), "
          f"thresholds {p['thresholds'] / 1e6:.1f} MB, six-tone {p['six-tone'] / 1e6:.1f} MB")
    return 0


if __name__ == "__main__":
    sys.exit(main())
