"""Operators: canvases and bakes, TAM generation and built-ins, import/export, assets and assignment.

Scripting contract: ``bpy.ops.tam.new_canvas()``, ``bpy.ops.tam.bake_grease_pencil()``,
``bpy.ops.tam.export(filepath=...)``, ``bpy.ops.tam.import_tam(filepath=...)``.

Long work (a bake, generating a TAM) runs in a worker thread that touches no Blender data: strokes are
read before it starts and the result is stored after it ends, on the main thread. Invoked from the
interface the operator is modal: a timer shows progress, Esc cancels, the interface stays live. Run from
a script or in background mode (``bpy.app.background``, no event loop) the same work runs synchronously.
Errors are reported as ERROR (a script sees a RuntimeError carrying the message) and change nothing.
"""

from __future__ import annotations

import math
import threading
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import bpy
import numpy as np
from bpy.props import (
    BoolProperty,
    CollectionProperty,
    EnumProperty,
    FloatProperty,
    IntProperty,
    StringProperty,
)
from bpy_extras.io_utils import ExportHelper, ImportHelper
from mathutils import Euler, Vector

from . import grease_pencil as gpen
from . import tam_assets
from .core import images as tam_images
from .core.generate import DEFAULT_CANDIDATES, Cancelled, generate
from .core.replay import DEFAULT_COLOR_KEEP
from .core.styles import PRESETS, STYLES
from .core.tam import MAX_TONES
from .preferences import DEFAULT_CANDIDATE_COUNT, DEFAULT_TAM_RESOLUTION, DEFAULT_TONE_COUNT, get_preferences

# The custom-stroke fields start from the default style's own values.
_HATCH = PRESETS["hatch"]

# Every report of this add-on's operators, newest last: scripts (and tests) can read what happened.
REPORTS: list[tuple[str, str]] = []
_MAX_REPORTS = 200


class UserError(Exception):
    """A problem to report to the artist; the operator cancels and changes nothing."""


def _report(op: bpy.types.Operator, level: str, message: str) -> None:
    op.report({level}, message)
    REPORTS.append((level, message))
    del REPORTS[:-_MAX_REPORTS]


def _defaults(context: Any) -> tuple[int, int, int]:
    """(tones, finest resolution, candidates) from the add-on's preferences."""
    prefs = get_preferences(context)
    if prefs is None:
        return DEFAULT_TONE_COUNT, DEFAULT_TAM_RESOLUTION, DEFAULT_CANDIDATE_COUNT
    return prefs.tone_count, prefs.tam_resolution, prefs.candidate_count


def _selected_targets(context: Any) -> list[Any]:
    return tam_assets.assignable(getattr(context, "selected_objects", None) or [])


def _assign_note(objects: list[Any]) -> str:
    if not objects:
        return "; it is the scene's active TAM (select objects and use Assign to draw them with it)"
    names = ", ".join(o.name for o in objects[:3]) + (" ..." if len(objects) > 3 else "")
    return f"; assigned to {len(objects)} object(s): {names}"


# --- background jobs ---------------------------------------------------------------------------------


class Job:
    """Work in a thread: `work(progress)` where progress(fraction) returns False once cancelled."""

    def __init__(self, label: str, work: Callable[[Callable[[float], bool]], Any]):
        self.label = label
        self.progress = 0.0
        self.result: Any = None
        self.error: BaseException | None = None
        self.cancelled = False
        self.started = time.perf_counter()
        self._work = work
        self._cancel = threading.Event()
        self._thread = threading.Thread(target=self._run, name=f"tam: {label}", daemon=True)

    def start(self) -> Job:
        self._thread.start()
        return self

    def _run(self) -> None:
        try:
            self.result = self._work(self._progress)
        except Cancelled:
            self.cancelled = True
        except BaseException as exc:  # handed to the main thread, which reports it
            self.error = exc

    def _progress(self, fraction: float) -> bool:
        self.progress = float(fraction)
        return not self._cancel.is_set()

    def cancel(self) -> None:
        self._cancel.set()

    @property
    def cancel_requested(self) -> bool:
        return self._cancel.is_set()

    @property
    def done(self) -> bool:
        return not self._thread.is_alive()

    def wait(self, timeout: float | None = None) -> bool:
        self._thread.join(timeout)
        return self.done


_CURRENT_JOB: Job | None = None


def current_job() -> Job | None:
    """The job running now (one at a time), for panels to show progress."""
    return _CURRENT_JOB if _CURRENT_JOB is not None and not _CURRENT_JOB.done else None


class _JobOperator:
    """Mixin: subclasses define prepare(context) -> (label, work) and finish(context, result) -> set."""

    _job: Job | None = None
    _timer: Any = None

    @classmethod
    def _poll_idle(cls) -> bool:
        if current_job() is not None:
            cls.poll_message_set(f"Busy: {current_job().label} (Esc or Cancel to stop it)")
            return False
        return True

    def prepare(self, context: Any) -> tuple[str, Callable]:
        raise NotImplementedError

    def finish(self, context: Any, result: Any) -> set[str]:
        raise NotImplementedError

    def execute(self, context: Any) -> set[str]:
        try:
            label, work = self.prepare(context)
            result = work(lambda _fraction: True)
        except (UserError, gpen.BakeError, ValueError) as exc:
            _report(self, "ERROR", str(exc))
            return {"CANCELLED"}
        return self._finish_safely(context, result)

    def invoke(self, context: Any, _event: Any) -> set[str]:
        if bpy.app.background or context.window is None:
            return self.execute(context)
        try:
            label, work = self.prepare(context)
        except (UserError, gpen.BakeError, ValueError) as exc:
            _report(self, "ERROR", str(exc))
            return {"CANCELLED"}
        global _CURRENT_JOB
        self._job = _CURRENT_JOB = Job(label, work).start()
        wm = context.window_manager
        self._timer = wm.event_timer_add(0.1, window=context.window)
        wm.modal_handler_add(self)
        wm.progress_begin(0, 1000)
        self._status(context)
        return {"RUNNING_MODAL"}

    def modal(self, context: Any, event: Any) -> set[str]:
        job = self._job
        if event.type == "ESC" and event.value == "PRESS":
            job.cancel()
            self._status(context)
            return {"RUNNING_MODAL"}
        if event.type != "TIMER":  # (any timer: polling a finished job early is harmless)
            return {"PASS_THROUGH"}
        if not job.done:
            context.window_manager.progress_update(int(job.progress * 1000))
            self._status(context)
            return {"PASS_THROUGH"}
        self._end(context)
        if job.cancelled:
            _report(self, "WARNING", f"{job.label}: cancelled; nothing changed")
            return {"CANCELLED"}
        if job.error is not None:
            level = "ERROR"
            if not isinstance(job.error, UserError | gpen.BakeError | ValueError):
                job.error = RuntimeError(f"{job.label} failed: {type(job.error).__name__}: {job.error}")
            _report(self, level, str(job.error))
            return {"CANCELLED"}
        return self._finish_safely(context, job.result)

    def cancel(self, context: Any) -> None:
        """Blender ends the operator (file loaded, window closed): stop the worker, keep nothing."""
        if self._job is not None:
            self._job.cancel()
        self._end(context)

    def _finish_safely(self, context: Any, result: Any) -> set[str]:
        try:
            return self.finish(context, result)
        except (UserError, gpen.BakeError, ValueError) as exc:
            _report(self, "ERROR", str(exc))
            return {"CANCELLED"}

    def _status(self, context: Any) -> None:
        job = self._job
        text = (f"{job.label}: stopping ..." if job.cancel_requested
                else f"{job.label}: {job.progress:.0%}   (Esc to cancel)")
        if context.workspace is not None:
            context.workspace.status_text_set(text)
        gpen._redraw_panels()

    def _end(self, context: Any) -> None:
        wm = context.window_manager
        if self._timer is not None:
            wm.event_timer_remove(self._timer)
            self._timer = None
            wm.progress_end()
        if context.workspace is not None:
            context.workspace.status_text_set(None)
        gpen._redraw_panels()


class TAM_OT_cancel_job(bpy.types.Operator):
    bl_idname = "tam.cancel_job"
    bl_label = "Cancel"
    bl_description = "Stop the bake or TAM generation that is running; nothing is changed"
    bl_options = {"REGISTER", "UNDO"}

    @classmethod
    def poll(cls, context: Any) -> bool:
        if current_job() is None:
            cls.poll_message_set("Nothing is running")
            return False
        return True

    def execute(self, context: Any) -> set[str]:
        current_job().cancel()
        _report(self, "INFO", "Cancelling ...")
        return {"FINISHED"}


# --- canvas and bake ---------------------------------------------------------------------------------


class TAM_OT_new_canvas(bpy.types.Operator):
    bl_idname = "tam.new_canvas"
    bl_label = "New TAM Canvas"
    bl_description = (
        "Add a Grease Pencil canvas for drawing a tonal art map: a frame marks the tile (the square "
        "[0, 1] of the local X-Z plane, Grease Pencil's front view), a faint copy shows it repeated"
    )
    bl_options = {"REGISTER", "UNDO"}

    name: StringProperty(name="Name", default="TAM Canvas",  # type: ignore[valid-type]
                         description="Name of the new canvas object")
    repeat_guide: BoolProperty(name="Repeat Guide", default=True,  # type: ignore[valid-type]
                               description="Show the strokes faintly repeated around the tile, to see the "
                               "seams while drawing")

    @classmethod
    def poll(cls, context: Any) -> bool:
        if context.scene is None or context.view_layer is None:
            cls.poll_message_set("Needs a scene")
            return False
        return True

    def execute(self, context: Any) -> set[str]:
        if context.mode != "OBJECT" and context.active_object is not None:
            bpy.ops.object.mode_set(mode="OBJECT")
        obj = gpen.create_canvas(context, self.name or "TAM Canvas", self.repeat_guide)
        obj.location = context.scene.cursor.location
        _report(self, "INFO", f"Added canvas {obj.name!r}: draw on its tile in front view, then Bake")
        return {"FINISHED"}

    def invoke(self, context: Any, _event: Any) -> set[str]:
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


def _frame_front_view(context: Any, obj: Any) -> None:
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
    ("KEEP", "Keep All Tones", "Bake every target tone; those darker than the drawing reaches repeat its "
     "darkest image"),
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

    # SKIP_SAVE: not remembered from the last run, so that leaving them out means the preferences'.
    tones: IntProperty(name="Tones", default=DEFAULT_TONE_COUNT, min=1, max=MAX_TONES,  # type: ignore
                       options={"SKIP_SAVE"},
                       description="Number of target tones, evenly spaced in darkness (default: preferences)")
    resolution: IntProperty(name="Resolution", default=DEFAULT_TAM_RESOLUTION, min=8, max=1024,  # type: ignore
                            subtype="PIXEL", options={"SKIP_SAVE"},
                            description="Finest level size, a power of two; the tile is "
                            "one unit, so a stroke of radius r is 2 r x resolution texels wide "
                            "(default: preferences)")
    levels: IntProperty(name="Levels", default=4, min=1, max=8,  # type: ignore[valid-type]
                        description="Resolution levels, each half the size of the one before")
    unreached: EnumProperty(name="Unreached Tones", items=UNREACHED_ITEMS, default="STOP",  # type: ignore
                            description="What to do when the drawing does not reach the darkest target tone")
    compositing: EnumProperty(name="Compositing", items=COMPOSITING_ITEMS, default="ink",  # type: ignore
                              description="How overlapping strokes combine")
    keep_fraction: FloatProperty(name="Colour Keep", default=DEFAULT_COLOR_KEEP, min=0.01, max=1.0,  # type: ignore
                                 description="Colour TAMs: fraction of strokes kept at each coarser level "
                                 "before its prefix is taken, so the hue stays on its path")
    seed: IntProperty(name="Seed", default=0, min=0,  # type: ignore[valid-type]
                      description="Seed of the random decimation of colour TAMs")
    skip_invalid: BoolProperty(name="Skip Broken Strokes", default=False,  # type: ignore[valid-type]
                               description="Leave out strokes with NaN coordinates, negative radius or "
                               "absurd positions instead of stopping")
    tam_name: StringProperty(name="Name", default="",  # type: ignore[valid-type]
                             description="Name of the new TAM (default: the canvas's name + ' TAM')")
    assign: BoolProperty(name="Assign to Selected", default=True,  # type: ignore[valid-type]
                         description="Assign the new TAM to the selected mesh objects")

    @classmethod
    def poll(cls, context: Any) -> bool:
        if not gpen.is_grease_pencil(context.active_object):
            cls.poll_message_set("The active object must be a Grease Pencil canvas (add one: New TAM Canvas)")
            return False
        return cls._poll_idle()

    def _apply_defaults(self, context: Any) -> None:
        tones, resolution, _candidates = _defaults(context)
        if not self.properties.is_property_set("tones"):
            self.tones = min(tones, MAX_TONES)
        if not self.properties.is_property_set("resolution"):
            self.resolution = min(resolution, 1024)

    def prepare(self, context: Any) -> tuple[str, Callable]:
        self._apply_defaults(context)
        canvas = context.active_object
        sizes = tam_assets.builtin_sizes(self.resolution, self.levels)
        drawing = gpen.read_drawing(canvas)
        prepared = gpen.prepare_strokes(drawing, sizes[0], skip_invalid=self.skip_invalid)
        self._canvas_name = canvas.name
        self._targets = [o.name for o in _selected_targets(context)] if self.assign else []
        self._prepared = prepared
        self._sizes = sizes
        strokes, tones, unreached = prepared.strokes, self.tones, self.unreached
        compositing, keep, seed = self.compositing, self.keep_fraction, self.seed
        name = self.tam_name or f"{canvas.name} TAM"

        def work(progress: Callable[[float], bool]) -> gpen.BakeResult:
            return gpen.bake_strokes(strokes, tones, sizes, unreached, compositing, keep, seed, progress,
                                     name=name)

        return f"Baking {len(strokes):,} strokes", work

    def finish(self, context: Any, result: gpen.BakeResult) -> set[str]:
        canvas = bpy.data.objects.get(self._canvas_name)
        tam = result.tam
        ng = tam_assets.new_tam(tam, tam.name, result.data)
        if canvas is not None:
            canvas.tam_hatching.tam = ng
        objects = [o for o in (bpy.data.objects.get(n) for n in self._targets) if o is not None]
        assigned = tam_assets.make_active(context, ng, objects)
        sizes = "/".join(map(str, tam.sizes))
        _report(self, "INFO", f"Baked {ng.name!r}: {len(tam.tones)} tones x {sizes} px from "
                f"{len(self._prepared.strokes):,} strokes ({'colour' if tam.is_color else 'grey'}, "
                f"{result.seconds:.1f} s){_assign_note(assigned)}")
        if result.reached < result.targets:
            tones = np.arange(1, result.targets + 1) / (result.targets + 1)
            msg = gpen.unreached_message(result.darkest, result.reached, tones, tam.sizes[0])
            _report(self, "WARNING", msg + (": kept only the reached tones" if self.unreached == "REACHED"
                                            else ": the darker tones repeat the darkest image"))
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
    def poll(cls, context: Any) -> bool:
        if not gpen.is_grease_pencil(context.active_object):
            cls.poll_message_set("The active object must be a Grease Pencil canvas")
            return False
        return True

    def execute(self, context: Any) -> set[str]:
        state = gpen.update_readout(context.active_object, gpen.readout_resolution())
        _report(self, "INFO", f"The drawing reaches darkness {state.darkness:.3f} at {state.resolution} px "
                f"({state.total:,} of {state.strokes:,} strokes leave ink)")
        return {"FINISHED"}


# --- generation and built-ins -------------------------------------------------------------------------


class TAM_OT_generate(_JobOperator, bpy.types.Operator):
    bl_idname = "tam.generate"
    bl_label = "Generate TAM"
    bl_description = ("Generate a tonal art map in a stroke style (Praun et al. 2001 with Webb et al.'s "
                      "dense tone axis); takes seconds to a minute, Esc cancels")
    bl_options = {"REGISTER", "UNDO"}

    style: EnumProperty(name="Style", items=[(s, s.title(), f"The {s} stroke style") for s in STYLES],  # type: ignore
                        description="Stroke style")
    tones: IntProperty(name="Tones", default=DEFAULT_TONE_COUNT, min=1, max=MAX_TONES,  # type: ignore
                       options={"SKIP_SAVE"}, description="Number of tones (default: preferences)")
    resolution: IntProperty(name="Resolution", default=DEFAULT_TAM_RESOLUTION, min=8, max=1024,  # type: ignore
                            subtype="PIXEL", options={"SKIP_SAVE"},
                            description="Finest level size, a power of two (default: preferences)")
    levels: IntProperty(name="Levels", default=4, min=1, max=8,  # type: ignore[valid-type]
                        description="Resolution levels, each half the size of the one before")
    seed: IntProperty(name="Seed", default=1, min=0, description="Random seed")  # type: ignore[valid-type]
    candidates: IntProperty(name="Candidates", default=DEFAULT_CANDIDATES, min=1, max=1000,  # type: ignore
                            options={"SKIP_SAVE"},
                            description="Random strokes tried for each stroke added (default: preferences)")
    palette: StringProperty(name="Palette", default="",  # type: ignore[valid-type]
                            description="Colour TAM: comma-separated #rrggbb colours from light to dark "
                            "tones (empty: grey)")
    custom_strokes: BoolProperty(name="Custom Strokes", default=False,  # type: ignore[valid-type]
                                 description="Override the style's stroke length, width and direction")
    length_min: FloatProperty(name="Length Min", default=_HATCH.length[0], min=0.0, max=4.0,  # type: ignore
                              description="Shortest stroke, in tiles")
    length_max: FloatProperty(name="Length Max", default=_HATCH.length[1], min=0.0, max=4.0,  # type: ignore
                              description="Longest stroke, in tiles")
    width: FloatProperty(name="Width", default=_HATCH.width, min=0.1, max=32.0,  # type: ignore[valid-type]
                         description="Stroke width in texels (the same at every level)")
    angle: FloatProperty(name="Angle", default=math.radians(_HATCH.angle), subtype="ANGLE",  # type: ignore
                         description="Stroke direction, from the tile's u axis")
    angle_jitter: FloatProperty(name="Angle Jitter", default=math.radians(_HATCH.angle_jitter), min=0.0,  # type: ignore
                                subtype="ANGLE", description="Standard deviation of the direction")
    tam_name: StringProperty(name="Name", default="",  # type: ignore[valid-type]
                             description="Name of the new TAM (default: the style)")
    assign: BoolProperty(name="Assign to Selected", default=True,  # type: ignore[valid-type]
                         description="Assign the new TAM to the selected mesh objects")

    @classmethod
    def poll(cls, context: Any) -> bool:
        return context.scene is not None and cls._poll_idle()

    def prepare(self, context: Any) -> tuple[str, Callable]:
        tones, resolution, candidates = _defaults(context)
        for name, value in (("tones", min(tones, MAX_TONES)), ("resolution", min(resolution, 1024)),
                            ("candidates", candidates)):
            if not self.properties.is_property_set(name):
                setattr(self, name, value)
        sizes = tam_assets.builtin_sizes(self.resolution, self.levels)
        overrides: dict[str, Any] = {}
        if self.custom_strokes:
            if self.length_max < self.length_min:
                raise UserError("Length Max must not be less than Length Min")
            overrides = {"length": (self.length_min, self.length_max), "width": self.width,
                         "angle": math.degrees(self.angle), "angle_jitter": math.degrees(self.angle_jitter)}
        palette = [c.strip() for c in self.palette.split(",") if c.strip()] or None
        args = dict(style=self.style, tones=self.tones, sizes=sizes, seed=self.seed,
                    candidates=self.candidates, palette=palette, **overrides)
        # Bad parameters fail here, on the main thread, with the core's message.
        from .core.palette import parse_palette
        from .core.styles import style_params

        style_params(self.style, **overrides)
        parse_palette(palette)
        self._targets = [o.name for o in _selected_targets(context)] if self.assign else []

        name = self.tam_name or f"TAM {self.style.title()}"

        def work(progress: Callable[[float], bool]) -> Any:
            tam = generate(progress=progress, **args)
            tam.name = name
            return tam, tam_assets.tamfile.to_bytes(tam)  # encoded here, off the main thread

        return f"Generating a {self.style} TAM", work

    def finish(self, context: Any, result: Any) -> set[str]:
        tam, data = result
        ng = tam_assets.new_tam(tam, tam.name, data)
        objects = [o for o in (bpy.data.objects.get(n) for n in self._targets) if o is not None]
        assigned = tam_assets.make_active(context, ng, objects)
        _report(self, "INFO", f"Generated {ng.name!r}: {len(tam.tones)} tones x "
                f"{'/'.join(map(str, tam.sizes))} px, {len(tam.stroke_columns):,} strokes, "
                f"{tam.reached.mean():.0%} of images on tone{_assign_note(assigned)}")
        return {"FINISHED"}


BUILTIN_ITEMS = [(key, b.label, b.description) for key, b in tam_assets.BUILTINS.items()]


class TAM_OT_add_builtin(_JobOperator, bpy.types.Operator):
    bl_idname = "tam.add_builtin"
    bl_label = "Add Built-in TAM"
    bl_description = ("Add one of the bundled TAMs (hatch, crosshatch, stipple, arcs, chalk, colour "
                      "stipple). The first use generates it (seconds to a minute) and caches it in your user "
                      "folder")
    bl_options = {"REGISTER", "UNDO"}

    builtin: EnumProperty(name="TAM", items=BUILTIN_ITEMS, description="Which built-in TAM")  # type: ignore
    tones: IntProperty(name="Tones", default=DEFAULT_TONE_COUNT, min=1, max=MAX_TONES,  # type: ignore
                       options={"SKIP_SAVE"}, description="Number of tones (default: preferences)")
    resolution: IntProperty(name="Resolution", default=DEFAULT_TAM_RESOLUTION, min=8, max=1024,  # type: ignore
                            subtype="PIXEL", options={"SKIP_SAVE"},
                            description="Finest level size (default: preferences)")
    levels: IntProperty(name="Levels", default=4, min=1, max=8,  # type: ignore[valid-type]
                        description="Resolution levels")
    assign: BoolProperty(name="Assign to Selected", default=True,  # type: ignore[valid-type]
                         description="Assign the TAM to the selected mesh objects")

    @classmethod
    def poll(cls, context: Any) -> bool:
        return context.scene is not None and cls._poll_idle()

    def prepare(self, context: Any) -> tuple[str, Callable]:
        tones, resolution, _candidates = _defaults(context)
        if not self.properties.is_property_set("tones"):
            self.tones = min(tones, MAX_TONES)
        if not self.properties.is_property_set("resolution"):
            self.resolution = min(resolution, 1024)
        sizes = tam_assets.builtin_sizes(self.resolution, self.levels)
        name, tones = self.builtin, self.tones
        self._targets = [o.name for o in _selected_targets(context)] if self.assign else []
        folder = tam_assets.cache_dir()  # asked here, on the main thread: it calls into bpy
        self._cached = tam_assets.builtin_path(name, tones, sizes, folder=folder).is_file()

        def work(progress: Callable[[float], bool]) -> Any:
            tam = tam_assets.builtin_tam(name, tones, sizes, progress=progress, folder=folder)
            return tam, tam_assets.tamfile.to_bytes(tam)

        return f"Generating the built-in {tam_assets.BUILTINS[name].label} TAM", work

    def invoke(self, context: Any, event: Any) -> set[str]:
        self.prepare(context)
        if self._cached:  # instant: no need for a modal job
            return self.execute(context)
        return super().invoke(context, event)

    def finish(self, context: Any, result: Any) -> set[str]:
        tam, data = result
        label = tam_assets.BUILTINS[self.builtin].label
        name = f"TAM {label}"
        existing = tam_assets.find_tam(name)
        if existing is not None and tam_assets.tam_bytes(existing) == data:
            ng = existing  # the same built-in is already in this file: reuse it
        else:
            ng = tam_assets.write_tam(bpy.data.node_groups.new(name, tam_assets.NODE_TREE_TYPE), tam, data)
        objects = [o for o in (bpy.data.objects.get(n) for n in self._targets) if o is not None]
        assigned = tam_assets.make_active(context, ng, objects)
        where = "from the cache" if self._cached else f"generated and cached in {tam_assets.cache_dir()}"
        _report(self, "INFO", f"Added {ng.name!r} ({where}){_assign_note(assigned)}")
        return {"FINISHED"}


# --- files ---------------------------------------------------------------------------------------------


def _tam_or_error(context: Any, name: str) -> Any:
    ng = tam_assets.find_tam(name) if name else tam_assets.active_tam(context)
    if ng is None:
        raise UserError(f"No TAM named {name!r} in this file" if name else
                        "No active TAM: select an object that has one, or bake, generate or import one")
    return ng


def _poll_has_tam(cls: Any, context: Any) -> bool:
    if not tam_assets.all_tams():
        cls.poll_message_set("This file has no TAM yet: bake, generate, import or add a built-in one")
        return False
    return True


class TAM_OT_export(bpy.types.Operator, ExportHelper):
    bl_idname = "tam.export"
    bl_label = "Export TAM"
    bl_description = "Write the active TAM to a .tam file (which `scripts/tam export --png` reads)"
    bl_options = {"REGISTER", "UNDO"}

    filename_ext = ".tam"
    filter_glob: StringProperty(default="*.tam", options={"HIDDEN"})  # type: ignore[valid-type]
    tam_name: StringProperty(name="TAM", default="",  # type: ignore[valid-type]
                             description="Name of the TAM to export (default: the active one)")

    @classmethod
    def poll(cls, context: Any) -> bool:
        return _poll_has_tam(cls, context)

    def invoke(self, context: Any, event: Any) -> set[str]:
        ng = tam_assets.find_tam(self.tam_name) if self.tam_name else tam_assets.active_tam(context)
        if ng is not None and not self.filepath:
            self.filepath = bpy.path.clean_name(ng.name) + self.filename_ext
        return ExportHelper.invoke(self, context, event)

    def execute(self, context: Any) -> set[str]:
        try:
            ng = _tam_or_error(context, self.tam_name)
            path = tam_assets.export_tam_file(ng, bpy.path.abspath(self.filepath))
        except (UserError, ValueError, OSError) as exc:
            _report(self, "ERROR", f"Export failed: {exc}")
            return {"CANCELLED"}
        _report(self, "INFO", f"Exported {ng.name!r} to {path}")
        return {"FINISHED"}


class TAM_OT_export_png(bpy.types.Operator):
    bl_idname = "tam.export_png"
    bl_label = "Export TAM as PNG"
    bl_description = ("Write every level and tone of the active TAM as PNG (L<size>_T<tone>.png), with "
                      "tam.json and a contact sheet, into a folder")
    bl_options = {"REGISTER", "UNDO"}

    directory: StringProperty(name="Folder", subtype="DIR_PATH",  # type: ignore[valid-type]
                              description="Folder to write the PNG files into")
    tam_name: StringProperty(name="TAM", default="",  # type: ignore[valid-type]
                             description="Name of the TAM to export (default: the active one)")

    @classmethod
    def poll(cls, context: Any) -> bool:
        return _poll_has_tam(cls, context)

    def invoke(self, context: Any, _event: Any) -> set[str]:
        context.window_manager.fileselect_add(self)
        return {"RUNNING_MODAL"}

    def execute(self, context: Any) -> set[str]:
        try:
            if not self.directory:
                raise UserError("No folder given")
            ng = _tam_or_error(context, self.tam_name)
            tam = tam_assets.tam_from_block(ng)
            folder = Path(bpy.path.abspath(self.directory))
            written = tam_images.export_png(tam, folder)
            tam_images.save_sheet(tam, folder / "sheet.png")
        except (UserError, ValueError, OSError, RuntimeError) as exc:
            _report(self, "ERROR", f"PNG export failed: {exc}")
            return {"CANCELLED"}
        _report(self, "INFO", f"Wrote {len(written)} PNG files, tam.json and sheet.png of {ng.name!r} "
                f"to {folder}")
        return {"FINISHED"}


class TAM_OT_import_tam(bpy.types.Operator, ImportHelper):
    bl_idname = "tam.import_tam"
    bl_label = "Import TAM"
    bl_description = "Read .tam files into this .blend as TAM data-blocks (assets-to-be)"
    bl_options = {"REGISTER", "UNDO"}

    filename_ext = ".tam"
    filter_glob: StringProperty(default="*.tam", options={"HIDDEN"})  # type: ignore[valid-type]
    files: CollectionProperty(type=bpy.types.OperatorFileListElement,  # type: ignore[valid-type]
                              options={"HIDDEN", "SKIP_SAVE"})
    directory: StringProperty(subtype="DIR_PATH", options={"HIDDEN", "SKIP_SAVE"})  # type: ignore
    assign: BoolProperty(name="Assign to Selected", default=True,  # type: ignore[valid-type]
                         description="Assign the imported TAM to the selected mesh objects")

    @classmethod
    def poll(cls, context: Any) -> bool:
        return context.scene is not None

    def invoke(self, context: Any, event: Any) -> set[str]:
        if self.directory and any(f.name for f in self.files):  # dropped on the window: no file browser
            return self.execute(context)
        return ImportHelper.invoke(self, context, event)

    def _paths(self) -> list[Path]:
        names = [f.name for f in self.files if f.name]
        if names and self.directory:
            return [Path(bpy.path.abspath(self.directory)) / n for n in names]
        return [Path(bpy.path.abspath(self.filepath))] if self.filepath else []

    def execute(self, context: Any) -> set[str]:
        paths = self._paths()
        if not paths:
            _report(self, "ERROR", "No file given")
            return {"CANCELLED"}
        loaded = []
        for path in paths:  # read every file before creating anything: all or nothing
            try:
                loaded.append((path, *tam_assets.read_tam_file(path)))
            except (ValueError, OSError) as exc:
                _report(self, "ERROR", f"Cannot import {path.name}: {exc}")
                return {"CANCELLED"}
        blocks = []
        for path, tam, data in loaded:
            ng = bpy.data.node_groups.new(tam.name or path.stem, tam_assets.NODE_TREE_TYPE)
            blocks.append(tam_assets.write_tam(ng, tam, data))
        targets = _selected_targets(context) if self.assign else []
        assigned = tam_assets.make_active(context, blocks[-1], targets)
        _report(self, "INFO", f"Imported {', '.join(repr(b.name) for b in blocks)}{_assign_note(assigned)}")
        return {"FINISHED"}


class TAM_OT_import_png(bpy.types.Operator):
    bl_idname = "tam.import_png"
    bl_label = "Import TAM from PNG"
    bl_description = "Read a folder written by Export TAM as PNG (tam.json and L<size>_T<tone>.png) as a TAM"
    bl_options = {"REGISTER", "UNDO"}

    directory: StringProperty(name="Folder", subtype="DIR_PATH",  # type: ignore[valid-type]
                              description="Folder holding tam.json and the PNG files")
    assign: BoolProperty(name="Assign to Selected", default=True,  # type: ignore[valid-type]
                         description="Assign the imported TAM to the selected mesh objects")

    @classmethod
    def poll(cls, context: Any) -> bool:
        return context.scene is not None

    def invoke(self, context: Any, _event: Any) -> set[str]:
        context.window_manager.fileselect_add(self)
        return {"RUNNING_MODAL"}

    def execute(self, context: Any) -> set[str]:
        try:
            tam = tam_assets.load_png_stack(bpy.path.abspath(self.directory))
        except (ValueError, OSError) as exc:
            _report(self, "ERROR", f"Cannot import PNG stack: {exc}")
            return {"CANCELLED"}
        ng = tam_assets.new_tam(tam, tam.name or Path(self.directory.rstrip("/\\")).name or "TAM")
        assigned = tam_assets.make_active(context, ng, _selected_targets(context) if self.assign else [])
        _report(self, "INFO", f"Imported {ng.name!r} from PNG{_assign_note(assigned)}")
        return {"FINISHED"}


# --- assignment and assets -----------------------------------------------------------------------------


def _poll_targets(cls: Any, context: Any) -> bool:
    if not _selected_targets(context):
        cls.poll_message_set("Select the mesh objects to draw with the TAM")
        return False
    return True


class TAM_OT_assign(bpy.types.Operator):
    bl_idname = "tam.assign"
    bl_label = "Assign TAM to Selected"
    bl_description = "Draw the selected objects with the active TAM (or the one named)"
    bl_options = {"REGISTER", "UNDO"}

    tam_name: StringProperty(name="TAM", default="",  # type: ignore[valid-type]
                             description="Name of the TAM to assign (default: the active one)")

    @classmethod
    def poll(cls, context: Any) -> bool:
        return _poll_has_tam(cls, context) and _poll_targets(cls, context)

    def execute(self, context: Any) -> set[str]:
        try:
            ng = _tam_or_error(context, self.tam_name)
        except UserError as exc:
            _report(self, "ERROR", str(exc))
            return {"CANCELLED"}
        assigned = tam_assets.make_active(context, ng, _selected_targets(context))
        _report(self, "INFO", f"{ng.name!r}{_assign_note(assigned)}")
        return {"FINISHED"}


IMPORT_METHOD_ITEMS = [
    ("AUTO", "Follow Asset Browser", "As the Asset Browser or the asset library's preferences say (else "
     "append, reusing an identical TAM already in this file)"),
    ("LINK", "Link", "Link the TAM: it stays in its library file"),
    ("APPEND", "Append", "Copy the TAM into this file"),
    ("APPEND_REUSE", "Append (Reuse)", "Copy the TAM into this file unless an identical one is already here"),
]


class TAM_OT_assign_asset(bpy.types.Operator):
    bl_idname = "tam.assign_asset"
    bl_label = "Assign TAM Asset to Selected"
    bl_description = ("Assign the TAM asset active in the Asset Browser (or the one named from a library "
                      "file) to the selected objects, linking or appending it as needed")
    bl_options = {"REGISTER", "UNDO"}

    filepath: StringProperty(name="Library File", subtype="FILE_PATH", default="",  # type: ignore
                             description="The .blend holding the asset (default: the Asset Browser's "
                             "active asset)")
    asset_name: StringProperty(name="Asset", default="",  # type: ignore[valid-type]
                               description="Name of the TAM node group in the library file")
    import_method: EnumProperty(name="Import", items=IMPORT_METHOD_ITEMS, default="AUTO",  # type: ignore
                                description="Link or append the asset")

    @classmethod
    def poll(cls, context: Any) -> bool:
        asset = getattr(context, "asset", None)
        if asset is not None and asset.id_type != "NODETREE":
            cls.poll_message_set("The active asset is not a TAM (TAMs are node group assets)")
            return False
        return _poll_targets(cls, context)

    def _method(self, context: Any, library_path: str) -> str:
        if self.import_method != "AUTO":
            return self.import_method
        params = getattr(getattr(context, "space_data", None), "params", None)
        method = getattr(params, "import_method", "FOLLOW_PREFS")
        if method == "FOLLOW_PREFS":
            method = "APPEND_REUSE"
            for lib in context.preferences.filepaths.asset_libraries:
                root = bpy.path.abspath(lib.path)
                if root and Path(library_path).resolve().is_relative_to(Path(root).resolve()):
                    method = getattr(lib, "import_method", method)
        return method if method in {"LINK", "APPEND", "APPEND_REUSE"} else "APPEND_REUSE"

    def execute(self, context: Any) -> set[str]:
        try:
            ng, how = self._resolve(context)
        except (UserError, OSError, ValueError) as exc:
            _report(self, "ERROR", str(exc))
            return {"CANCELLED"}
        assigned = tam_assets.make_active(context, ng, _selected_targets(context))
        _report(self, "INFO", f"{how} {ng.name_full!r}{_assign_note(assigned)}")
        return {"FINISHED"}

    def _resolve(self, context: Any) -> tuple[Any, str]:
        path, name = bpy.path.abspath(self.filepath), self.asset_name
        if not path:
            asset = getattr(context, "asset", None)
            if asset is None:
                raise UserError("No asset: pick a TAM in the Asset Browser, or give a library file and name")
            if asset.local_id is not None:
                if not tam_assets.is_tam(asset.local_id):
                    raise UserError(f"{asset.name!r} is a node group but not a TAM")
                return asset.local_id, "Assigned"
            path, name = asset.full_library_path, asset.name
        if not Path(path).is_file():
            raise UserError(f"Library file {path!r} not found")
        method = self._method(context, path)
        with bpy.data.libraries.load(path, link=method == "LINK") as (src, _dst):
            available = list(src.node_groups)
        if name not in available:
            raise UserError(f"{Path(path).name} has no node group {name!r}")
        for ng in tam_assets.all_tams():  # already here: linked from that file, or appended and identical
            if ng.name == name and ng.library is not None and method == "LINK" and \
                    Path(bpy.path.abspath(ng.library.filepath)).resolve() == Path(path).resolve():
                return ng, "Assigned linked"
        with bpy.data.libraries.load(path, link=method == "LINK") as (_src, dst):
            dst.node_groups = [name]
        ng = dst.node_groups[0]
        if ng is None or not tam_assets.is_tam(ng):
            if ng is not None and ng.users == 0 and ng.library is None:
                bpy.data.node_groups.remove(ng)
            raise UserError(f"{name!r} in {Path(path).name} is a node group but not a TAM")
        if method == "APPEND_REUSE":
            digest = ng.get(tam_assets.HASH_KEY)
            for other in tam_assets.all_tams():
                if other != ng and other.library is None and other.get(tam_assets.HASH_KEY) == digest:
                    bpy.data.node_groups.remove(ng)
                    return other, "Reused"
        if ng.library is None:
            ng.use_fake_user = True
        return ng, "Linked" if method == "LINK" else "Appended"


class _OnNamedTam:
    """Operators on one TAM: the one named, else the active one."""

    tam_name: StringProperty(name="TAM", default="",  # type: ignore[valid-type]
                             description="Name of the TAM (default: the active one)")

    @classmethod
    def poll(cls, context: Any) -> bool:
        return _poll_has_tam(cls, context)


class TAM_OT_mark_asset(_OnNamedTam, bpy.types.Operator):
    bl_idname = "tam.mark_asset"
    bl_label = "Mark TAM as Asset"
    bl_description = ("Mark the active TAM as an asset, with a tone ramp preview, a description and tags, "
                      "so it shows in the Asset Browser once this file is saved in an asset library")
    bl_options = {"REGISTER", "UNDO"}

    def execute(self, context: Any) -> set[str]:
        try:
            ng = _tam_or_error(context, self.tam_name)
            if ng.library is not None:
                raise UserError(f"{ng.name_full!r} is linked: mark it in its own file")
            tam_assets.mark_asset(ng)
        except (UserError, ValueError) as exc:
            _report(self, "ERROR", str(exc))
            return {"CANCELLED"}
        _report(self, "INFO", f"Marked {ng.name!r} as an asset")
        return {"FINISHED"}


class TAM_OT_update_preview(_OnNamedTam, bpy.types.Operator):
    bl_idname = "tam.update_preview"
    bl_label = "Update Preview"
    bl_description = "Render the active TAM's tone ramp into its preview (the Asset Browser thumbnail)"
    bl_options = {"REGISTER", "UNDO"}

    def execute(self, context: Any) -> set[str]:
        try:
            ng = _tam_or_error(context, self.tam_name)
            if ng.library is not None:
                raise UserError(f"{ng.name_full!r} is linked: update it in its own file")
            tam_assets.set_preview(ng, tam_assets.tam_from_block(ng))
        except (UserError, ValueError) as exc:
            _report(self, "ERROR", str(exc))
            return {"CANCELLED"}
        _report(self, "INFO", f"Updated the preview of {ng.name!r}")
        return {"FINISHED"}


class TAM_OT_show_sheet(_OnNamedTam, bpy.types.Operator):
    bl_idname = "tam.show_sheet"
    bl_label = "Show Sheet"
    bl_description = ("Put the active TAM's contact sheet (tones across, levels down) into an image, shown "
                      "in an Image Editor if one is open")
    bl_options = {"REGISTER", "UNDO"}

    def execute(self, context: Any) -> set[str]:
        try:
            ng = _tam_or_error(context, self.tam_name)
            tam = tam_assets.tam_from_block(ng)
        except (UserError, ValueError) as exc:
            _report(self, "ERROR", str(exc))
            return {"CANCELLED"}
        sheet = tam_images.contact_sheet(tam)
        h, w = sheet.shape[:2]
        name = f"TAM Sheet: {ng.name}"
        image = bpy.data.images.get(name)
        if image is None or tuple(image.size) != (w, h):
            if image is not None:
                bpy.data.images.remove(image)
            image = bpy.data.images.new(name, w, h, alpha=False)
        rgb = sheet[::-1].astype(np.float32) / 255.0  # Blender's rows run bottom to top
        rgba = np.concatenate([rgb, np.ones((h, w, 1), np.float32)], axis=2)
        image.pixels.foreach_set(rgba.ravel())
        image.update()
        for area in getattr(context.screen, "areas", []):
            if area.type == "IMAGE_EDITOR":
                area.spaces.active.image = image
                break
        _report(self, "INFO", f"Sheet of {ng.name!r} in image {name!r}")
        return {"FINISHED"}


CLASSES = (
    TAM_OT_cancel_job,
    TAM_OT_new_canvas,
    TAM_OT_bake_grease_pencil,
    TAM_OT_measure_canvas,
    TAM_OT_generate,
    TAM_OT_add_builtin,
    TAM_OT_export,
    TAM_OT_export_png,
    TAM_OT_import_tam,
    TAM_OT_import_png,
    TAM_OT_assign,
    TAM_OT_assign_asset,
    TAM_OT_mark_asset,
    TAM_OT_update_preview,
    TAM_OT_show_sheet,
)
