"""When worlds are evaluated (world_probe.py): before the frame, on the main thread, since a render cannot
start another.  Command-line and scripted renders: render_pre.  In the app: a timer shortly after the
world changes (render_pre runs on the render thread there, and world_probe.ensure declines).
"""

from __future__ import annotations

import logging
from typing import Any

import bpy

from . import world_probe
from .engine import ENGINE_ID
from .scene_shading import scene_worlds, world_light

logger = logging.getLogger(__name__)


def _hatched_worlds() -> list[Any]:
    return [
        world
        for sc in bpy.data.scenes
        if sc.render.engine == ENGINE_ID and getattr(sc.tam_hatching, "tone_from", "SCENE") == "SCENE"
        for world in scene_worlds(sc)
    ]


def _evaluate_worlds(worlds: list[Any]) -> bool:
    """Evaluate the worlds that need it; True if one was rendered."""
    done = False
    for world in worlds:
        before = world_probe.cached(world)[0]
        world_light(world, evaluate=True)
        done |= before is None and world_probe.cached(world)[0] is not None
    return done


@bpy.app.handlers.persistent
def on_render_pre(scene: Any, *_args: Any) -> None:
    """Command-line and scripted renders: the frame's world, here before the engine draws (render_pre
    runs on the main thread there; in the app it runs on the render thread, and ensure() declines).
    """
    if world_probe.BUSY.locked() or scene.render.engine != ENGINE_ID:
        return
    worlds = scene_worlds(scene)  # the scene's, and its view layers' overrides
    if worlds and getattr(scene.tam_hatching, "tone_from", "SCENE") == "SCENE":
        _evaluate_worlds(worlds)


def _later() -> None:
    try:
        worlds = _hatched_worlds()
        if _evaluate_worlds(worlds):
            for world in worlds:
                world.update_tag()  # the viewport reads the lights again
    except (ReferenceError, RuntimeError, AttributeError) as e:
        logger.warning("TAM Hatching: evaluating the world failed: %s", e)


@bpy.app.handlers.persistent
def on_depsgraph_update(scene: Any, _depsgraph: Any = None) -> None:
    """In the app: a changed world is evaluated shortly after, from a timer (not inside the update, and
    not on every step of a drag).
    """
    if bpy.app.background or world_probe.BUSY.locked():
        return
    waiting = [w for w in _hatched_worlds() if world_light(w).probed and world_probe.cached(w)[0] is None]
    if waiting:
        # A quarter second after the last change: dragging a sky's slider renders once, when it stops.
        if bpy.app.timers.is_registered(_later):
            bpy.app.timers.unregister(_later)
        bpy.app.timers.register(_later, first_interval=0.25)


HANDLERS = [("render_pre", on_render_pre), ("depsgraph_update_post", on_depsgraph_update)]
