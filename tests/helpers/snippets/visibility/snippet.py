"""Blender snippet of tests/authoring/test_visibility.py (SNIPPET), run after artist_prelude."""

from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from ..artist_prelude import (
        draw,
        gp_material,
        gpen,
        hatching,
        new_canvas,
    )
    from ..child import bpy, emit

bpy.ops.wm.read_homefile(use_empty=True)
canvas = new_canvas()
slots = canvas.data.materials
for name in ("Hidden", "Line off"):
    slots.append(gp_material(name, (0.0, 0.0, 0.0, 1.0)))
res: dict[str, Any] = {"slots": [m.name for m in slots]}
ink, hidden, line_off = 0, len(slots) - 2, len(slots) - 1
slots[hidden].grease_pencil.hide = True

strokes = hatching(3, seed=2, radius=0.02)
for stroke, material in zip(strokes, (ink, hidden, line_off), strict=False):
    stroke["material"] = material
d = draw(canvas, strokes)
if bpy.app.version >= (5, 1, 0):
    d.attributes.new("hide_stroke", "BOOLEAN", "CURVE")
    d.attributes["hide_stroke"].data.foreach_set("value", [False, False, True])
else:
    slots[line_off].grease_pencil.show_stroke = False
res["visible"] = gpen.read_drawing(canvas).visible.tolist()

# The canvas's own line materials draw no fill: the tile frame is a closed stroke.
guide = canvas.data.layers[gpen.GUIDE_LAYER].frames[0].drawing
fill_ids = guide.attributes.get("fill_id")
if bpy.app.version >= (5, 1, 0):
    res["frame_filled"] = fill_ids is not None and any(v.value != 0 for v in fill_ids.data)
else:
    res["frame_filled"] = any(m.grease_pencil.show_fill for m in slots[:hidden])

# Nothing left to bake once the one visible stroke is hidden too: a clear message.
slots[ink].grease_pencil.hide = True
try:
    bpy.ops.tam.bake_grease_pencil(tones=4, resolution=32, levels=1)
    res["all_hidden"] = "baked"
except RuntimeError as exc:
    res["all_hidden"] = str(exc)
emit(res)
