"""Bake benchmark: a 2,000-stroke Grease Pencil drawing into 64 tones x 4 levels (figures printed, nothing
asserted). Target: under 10 s on 2 cores. Also what the interface feels while a bake runs in its worker
thread: the longest the main thread waits for Python (the GIL), and how soon Esc takes effect.

    scripts/bench bake [--strokes N] [--tones T] [--resolution R] [--levels L]
"""

from __future__ import annotations

import argparse
import os
import platform
import sys
import tempfile
import time

import numpy as np


def _args() -> argparse.Namespace:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--strokes", type=int, default=2000)
    p.add_argument("--tones", type=int, default=64)
    p.add_argument("--resolution", type=int, default=256)
    p.add_argument("--levels", type=int, default=4)
    return p.parse_args()


def _drawing(obj, n: int, seed: int = 0) -> None:
    """N hatching strokes of 10 points, pressure varying along each, as a hand would draw them."""
    rng = np.random.default_rng(seed)
    m = 10
    centre = rng.random((n, 2))
    angle = np.radians(np.where(np.arange(n) < n * 0.6, 45.0, -45.0) + rng.normal(0, 6, n))
    length = rng.uniform(0.15, 0.35, n)
    t = np.linspace(-0.5, 0.5, m)
    d = np.stack([np.cos(angle), np.sin(angle)], axis=-1)
    uv = centre[:, None, :] + t[None, :, None] * length[:, None, None] * d[:, None, :]
    pressure = rng.uniform(0.5, 1.0, n)[:, None] * (0.45 + 0.55 * np.sin(np.pi * (t + 0.5)))[None, :]
    drawing = obj.data.layers["Strokes"].frames[0].drawing
    drawing.add_strokes([m] * n)
    pos = np.zeros((n * m, 3), np.float32)
    pos[:, 0], pos[:, 2] = uv[..., 0].ravel(), uv[..., 1].ravel()
    drawing.attributes["position"].data.foreach_set("vector", pos.ravel())
    for name, values in (
        ("radius", (0.0045 * pressure).ravel()),
        ("opacity", np.repeat(rng.uniform(0.7, 1.0, n), m)),
    ):
        drawing.attributes.new(name, "FLOAT", "POINT")
        drawing.attributes[name].data.foreach_set("value", values.astype(np.float32))


def main() -> None:
    args = _args()
    # Throw-away Blender user folders: the benchmark must not touch the real ones.
    user = tempfile.mkdtemp(prefix="tam-bench-")
    for var in (
        "BLENDER_USER_RESOURCES",
        "BLENDER_USER_CONFIG",
        "BLENDER_USER_SCRIPTS",
        "BLENDER_USER_EXTENSIONS",
        "BLENDER_USER_DATAFILES",
    ):
        os.environ[var] = os.path.join(user, var.lower())
    import importlib

    import bpy

    addon_utils = importlib.import_module("addon_utils")  # importable only once bpy is

    addon_utils.enable("tam_hatching", default_set=False)
    from tam_hatching import jobs
    from tam_hatching.assets import datablocks as tam_assets
    from tam_hatching.authoring import canvas as gpen
    from tam_hatching.core import bake, builtins
    from tam_hatching.core.replay import replay

    print(
        f"machine: {platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}, "
        f"Blender {bpy.app.version_string}"
    )
    sizes = builtins.builtin_sizes(args.resolution, args.levels)
    print(
        f"bake: {args.strokes:,} strokes into {args.tones} tones x {'/'.join(map(str, sizes))} px "
        "(target: under 10 s on 2 cores)\n"
    )
    bpy.ops.wm.read_homefile(use_empty=True)
    bpy.ops.tam.new_canvas()
    canvas = bpy.context.view_layer.objects.active
    _drawing(canvas, args.strokes)

    t0 = time.perf_counter()
    prepared = bake.prepare_strokes(gpen.read_drawing(canvas), sizes[0])
    t_read = time.perf_counter() - t0
    t0 = time.perf_counter()
    bpy.ops.tam.bake_grease_pencil(
        tones=args.tones, resolution=args.resolution, levels=args.levels, unreached="KEEP"
    )
    t_op = time.perf_counter() - t0
    tam = tam_assets.tam_from_block(canvas.tam_hatching.tam)
    t0 = time.perf_counter()
    tam_assets.new_tam(tam, "bench store")
    t_store = time.perf_counter() - t0
    bake._LAST_BAKE.clear()
    t0 = time.perf_counter()
    replay(prepared.strokes, tones=args.tones, sizes=sizes, keep_fraction=0.6)
    t_replay = time.perf_counter() - t0
    print(f"{'bpy.ops.tam.bake_grease_pencil (all of it)':46s}{t_op:8.2f} s")
    print(f"{'  read + check the strokes (main thread)':46s}{t_read:8.2f} s")
    print(f"{'  replay (worker thread when invoked)':46s}{t_replay:8.2f} s")
    print(f"{'  store the TAM + preview (main thread)':46s}{t_store:8.2f} s")
    print(
        f"tones reached: {tam.reached[0].sum()} of {len(tam.tones)} at {sizes[0]} px, "
        f"{tam.reached.mean():.0%} of all images; darkest {tam.achieved[0].max():.3f}\n"
    )

    # The modal path: replay in a Job thread while the main thread wakes every 0.1 s, as the timer does.
    bake._LAST_BAKE.clear()
    strokes = prepared.strokes

    def work(progress):
        return bake.bake_strokes(strokes, args.tones, sizes, "KEEP", "ink", 0.6, 0, progress)

    job = jobs.Job("bench", work).start()
    late = []
    while not job.done:
        t = time.perf_counter()
        time.sleep(0.1)
        late.append(time.perf_counter() - t - 0.1)
    print(
        f"main thread during a threaded bake: {len(late)} timer ticks, latest by {max(late) * 1000:.0f} ms "
        f"(median {np.median(late) * 1000:.0f} ms)"
    )
    bake._LAST_BAKE.clear()
    job = jobs.Job("bench", work).start()
    time.sleep(1.0)
    t = time.perf_counter()
    job.cancel()
    job.wait()
    print(
        f"Esc: the worker stopped {(time.perf_counter() - t) * 1000:.0f} ms after cancel "
        f"(cancelled: {job.cancelled})"
    )
    sys.stdout.flush()


if __name__ == "__main__":
    main()
