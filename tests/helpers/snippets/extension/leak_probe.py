"""Blender snippet of tests/install/test_extension.py (LEAK_PROBE)."""

import sys
from typing import TYPE_CHECKING

import addon_utils

if TYPE_CHECKING:
    from ..child import bpy


def _subclasses(root):
    seen, stack = [], [root]
    while stack:
        for sub in stack.pop().__subclasses__():
            if sub not in seen:
                seen.append(sub)
                stack.append(sub)
    return seen


def _ours(name, pkg):
    return name == pkg or name.startswith(pkg + ".")


def snapshot(pkg):
    """Everything a registered add-on can leave in bpy, as sorted lists of names."""
    props = []
    for name in dir(bpy.types):
        rna = getattr(getattr(bpy.types, name, None), "bl_rna", None)
        try:
            keys = rna.properties.keys() if rna is not None else []
        except Exception:
            keys = []
        props += [f"{name}.{key}" for key in keys if key.lower().startswith("tam")]
    handlers = []
    for name in dir(bpy.app.handlers):
        funcs = getattr(bpy.app.handlers, name)
        if isinstance(funcs, list):
            handlers += [
                f"{name}:{getattr(f, '__module__', '')}.{getattr(f, '__qualname__', '')}"
                for f in funcs
                if _ours(getattr(f, "__module__", "") or "", pkg)
            ]
    return {
        "types": sorted(n for n in dir(bpy.types) if n.lower().startswith("tam")),
        "classes": sorted(
            {
                f"{c.__module__}.{c.__qualname__}"
                for c in _subclasses(bpy.types.bpy_struct)
                if _ours(c.__module__ or "", pkg) and getattr(c, "is_registered", False)
            }
        ),
        "props": sorted(props),
        "handlers": sorted(handlers),
        "addon_enabled": pkg in bpy.context.preferences.addons,
    }


def raise_error(ex):
    raise ex


def enable(pkg):
    mod = addon_utils.enable(pkg, default_set=True, handle_error=raise_error)
    assert mod is not None, f"enable({pkg!r}) returned None"
    return mod


def disable(pkg):
    addon_utils.disable(pkg, default_set=True, handle_error=raise_error)


def check_lists(pkg, registered):
    """registration.py's own lists agree with `registered`."""
    reg = sys.modules[pkg + ".registration"]
    for cls in reg.CLASSES:
        assert getattr(cls, "is_registered", False) == registered, (cls, registered)
    for owner, _group in reg.POINTER_PROPERTIES:
        assert hasattr(owner, reg.PROPERTY_NAME) == registered, (owner, registered)
    for list_name, function in reg.HANDLERS:
        assert (function in getattr(bpy.app.handlers, list_name)) == registered, (function, registered)
    return len(reg.CLASSES)


def cycle(pkg, times):
    """Enable/disable `times` times; return the snapshots and what the enabled add-on showed."""
    before = snapshot(pkg)
    enabled, after, prefs = [], [], None
    for _ in range(times):
        mod = enable(pkg)
        enabled.append(snapshot(pkg))
        class_count = check_lists(pkg, True)
        p = bpy.context.preferences.addons[pkg].preferences
        prefs = {
            "type": type(p).__name__,
            "tam_resolution": p.tam_resolution,
            "bake_resolution": p.bake_resolution,
            "tone_count": p.tone_count,
            "candidate_count": p.candidate_count,
        }
        disable(pkg)
        after.append(snapshot(pkg))
        check_lists(pkg, False)
    return {
        "before": before,
        "enabled": enabled,
        "after": after,
        "prefs": prefs,
        "class_count": class_count,
        "file": mod.__file__,
        "object_prop": hasattr(bpy.types.Object, "tam_hatching"),
        "scene_prop": hasattr(bpy.types.Scene, "tam_hatching"),
    }
