"""Blender snippet of tests/authoring/test_scripting.py (THREAD), run after artist_prelude."""

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from ..artist_prelude import (
        bake,
        draw,
        gpen,
        hatching,
        jobs,
        new_canvas,
        tam_assets,
        time,
    )
    from ..child import bpy, emit

bpy.ops.wm.read_homefile(use_empty=True)
canvas = new_canvas()
draw(canvas, hatching(1500, seed=31, radius=0.004))
strokes = bake.prepare_strokes(gpen.read_drawing(canvas), 256).strokes
n_tams = len(tam_assets.all_tams())


def work(progress):
    return bake.bake_strokes(strokes, 64, (256, 128, 64, 32), "KEEP", "ink", 0.6, 0, progress)


# What the modal bake does on Esc: the worker stops at its next progress call and hands back nothing.
job = jobs.Job("test bake", work).start()
ticks = []
t0 = time.perf_counter()
while time.perf_counter() - t0 < 0.6:
    t = time.perf_counter()
    time.sleep(0.05)
    ticks.append(time.perf_counter() - t - 0.05)
progress = job.progress
t = time.perf_counter()
job.cancel()
job.wait(10)
emit(
    {
        "cancelled": job.cancelled,
        "stop_seconds": time.perf_counter() - t,
        "result": job.result is None,
        "error": repr(job.error),
        "progress": progress,
        "late": max(ticks),
        "new_tams": len(tam_assets.all_tams()) - n_tams,
        "cached": len(bake._LAST_BAKE),
    }
)
