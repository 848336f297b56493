"""Blender snippet of tests/authoring/test_workflow.py (READOUT), run after artist_prelude."""

from typing import TYPE_CHECKING, Any

from tam_hatching.core.replay import darkest_reached

if TYPE_CHECKING:
    from ..artist_prelude import (
        bake,
        draw,
        gpen,
        hatching,
        new_canvas,
    )
    from ..child import bpy, emit


bpy.ops.wm.read_homefile(use_empty=True)
canvas = new_canvas()
seen: list[Any] = []


def probe(_scene, depsgraph):
    seen.append([o.name for o in gpen.changed_canvases(depsgraph)])


bpy.app.handlers.depsgraph_update_post.append(probe)
first = hatching(120, seed=21, radius=0.02)
draw(canvas, first)
canvas.data.update_tag()
bpy.context.view_layer.update()
# Blender 4.5 as a module hangs at exit with a handler of this script still registered: remove it.
bpy.app.handlers.depsgraph_update_post.remove(probe)
res = {"handler_saw": seen[-1] if seen else None}
a = gpen.update_readout(canvas, 64)
res["first"] = [a.measured, a.darkness]
res["first_core"] = darkest_reached(bake.prepare_strokes(gpen.read_drawing(canvas), 64).strokes, 64)
# More strokes at the end: only they are measured (the state carries on).
draw(canvas, first + hatching(80, seed=22, radius=0.02))
b = gpen.update_readout(canvas, 64, budget=0.0)  # one stroke a slice at most
res["resumed_from"] = b.measured
b = gpen.update_readout(canvas, 64)
res["second"] = [b.measured, b.darkness]
# An erased stroke (not at the end): measured again from the start.
draw(canvas, first[1:])
c = gpen.update_readout(canvas, 64, budget=0.0)
res["restarted_at"] = c.measured
emit(res)
