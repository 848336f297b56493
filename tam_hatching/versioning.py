"""Files saved before a default changed keep their look.

A property left at its default is not stored in the .blend: it reads as the running add-on's default. So
when a default changes, a file saved before draws differently unless its values are written out
explicitly, as Blender's own versioning does for its defaults. Every file this version opens (or is
enabled over) has its scenes stamped with DEFAULTS_VERSION in memory, so whatever writes it next (a save,
an auto-save, the session kept at quit) carries the stamp. A file without the stamp that used TAM
Hatching (a scene on the engine, a TAM, an EEVEE hatching group or an object with TAM settings) gets the
earlier defaults written into every property it left at the default; a file that never used it gets
nothing, so switched to the engine it draws with the current defaults.
"""

from __future__ import annotations

from typing import Any

import bpy

from .assets import datablocks as assets
from .nodes import eevee_group
from .render.engine import ENGINE_ID

# 2: the 512 px default TAM (5 levels) at Stroke Scale 2; 3: lapped patches made on render for meshes
# without a UV map
DEFAULTS_VERSION = 3

# What version 1 drew with, where a file left the property unset.
_V1_SCENE = {"default_size": 256, "default_levels": 4}
_V1_OBJECT = {"stroke_scale": 4.0}
# What versions 1 and 2 drew with: meshes without a UV map through the box projection.
_V2_SCENE = {"lapped_on_render": False}


def _local(blocks: Any) -> list[Any]:
    return [b for b in blocks if b.library is None]


def _has_settings(ob: Any) -> bool:
    s = getattr(ob, "tam_hatching", None)
    if s is None:
        return False
    return any(s.is_property_set(p.identifier) for p in s.bl_rna.properties if p.identifier != "rna_type")


def uses_tam_hatching() -> bool:
    """The open file was made with this add-on: something in it is drawn or set up by it."""
    if any(s.render.engine == ENGINE_ID for s in _local(bpy.data.scenes)):
        return True
    if any(assets.is_tam(ng) or eevee_group.GROUP_KEY in ng for ng in bpy.data.node_groups):
        return True
    return any(_has_settings(ob) for ob in _local(bpy.data.objects))


def _set_unset(owner: Any, values: dict[str, Any]) -> int:
    s = getattr(owner, "tam_hatching", None)
    changed = 0
    for name, value in values.items():
        if s is not None and not s.is_property_set(name):
            try:
                setattr(s, name, value)
            except (AttributeError, TypeError):  # e.g. a library override that cannot take it
                continue
            changed += 1
    return changed


def version_file() -> int:
    """Write the earlier defaults into a file from before DEFAULTS_VERSION that used TAM Hatching, then
    stamp it; return how many properties were written.
    """
    scenes = _local(bpy.data.scenes)
    changed = 0
    version = max((s.tam_hatching.defaults_version for s in scenes), default=DEFAULTS_VERSION)
    if version < DEFAULTS_VERSION and uses_tam_hatching():
        kept = []
        if version < 2:
            v1 = sum(_set_unset(s, _V1_SCENE) for s in scenes)
            v1 += sum(_set_unset(ob, _V1_OBJECT) for ob in assets.assignable(_local(bpy.data.objects)))
            if v1:
                kept.append("Stroke Scale 4, a 256 px default TAM of 4 levels")
            changed += v1
        v2 = sum(_set_unset(s, _V2_SCENE) for s in scenes)
        if v2:
            kept.append("the box projection on meshes without a UV map (Lapped Patches on Render off)")
        changed += v2
        if changed:
            print(
                f"TAM Hatching: a file from an earlier version: kept its look by setting {changed} "
                f"properties it left at the earlier defaults ({'; '.join(kept)})",
                flush=True,
            )
    stamp_file()
    return changed


def stamp_file() -> None:
    """Mark the open file's scenes as made with the current defaults."""
    for scene in _local(bpy.data.scenes):
        s = scene.tam_hatching
        if s.defaults_version != DEFAULTS_VERSION:
            try:
                s.defaults_version = DEFAULTS_VERSION
            except (AttributeError, TypeError):
                pass


@bpy.app.handlers.persistent
def on_load_post(*_args: Any) -> None:
    version_file()


@bpy.app.handlers.persistent
def on_save_pre(*_args: Any) -> None:
    stamp_file()  # scenes added since the file was opened


HANDLERS = [("load_post", on_load_post), ("save_pre", on_save_pre)]


def check_open_file() -> None:
    """Enabled over an open file (or updated in a session): version it now. At start-up Blender keeps
    bpy.data out of reach while add-ons register; the file's load_post follows then.
    """
    try:
        bpy.data.scenes  # noqa: B018 (a probe: _RestrictData has no scenes)
    except AttributeError:
        return
    version_file()


def stop_check() -> None:
    """Nothing to undo (check_open_file leaves nothing registered)."""
