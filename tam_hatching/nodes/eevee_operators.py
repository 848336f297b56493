"""Operators and update handler of the EEVEE node path (``eevee_group``, ``eevee_materials``); the panel is
``ui/material_panel.py``.
"""

from __future__ import annotations

from typing import Any

import bpy
from bpy.app.handlers import persistent

from ..jobs import _report
from . import eevee_group, eevee_materials, view_curve


def _summary(what: str, res: eevee_materials.Outcome) -> str:
    text = f"{what} {len(res.changed)} material(s)"
    if res.changed:
        text += ": " + ", ".join(res.changed[:4]) + (" ..." if len(res.changed) > 4 else "")
    if res.created:
        text += f"; new material(s) for objects without one: {', '.join(res.created)}"
    return text


class TAM_OT_hatch_materials(bpy.types.Operator):
    bl_idname = "tam.hatch_materials"
    bl_label = "Hatch Materials (EEVEE)"
    bl_description = (
        "Insert the TAM Hatching node group between each material's surface shader and its "
        "Material Output, on the selected objects (objects without a material get one; meshes without a "
        "UV map get the lapped patches F12 makes on render)"
    )
    bl_options = {"REGISTER", "UNDO"}

    @classmethod
    def poll(cls, context: Any) -> bool:
        return bool(getattr(context, "selected_objects", None))

    def execute(self, context: Any) -> set[str]:
        objects = list(context.selected_objects)
        try:
            res = eevee_materials.hatch_objects(objects, context.scene)
        except ValueError as exc:
            _report(self, "ERROR", str(exc))
            return {"CANCELLED"}
        for note in res.skipped:
            _report(self, "WARNING", f"left alone: {note}")
        if not res.changed:
            why = f" ({res.skipped[0]})" if res.skipped else ""
            _report(self, "ERROR", "no material could be hatched" + why)
            return {"CANCELLED"}
        for note in res.notes:
            _report(self, "WARNING", note)
        note = eevee_materials.samples_note(context.scene)
        if note:
            _report(self, "WARNING", note)
        if res.patched:
            _report(
                self,
                "INFO",
                f"no UV map: wrote the lapped patches F12 draws to {', '.join(res.patched[:4])}"
                + (" ..." if len(res.patched) > 4 else "")
                + " (attributes TAM_lapped_0..2; Remove Hatching takes them away)",
            )
        _report(self, "INFO", _summary("hatched", res))
        return {"FINISHED"}


class TAM_OT_remove_hatching(bpy.types.Operator):
    bl_idname = "tam.remove_hatching"
    bl_label = "Remove Hatching"
    bl_description = (
        "Take the TAM Hatching group out of the selected objects' materials, restoring their links"
    )
    bl_options = {"REGISTER", "UNDO"}

    @classmethod
    def poll(cls, context: Any) -> bool:
        return bool(getattr(context, "selected_objects", None))

    def execute(self, context: Any) -> set[str]:
        res = eevee_materials.unhatch_objects(list(context.selected_objects))
        for note in res.skipped:
            _report(self, "WARNING", f"left alone: {note}")
        if not res.changed:
            _report(self, "WARNING", "no hatched material on the selected objects")
            return {"CANCELLED"}
        _report(self, "INFO", _summary("restored", res))
        return {"FINISHED"}


def group_status(ng: Any) -> str:
    """One line about a hatching group for the panel: its TAM, or that the TAM is gone."""
    src = ng.get(eevee_group.SOURCE_KEY)
    name = ng.get("tam_hatching_source_name", "")
    if src is None and ng.get(eevee_materials.HAD_SOURCE_KEY):
        return f"TAM {name!r} was deleted: the group keeps drawing its images"
    return f"TAM {getattr(src, 'name', name)!r}"


# --- keeping groups current ------------------------------------------------------------------------------

_busy: list[bool] = []


@persistent
def on_depsgraph_update(scene: Any, depsgraph: Any) -> None:
    """Rebuild a group whose TAM changed or whose scene changed its view transform; follow objects' TAMs;
    measure an edited mesh's UV density again; follow an object's tile offset; wake camera drivers that
    failed while there was no camera.
    """
    if _busy:
        return
    groups = [ng for ng in bpy.data.node_groups if eevee_group.is_hatching_group(ng) and ng.library is None]
    if not groups:
        return
    _busy.append(True)
    try:
        for update in depsgraph.updates:
            ob = update.id.original if isinstance(update.id, bpy.types.Object) else None
            # An edited mesh: its UV density again.
            edited = ob is not None and update.is_updated_geometry and ob.type == "MESH"
            if edited and ob.library is None and eevee_group.DENSITY_PROP in ob:
                eevee_materials.store_density(ob)
            # Its name, Break Repetition or Tile Seed changed: its tile offset again (written only if new).
            if ob is not None and ob.library is None and eevee_group.TILE_PROP in ob:
                eevee_materials.store_tile_offset(ob)
        for ng in groups:
            eevee_group.revive_drivers(ng, scene)
        eevee_materials.sync(scene, groups, view_curve.settings_key(scene))
    finally:
        _busy.clear()


CLASSES = (TAM_OT_hatch_materials, TAM_OT_remove_hatching)
HANDLERS = (("depsgraph_update_post", on_depsgraph_update),)
