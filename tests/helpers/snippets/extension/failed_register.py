"""Blender snippet of tests/install/test_extension.py (test_failed_register_leaves_nothing_behind()), run
after extension/leak_probe.
"""

from typing import TYPE_CHECKING, Any

from bpy.app.handlers import persistent
from bpy.props import IntProperty

import tam_hatching.registration as reg

if TYPE_CHECKING:
    from ..child import bpy, emit
    from .leak_probe import snapshot


class TAM_PG_probe(bpy.types.PropertyGroup):
    value: IntProperty()


class TAM_OT_broken(bpy.types.Operator):
    bl_idname = "not a valid idname"  # register_class raises on this
    bl_label = "Broken"


@persistent
def probe_handler(*_args):
    pass


calls = []


def failing_setup():
    raise RuntimeError("setup failed on purpose")


pkg = "tam_hatching"
before = snapshot(pkg)
saved = (list(reg.CLASSES), list(reg.POINTER_PROPERTIES), list(reg.HANDLERS), list(reg.HOOKS))
reg.CLASSES.append(TAM_PG_probe)
reg.POINTER_PROPERTIES[:] = [(bpy.types.Object, TAM_PG_probe), (bpy.types.Scene, TAM_PG_probe)]
reg.HANDLERS.append(("load_post", probe_handler))

outcomes: dict[str, Any] = {}
# 1. Fails in a hook, after classes, properties, handlers and one hook are in place.
reg.HOOKS[:] = [
    (lambda: calls.append("setup"), lambda: calls.append("teardown")),
    (failing_setup, lambda: calls.append("never")),
]
try:
    reg.register()
    outcomes["hook"] = "registered"
except RuntimeError as ex:
    outcomes["hook"] = str(ex)
outcomes["hook_left"] = (
    snapshot(pkg) == before
    and not hasattr(bpy.types.Object, "tam_hatching")
    and TAM_PG_probe.is_registered is False
)
outcomes["handler_left"] = probe_handler in bpy.app.handlers.load_post

# 2. Fails on a class after others registered.
reg.HOOKS[:] = []
reg.CLASSES.append(TAM_OT_broken)
try:
    reg.register()
    outcomes["class"] = "registered"
except Exception as ex:
    outcomes["class"] = type(ex).__name__
outcomes["class_left"] = snapshot(pkg) == before and TAM_PG_probe.is_registered is False
reg.CLASSES.remove(TAM_OT_broken)

# 3. A full register shows everything; unregister removes it; a second unregister is harmless.
reg.register()
registered = snapshot(pkg)
outcomes["props_on"] = [hasattr(bpy.types.Object, "tam_hatching"), hasattr(bpy.types.Scene, "tam_hatching")]
outcomes["handler_on"] = probe_handler in bpy.app.handlers.load_post
reg.unregister()
reg.unregister()
outcomes["final_clean"] = snapshot(pkg) == before
outcomes["registered_props"] = registered["props"]
outcomes["calls"] = calls
reg.CLASSES[:], reg.POINTER_PROPERTIES[:], reg.HANDLERS[:], reg.HOOKS[:] = saved
emit(outcomes)
