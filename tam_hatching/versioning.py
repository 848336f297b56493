"""Files saved before a default changed keep their look.

A property left at its default is not stored in the .blend: it reads as the running add-on's default. So
when a default changes, a file saved before draws differently unless, on load, its values are written
out explicitly, as Blender's own versioning does for its defaults. Files saved by this version carry
DEFAULTS_KEY on their scenes. A file without it that used TAM Hatching (a scene on the engine, a TAM, an
EEVEE hatching group or an object with TAM settings) gets the earlier defaults written into every
property it left at the default; a file that never used it gets nothing, so switched to the engine it
draws with the current defaults.
"""

from __future__ import annotations

from typing import Any

import bpy

from .nodes import assets, eevee_group
from .render.engine import ENGINE_ID

DEFAULTS_VERSION = 2  # 2: the 512 px default TAM (5 levels) at Stroke Scale 2
DEFAULTS_KEY = "tam_hatching_defaults"  # int on a Scene: the defaults the file was saved with

# What version 1 drew with, where a file left the property unset.
_V1_SCENE = {"default_size": 256, "default_levels": 4}
_V1_OBJECT = {"stroke_scale": 4.0}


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


def version_file() -> int:
    """Write the earlier defaults into a file from before DEFAULTS_VERSION; return how many properties."""
    scenes = _local(bpy.data.scenes)
    if any(int(s.get(DEFAULTS_KEY, 0)) >= DEFAULTS_VERSION for s in scenes) or not uses_tam_hatching():
        return 0
    changed = 0
    for owners, values in ((scenes, _V1_SCENE), (_local(bpy.data.objects), _V1_OBJECT)):
        for owner in owners:
            s = getattr(owner, "tam_hatching", None)
            if s is None:
                continue
            for name, value in values.items():
                if not s.is_property_set(name):
                    try:
                        setattr(s, name, value)
                    except (AttributeError, TypeError):  # e.g. a library override that cannot take it
                        continue
                    changed += 1
    stamp_file()
    if changed:
        print(
            f"TAM Hatching: a file from an earlier version: kept its look by setting {changed} properties "
            "it left at the earlier defaults (Stroke Scale 4, a 256 px default TAM of 4 levels)",
            flush=True,
        )
    return changed


def stamp_file() -> None:
    """Mark the open file's scenes as saved with the current defaults (where it uses the add-on)."""
    if not uses_tam_hatching():
        return
    for scene in _local(bpy.data.scenes):
        if scene.get(DEFAULTS_KEY) != DEFAULTS_VERSION:
            scene[DEFAULTS_KEY] = DEFAULTS_VERSION


@bpy.app.handlers.persistent
def on_load_post(*_args: Any) -> None:
    version_file()


@bpy.app.handlers.persistent
def on_save_pre(*_args: Any) -> None:
    stamp_file()


HANDLERS = [("load_post", on_load_post), ("save_pre", on_save_pre)]
