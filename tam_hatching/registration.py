"""Everything the add-on hands to Blender, in one place (after VRM-Addon-for-Blender's registration.py).

Adding something is one line in one of the lists below:

- CLASSES: bpy classes, registered in this order and unregistered in reverse. Put a PropertyGroup
  before every class or property that points at it. Name classes with a `TAM_` prefix
  (operators: bl_idname "tam_hatching.<name>"), which the install test looks for.
- POINTER_PROPERTIES: (bpy type, PropertyGroup) pairs; each becomes `<type>.tam_hatching`,
  e.g. `(bpy.types.Scene, TAM_SceneSettings)` gives `scene.tam_hatching`. One per type, so all
  of the add-on's data on an ID lives under one name. The PropertyGroup must be in CLASSES.
- HANDLERS: (name of a list in bpy.app.handlers, function) pairs. Decorate a function with
  @bpy.app.handlers.persistent if it must survive loading a .blend file.
- HOOKS: (setup, teardown) pairs of no-argument functions for anything else, such as menu entries
  or adding the engine to built-in panels' COMPAT_ENGINES; set up last, torn down first.

unregister() undoes whatever is in place, so it also cleans up after a register() that failed
half way (register() calls it itself before re-raising).
"""

from __future__ import annotations

import atexit
import logging
from collections.abc import Callable
from functools import partial

import bpy
from bpy.props import PointerProperty

from . import jobs, preferences, properties, versioning
from .assets import operators as assets_operators
from .authoring import canvas
from .authoring import operators as authoring_operators
from .nodes import eevee_operators
from .preferences import ADDON_PACKAGE  # the top-level package: tam_hatching or bl_ext.<repo>.tam_hatching
from .render import engine, solid_overlay, unwrap, world_handlers
from .ui import material_panel, render_panels, sidebar

logger = logging.getLogger(__name__)

# The one attribute the add-on adds to each bpy type, e.g. bpy.types.Object.tam_hatching.
PROPERTY_NAME = "tam_hatching"

CLASSES: list[type] = [
    preferences.TAM_AddonPreferences,
    properties.TAM_ObjectSettings,
    properties.TAM_SceneSettings,
    engine.TAM_RenderEngine,
    *jobs.CLASSES,
    *authoring_operators.CLASSES,
    *assets_operators.CLASSES,
    *unwrap.CLASSES,
    *eevee_operators.CLASSES,
    *sidebar.CLASSES,
    *render_panels.CLASSES,
    *material_panel.CLASSES,
]

POINTER_PROPERTIES: list[tuple[type[bpy.types.bpy_struct], type[bpy.types.PropertyGroup]]] = [
    (bpy.types.Object, properties.TAM_ObjectSettings),
    (bpy.types.Scene, properties.TAM_SceneSettings),
    (bpy.types.WindowManager, sidebar.TAM_WindowSettings),
]

HANDLERS: list[tuple[str, Callable[..., None]]] = [
    *versioning.HANDLERS,  # first: the others read the settings it writes
    ("depsgraph_update_post", canvas.on_depsgraph_update),
    ("load_post", canvas.on_load_post),
    ("depsgraph_update_post", engine.on_depsgraph_update),
    ("save_pre", engine.on_save_pre),
    *world_handlers.HANDLERS,
    *eevee_operators.HANDLERS,
]

HOOKS: list[tuple[Callable[[], None], Callable[[], None]]] = [
    (versioning.check_open_file, versioning.stop_check),
    (engine.add_compat_panels, engine.remove_compat_panels),
    (sidebar.add_menus, sidebar.remove_menus),
    (unwrap.add_menu, unwrap.remove_menu),
    (solid_overlay.register_hook, solid_overlay.unregister_hook),
]

# Teardowns of the hooks whose setup ran, so unregister() undoes only what happened.
_hook_teardowns: list[Callable[[], None]] = []


def register() -> None:
    atexit.register(_unregister_at_exit)
    owners = [owner for owner, _group in POINTER_PROPERTIES]
    if len(set(owners)) != len(owners):
        raise ValueError(f"POINTER_PROPERTIES names a type twice: {owners}")
    try:
        for cls in CLASSES:
            bpy.utils.register_class(cls)
        for owner, group in POINTER_PROPERTIES:
            setattr(owner, PROPERTY_NAME, PointerProperty(type=group))
        for list_name, function in HANDLERS:
            handlers = getattr(bpy.app.handlers, list_name)
            if function not in handlers:
                handlers.append(function)
        for setup, teardown in HOOKS:
            setup()
            _hook_teardowns.append(teardown)
    except Exception:
        logger.exception("registering %s failed; undoing what was registered", ADDON_PACKAGE)
        _undo()
        raise


def unregister() -> None:
    atexit.unregister(_unregister_at_exit)
    errors = _undo()
    if errors:
        raise RuntimeError(f"unregistering {ADDON_PACKAGE} left errors: {errors}")


def _unregister_at_exit() -> None:
    # bpy 4.5 as a Python module hangs at interpreter exit while add-on classes (a RenderEngine, among
    # others) are still registered: undo the whole registration first.  Harmless on 5.0 and in the app.
    try:
        unregister()
    except Exception:  # exiting anyway
        pass


def _undo() -> list[str]:
    """Undo every registration step that is in place, in reverse; never stops half way."""
    errors: list[str] = []

    def attempt(what: str, action: Callable[[], object]) -> None:
        try:
            action()
        except Exception as ex:
            logger.exception("unregistering %s: %s failed", ADDON_PACKAGE, what)
            errors.append(f"{what}: {ex}")

    while _hook_teardowns:
        teardown = _hook_teardowns.pop()
        attempt(f"hook {teardown!r}", teardown)

    listed = {id(function) for _list_name, function in HANDLERS}
    for list_name in dir(bpy.app.handlers):
        handlers = getattr(bpy.app.handlers, list_name)
        if not isinstance(handlers, list):
            continue
        # Any function of this package goes too: after a reload the one in place is an older object.
        for function in [f for f in handlers if id(f) in listed or _is_ours(f)]:
            attempt(f"handler {list_name}", partial(handlers.remove, function))

    for owner, _group in reversed(POINTER_PROPERTIES):
        if PROPERTY_NAME in owner.bl_rna.properties.keys():  # noqa: SIM118 (a bpy collection)
            attempt(f"{owner.__name__}.{PROPERTY_NAME}", partial(delattr, owner, PROPERTY_NAME))

    for cls in reversed(CLASSES):
        if getattr(cls, "is_registered", False):
            attempt(f"class {cls.__name__}", partial(bpy.utils.unregister_class, cls))
    return errors


def _is_ours(function: object) -> bool:
    module = getattr(function, "__module__", None) or ""
    return module == ADDON_PACKAGE or module.startswith(ADDON_PACKAGE + ".")
