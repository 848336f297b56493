"""Operators of the drawing canvas: new canvas, bake its strokes into a TAM, measure its tone."""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import bpy
import numpy as np
from bpy.props import (
    BoolProperty,
    EnumProperty,
    FloatProperty,
    IntProperty,
    StringProperty,
)
from mathutils import Euler, Vector

from ..assets import datablocks as tam_assets
from ..core import bake
from ..core.builtins import builtin_sizes
from ..core.replay import BAKE_SIZES, DEFAULT_COLOR_KEEP
from ..core.tam import MAX_TONES
from ..jobs import (
    _assign_note,
    _defaults,
    _JobOperator,
    _report,
    _selected_targets,
    levels_property,
    resolution_property,
    tones_property,
)
from ..preferences import DEFAULT_BAKE_RESOLUTION
from . import canvas as gpen

# --- canvas and bake ---------------------------------------------------------------------------------


class TAM_OT_new_canvas(bpy.types.Operator):
    bl_idname = "tam.new_canvas"
    bl_label = "New TAM Canvas"
    bl_description = (
        "Add a Grease Pencil canvas for drawing a tonal art map: a frame marks the tile (the square "
        "[0, 1] of the local X-Z plane, Grease Pencil's front view), a faint copy shows it repeated"
    )
    bl_options = {"REGISTER", "UNDO"}

    name: StringProperty(
        name="Name",
        default="TAM Canvas",  # type: ignore[valid-type]
        description="Name of the new canvas object",
    )
    repeat_guide: BoolProperty(
        name="Repeat Guide",
        default=True,  # type: ignore[valid-type]
        description="Show the strokes faintly repeated around the tile, to see the seams while drawing",
    )

    @classmethod
    def poll(cls, context: bpy.types.Context) -> bool:
        if context.scene is None or context.view_layer is None:
            cls.poll_message_set("Needs a scene")
            return False
        return True

    def execute(self, context: bpy.types.Context) -> set[str]:
        if context.mode != "OBJECT" and context.active_object is not None:
            bpy.ops.object.mode_set(mode="OBJECT")
        obj = gpen.create_canvas(context, self.name or "TAM Canvas", self.repeat_guide)
        obj.location = context.scene.cursor.location
        _report(self, "INFO", f"Added canvas {obj.name!r}: draw on its tile in front view, then Bake")
        return {"FINISHED"}

    def invoke(self, context: bpy.types.Context, _event: Any) -> set[str]:
        result = self.execute(context)
        if "FINISHED" not in result:
            return result
        obj = context.view_layer.objects.active
        gpen.set_front_drawing_plane(context)
        _frame_front_view(context, obj)
        try:
            bpy.ops.object.mode_set(mode="PAINT_GREASE_PENCIL")
        except RuntimeError:
            pass  # no 3D view here: stays in object mode
        return result


def _frame_front_view(context: bpy.types.Context, obj: bpy.types.Object) -> None:
    """Look at the tile from the front, orthographic, with its neighbours in view."""
    area = context.area if context.area is not None and context.area.type == "VIEW_3D" else None
    if area is None and context.screen is not None:
        area = next((a for a in context.screen.areas if a.type == "VIEW_3D"), None)
    if area is None:
        return
    r3d = area.spaces.active.region_3d
    r3d.view_perspective = "ORTHO"
    r3d.view_rotation = Euler((math.pi / 2, 0.0, 0.0)).to_quaternion()
    r3d.view_location = obj.matrix_world @ Vector((0.5, 0.0, 0.5))
    r3d.view_distance = 3.0


UNREACHED_ITEMS = [
    ("STOP", "Stop and Report", "Bake nothing and report the darkest tone the drawing reaches"),
    ("REACHED", "Only Reached Tones", "Bake only the target tones the drawing reaches"),
    (
        "KEEP",
        "Keep All Tones",
        "Bake every target tone; those darker than the drawing reaches repeat its darkest image",
    ),
]
COMPOSITING_ITEMS = [
    ("ink", "Ink", "Overlapping strokes darken each other"),
    ("chalk", "Chalk", "Overlapping strokes do not darken beyond the darker one"),
]


class TAM_OT_bake_grease_pencil(_JobOperator, bpy.types.Operator):
    bl_idname = "tam.bake_grease_pencil"
    bl_label = "Bake TAM"
    bl_description = (
        "Replay the active Grease Pencil canvas's strokes in drawing order into a new tonal art map: each "
        "tone is the shortest prefix of the strokes reaching it (Webb et al. 2002, Section 4). The "
        "strokes are not changed. Esc cancels"
    )
    bl_options = {"REGISTER", "UNDO"}

    tones: tones_property("Number of target tones, evenly spaced in darkness (default: preferences)")  # type: ignore[valid-type]
    resolution: resolution_property(
        "Finest level size, a power of two; the tile is "
        "one unit, so a stroke of radius r is 2 r x resolution texels wide "
        "(default: preferences)",
        DEFAULT_BAKE_RESOLUTION,
    )  # type: ignore[valid-type]
    levels: levels_property("Resolution levels, each half the size of the one before", len(BAKE_SIZES))  # type: ignore[valid-type]
    unreached: EnumProperty(
        name="Unreached Tones",
        items=UNREACHED_ITEMS,
        default="STOP",  # type: ignore
        description="What to do when the drawing does not reach the darkest target tone",
    )
    compositing: EnumProperty(
        name="Compositing",
        items=COMPOSITING_ITEMS,
        default="ink",  # type: ignore
        description="How overlapping strokes combine",
    )
    keep_fraction: FloatProperty(
        name="Colour Keep",
        default=DEFAULT_COLOR_KEEP,
        min=0.01,
        max=1.0,  # type: ignore
        description="Colour TAMs: fraction of strokes kept at each coarser level "
        "before its prefix is taken, so the hue stays on its path",
    )
    seed: IntProperty(
        name="Seed",
        default=0,
        min=0,  # type: ignore[valid-type]
        description="Seed of the random decimation of colour TAMs",
    )
    skip_invalid: BoolProperty(
        name="Skip Broken Strokes",
        default=False,  # type: ignore[valid-type]
        description="Leave out strokes with NaN coordinates, negative radius or "
        "absurd positions instead of stopping",
    )
    tam_name: StringProperty(
        name="Name",
        default="",  # type: ignore[valid-type]
        description="Name of the new TAM (default: the canvas's name + ' TAM')",
    )
    assign: BoolProperty(
        name="Assign to Selected",
        default=True,  # type: ignore[valid-type]
        description="Assign the new TAM to the selected mesh objects",
    )

    @classmethod
    def poll(cls, context: bpy.types.Context) -> bool:
        if not gpen.is_grease_pencil(context.active_object):
            cls.poll_message_set("The active object must be a Grease Pencil canvas (add one: New TAM Canvas)")
            return False
        return cls._poll_idle()

    def _apply_defaults(self, context: bpy.types.Context) -> None:
        tones, resolution, _candidates = _defaults(context, bake=True)
        if not self.properties.is_property_set("tones"):
            self.tones = min(tones, MAX_TONES)
        if not self.properties.is_property_set("resolution"):
            self.resolution = min(resolution, 1024)

    def prepare(self, context: bpy.types.Context) -> tuple[str, Callable]:
        self._apply_defaults(context)
        canvas = context.active_object
        sizes = builtin_sizes(self.resolution, self.levels)
        drawing = gpen.read_drawing(canvas)
        prepared = bake.prepare_strokes(drawing, sizes[0], skip_invalid=self.skip_invalid)
        self._canvas_name = canvas.name
        self._targets = [o.name for o in _selected_targets(context)] if self.assign else []
        self._prepared = prepared
        self._sizes = sizes
        strokes, tones, unreached = prepared.strokes, self.tones, self.unreached
        compositing, keep, seed = self.compositing, self.keep_fraction, self.seed
        name = self.tam_name or f"{canvas.name} TAM"

        def work(progress: Callable[[float], bool]) -> bake.BakeResult:
            return bake.bake_strokes(
                strokes, tones, sizes, unreached, compositing, keep, seed, progress, name=name
            )

        return f"Baking {len(strokes):,} strokes", work

    def finish(self, context: bpy.types.Context, result: bake.BakeResult) -> set[str]:
        canvas = bpy.data.objects.get(self._canvas_name)
        tam = result.tam
        ng = tam_assets.new_tam(tam, tam.name, result.data)
        if canvas is not None:
            canvas.tam_hatching.tam = ng
        objects = [o for o in (bpy.data.objects.get(n) for n in self._targets) if o is not None]
        assigned = tam_assets.make_active(context, ng, objects)
        sizes = "/".join(map(str, tam.sizes))
        _report(
            self,
            "INFO",
            f"Baked {ng.name!r}: {len(tam.tones)} tones x {sizes} px from "
            f"{len(self._prepared.strokes):,} strokes ({'colour' if tam.is_color else 'grey'}, "
            f"{result.seconds:.1f} s){_assign_note(assigned)}",
        )
        if result.reached < result.targets:
            tones = np.arange(1, result.targets + 1) / (result.targets + 1)
            msg = bake.unreached_message(result.darkest, result.reached, tones, tam.sizes[0])
            _report(
                self,
                "WARNING",
                msg
                + (
                    ": kept only the reached tones"
                    if self.unreached == "REACHED"
                    else ": the darker tones repeat the darkest image"
                ),
            )
        for note in self._prepared.notes():
            _report(self, "WARNING", note)
        for note in self._prepared.info():
            _report(self, "INFO", note)
        return {"FINISHED"}


class TAM_OT_measure_canvas(bpy.types.Operator):
    bl_idname = "tam.measure_canvas"
    bl_label = "Measure Tone"
    bl_description = "Measure the darkness the active canvas's drawing reaches at the finest resolution now"
    bl_options = {"REGISTER", "UNDO"}

    @classmethod
    def poll(cls, context: bpy.types.Context) -> bool:
        if not gpen.is_grease_pencil(context.active_object):
            cls.poll_message_set("The active object must be a Grease Pencil canvas")
            return False
        return True

    def execute(self, context: bpy.types.Context) -> set[str]:
        state = gpen.update_readout(context.active_object, gpen.readout_resolution())
        _report(
            self,
            "INFO",
            f"The drawing reaches darkness {state.darkness:.3f} at {state.resolution} px "
            f"({state.total:,} of {state.strokes:,} strokes leave ink)",
        )
        return {"FINISHED"}


CLASSES = (
    TAM_OT_new_canvas,
    TAM_OT_bake_grease_pencil,
    TAM_OT_measure_canvas,
)
