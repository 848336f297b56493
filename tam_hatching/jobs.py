"""Operator plumbing the features share: reports scripts can read, the preferences' defaults, background jobs.

Long work (a bake, generating a TAM) runs in a worker thread that touches no Blender data: strokes are
read before it starts and the result is stored after it ends, on the main thread. Invoked from the
interface the operator is modal: a timer shows progress, Esc cancels, the interface stays live. Run from
a script or in background mode (``bpy.app.background``, no event loop) the same work runs synchronously.
Errors are reported as ERROR (a script sees a RuntimeError carrying the message) and change nothing.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable
from typing import Any

import bpy
from bpy.props import IntProperty

from .assets import datablocks as tam_assets
from .authoring import canvas as gpen
from .core.bake import BakeError
from .core.generate import Cancelled
from .core.tam import MAX_SIZE, MAX_TONES, MIN_SIZE
from .preferences import (
    DEFAULT_BAKE_RESOLUTION,
    DEFAULT_CANDIDATE_COUNT,
    DEFAULT_LEVELS,
    DEFAULT_TAM_RESOLUTION,
    DEFAULT_TONE_COUNT,
    get_preferences,
)
from .render.shaders import MAX_LEVELS

# Every report of this add-on's operators, newest last: scripts (and tests) can read what happened.
REPORTS: list[tuple[str, str]] = []
_MAX_REPORTS = 200


class UserError(Exception):
    """A problem to report to the artist; the operator cancels and changes nothing."""


def _report(op: bpy.types.Operator, level: str, message: str) -> None:
    op.report({level}, message)
    REPORTS.append((level, message))
    del REPORTS[:-_MAX_REPORTS]


def _defaults(context: bpy.types.Context, bake: bool = False) -> tuple[int, int, int]:
    """(tones, finest resolution, candidates) from the add-on's preferences (`bake`: a drawing's)."""
    prefs = get_preferences(context)
    if prefs is None:
        resolution = DEFAULT_BAKE_RESOLUTION if bake else DEFAULT_TAM_RESOLUTION
        return DEFAULT_TONE_COUNT, resolution, DEFAULT_CANDIDATE_COUNT
    resolution = prefs.bake_resolution if bake else prefs.tam_resolution
    return prefs.tone_count, resolution, prefs.candidate_count


def _selected_targets(context: bpy.types.Context) -> list[Any]:
    return tam_assets.assignable(getattr(context, "selected_objects", None) or [])


def _assign_note(objects: list[Any]) -> str:
    if not objects:
        return "; it is the scene's active TAM (select objects and use Assign to draw them with it)"
    names = ", ".join(o.name for o in objects[:3]) + (" ..." if len(objects) > 3 else "")
    return f"; assigned to {len(objects)} object(s): {names}"


# --- background jobs ---------------------------------------------------------------------------------


class Job:
    """Work in a thread: `work(progress)` where progress(fraction) returns False once cancelled."""

    def __init__(self, label: str, work: Callable[[Callable[[float], bool]], Any]) -> None:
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


# The size options of every operator that makes a TAM; SKIP_SAVE: not remembered from the last run, so
# that leaving them out means the preferences' values.
def tones_property(description: str) -> Any:
    """The Tones option of an operator that makes a TAM."""
    return IntProperty(
        name="Tones",
        default=DEFAULT_TONE_COUNT,
        min=1,
        max=MAX_TONES,
        options={"SKIP_SAVE"},
        description=description,
    )


def resolution_property(description: str, default: int = DEFAULT_TAM_RESOLUTION) -> Any:
    """The Resolution (finest level size) option of an operator that makes a TAM."""
    return IntProperty(
        name="Resolution",
        default=default,
        min=MIN_SIZE,
        max=MAX_SIZE,
        subtype="PIXEL",
        options={"SKIP_SAVE"},
        description=description,
    )


def levels_property(description: str, default: int = DEFAULT_LEVELS) -> Any:
    """The Levels option of an operator that makes a TAM."""
    # No more than the shaders take: a TAM with more levels would not render.
    return IntProperty(name="Levels", default=default, min=1, max=MAX_LEVELS, description=description)


class _JobOperator:
    """Mixin: subclasses define prepare(context) -> (label, work) and finish(context, result) -> set."""

    _job: Job | None = None
    _timer: Any = None

    @classmethod
    def _poll_idle(cls) -> bool:
        if current_job() is not None:
            cls.poll_message_set(  # type: ignore[attr-defined]  # bpy.types.Operator's, mixed in
                f"Busy: {current_job().label} (Esc or Cancel to stop it)"
            )
            return False
        return True

    def prepare(self, context: bpy.types.Context) -> tuple[str, Callable]:
        raise NotImplementedError

    def finish(self, context: bpy.types.Context, result: Any) -> set[str]:
        raise NotImplementedError

    def execute(self, context: bpy.types.Context) -> set[str]:
        try:
            _label, work = self.prepare(context)
            result = work(lambda _fraction: True)
        except (UserError, BakeError, ValueError) as exc:
            _report(self, "ERROR", str(exc))
            return {"CANCELLED"}
        return self._finish_safely(context, result)

    def invoke(self, context: bpy.types.Context, _event: Any) -> set[str]:
        if bpy.app.background or context.window is None:
            return self.execute(context)
        try:
            label, work = self.prepare(context)
        except (UserError, BakeError, ValueError) as exc:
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

    def modal(self, context: bpy.types.Context, event: bpy.types.Event) -> set[str]:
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
            if not isinstance(job.error, UserError | BakeError | ValueError):
                job.error = RuntimeError(f"{job.label} failed: {type(job.error).__name__}: {job.error}")
            _report(self, level, str(job.error))
            return {"CANCELLED"}
        return self._finish_safely(context, job.result)

    def cancel(self, context: bpy.types.Context) -> None:
        """Blender ends the operator (file loaded, window closed): stop the worker, keep nothing."""
        if self._job is not None:
            self._job.cancel()
        self._end(context)

    def _finish_safely(self, context: bpy.types.Context, result: Any) -> set[str]:
        try:
            return self.finish(context, result)
        except (UserError, BakeError, ValueError) as exc:
            _report(self, "ERROR", str(exc))
            return {"CANCELLED"}

    def _status(self, context: bpy.types.Context) -> None:
        job = self._job
        text = (
            f"{job.label}: stopping ..."
            if job.cancel_requested
            else f"{job.label}: {job.progress:.0%}   (Esc to cancel)"
        )
        if context.workspace is not None:
            context.workspace.status_text_set(text)
        gpen._redraw_panels()

    def _end(self, context: bpy.types.Context) -> None:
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
    def poll(cls, context: bpy.types.Context) -> bool:
        if current_job() is None:
            cls.poll_message_set("Nothing is running")
            return False
        return True

    def execute(self, context: bpy.types.Context) -> set[str]:
        current_job().cancel()
        _report(self, "INFO", "Cancelling ...")
        return {"FINISHED"}


CLASSES = (TAM_OT_cancel_job,)
