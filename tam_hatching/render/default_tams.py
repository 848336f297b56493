"""A scene's default TAM: the copy saved in the .blend (a carrier node group), else the built-in one
(core/builtins.py, cached on disk); and the TAM each object is drawn with.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from functools import lru_cache
from typing import Any

import bpy

from ..assets.datablocks import (
    DEFAULT_KEY,
    assignable,
    cache_dir,
    default_carrier,
    get_tam_for_object,
    new_tam,
    tam_block_for_object,
    tam_from_block,
)
from ..core.builtins import builtin_sizes, builtin_tam
from ..core.generate import DEFAULT_SIZES
from ..core.tam import Tam


def default_key(style: str, tones: int, size: int, levels: int, seed: int) -> str:
    """What names a scene's default TAM: the settings a user picks, not the generator's version, so a default
    saved in a .blend keeps its look on a machine whose add-on or numpy differ.
    """
    return json.dumps([str(style), int(tones), list(builtin_sizes(size, levels)), int(seed)])


def default_settings(scene: Any) -> tuple[str, int, int, int, int]:
    s = scene.tam_hatching
    return s.default_style, s.default_tones, s.default_size, s.default_levels, s.default_seed


@lru_cache(maxsize=16)
def builtin_default(style: str, tones: int, size: int, levels: int, seed: int) -> Tam:
    """The built-in TAM of a style, the same one *Add Built-in TAM* adds: from the built-ins' file cache, else
    generated (takes seconds) and cached there; kept per process and parameter set.
    """
    sizes = builtin_sizes(size, levels)
    return builtin_tam(style, int(tones), sizes, int(seed), folder=cache_dir())


def default_tam(
    style: str = "hatch",
    tones: int = 64,
    size: int = DEFAULT_SIZES[0],
    levels: int = len(DEFAULT_SIZES),
    seed: int = 1,
) -> Tam:
    """A scene's default TAM: the copy saved in the open .blend (store_default_tams), else the built-in."""
    carrier = default_carrier(default_key(style, tones, size, levels, seed))
    if carrier is not None:
        try:
            tam = tam_from_block(carrier)
        except ValueError as exc:  # damaged: the built-in is the same TAM
            print(f"TAM Hatching: {exc}; using the built-in default instead", flush=True)
            tam = None
        if tam is not None:
            return tam
    return builtin_default(style, int(tones), int(size), int(levels), int(seed))


def scene_default_tam(scene: Any) -> Tam:
    return default_tam(*default_settings(scene))


def resolve_tam(obj: Any, scene: Any, default: Callable[[], Tam] | None = None) -> Tam:
    """The TAM an object is drawn with: its own, else the scene's default (``default()``, which a caller
    drawing many objects makes once for all of them).
    """
    tam = get_tam_for_object(obj)
    if tam is None and getattr(obj, "original", None) is not None and obj.original is not obj:
        tam = get_tam_for_object(obj.original)
    if tam is not None:
        return tam
    return default() if default is not None else scene_default_tam(scene)


def store_default_tams(engine_id: str) -> list[Any]:
    """Save each hatched scene's default TAM into the .blend (a carrier node group) where an object is drawn
    with it, so that any machine renders the file without generating it, and drop the saved defaults
    nothing needs any more.  Runs before a save, on the main thread.  Returns the carriers kept.
    """
    needed: dict[str, Any] = {}
    for scene in bpy.data.scenes:
        if scene.library is not None or scene.render.engine != engine_id:
            continue
        if any(tam_block_for_object(o) is None for o in assignable(scene.objects)):
            needed.setdefault(default_key(*default_settings(scene)), scene)
    kept = []
    for key, scene in needed.items():
        carrier = default_carrier(key)
        if carrier is None:
            label = scene.tam_hatching.default_style.replace("_", " ").title()
            carrier = new_tam(scene_default_tam(scene), f"TAM Default {label}")
            carrier[DEFAULT_KEY] = key
        kept.append(carrier)
    for ng in list(bpy.data.node_groups):
        # Only the fake user left: no object was given it by hand.
        if ng.library is None and DEFAULT_KEY in ng and ng not in kept and ng.users <= int(ng.use_fake_user):
            bpy.data.node_groups.remove(ng)
    return kept


# --- colour -------------------------------------------------------------------------------------------------
