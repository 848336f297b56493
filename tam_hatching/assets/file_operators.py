"""Operators on TAM files: export and import of .tam files and PNG stacks.

Scripting contract: ``bpy.ops.tam.export(filepath=...)``, ``bpy.ops.tam.import_tam(filepath=...)``.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import bpy
from bpy.props import BoolProperty, CollectionProperty, StringProperty
from bpy_extras.io_utils import ExportHelper, ImportHelper

from ..core import images as tam_images
from ..jobs import UserError, _assign_note, _report, _selected_targets
from . import datablocks as tam_assets


def _tam_or_error(context: Any, name: str) -> Any:
    ng = tam_assets.find_tam(name) if name else tam_assets.active_tam(context)
    if ng is None:
        raise UserError(
            f"No TAM named {name!r} in this file"
            if name
            else "No active TAM: select an object that has one, or bake, generate or import one"
        )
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
    tam_name: StringProperty(
        name="TAM",
        default="",  # type: ignore[valid-type]
        description="Name of the TAM to export (default: the active one)",
    )

    @classmethod
    def poll(cls, context: Any) -> bool:
        return _poll_has_tam(cls, context)

    def invoke(self, context: Any, event: Any) -> set[str]:
        ng = tam_assets.find_tam(self.tam_name) if self.tam_name else tam_assets.active_tam(context)
        if ng is not None and not self.filepath:  # type: ignore[has-type]  # ExportHelper's property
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
    bl_description = (
        "Write every level and tone of the active TAM as PNG (L<size>_T<tone>.png), with "
        "tam.json and a contact sheet, into a folder"
    )
    bl_options = {"REGISTER", "UNDO"}

    directory: StringProperty(
        name="Folder",
        subtype="DIR_PATH",  # type: ignore[valid-type]
        description="Folder to write the PNG files into",
    )
    tam_name: StringProperty(
        name="TAM",
        default="",  # type: ignore[valid-type]
        description="Name of the TAM to export (default: the active one)",
    )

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
        _report(
            self, "INFO", f"Wrote {len(written)} PNG files, tam.json and sheet.png of {ng.name!r} to {folder}"
        )
        return {"FINISHED"}


class TAM_OT_import_tam(bpy.types.Operator, ImportHelper):
    bl_idname = "tam.import_tam"
    bl_label = "Import TAM"
    bl_description = "Read .tam files into this .blend as TAM data-blocks (assets-to-be)"
    bl_options = {"REGISTER", "UNDO"}

    filename_ext = ".tam"
    filter_glob: StringProperty(default="*.tam", options={"HIDDEN"})  # type: ignore[valid-type]
    files: CollectionProperty(
        type=bpy.types.OperatorFileListElement,  # type: ignore[valid-type]
        options={"HIDDEN", "SKIP_SAVE"},
    )
    directory: StringProperty(subtype="DIR_PATH", options={"HIDDEN", "SKIP_SAVE"})  # type: ignore
    assign: BoolProperty(
        name="Assign to Selected",
        default=True,  # type: ignore[valid-type]
        description="Assign the imported TAM to the selected mesh objects",
    )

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

    directory: StringProperty(
        name="Folder",
        subtype="DIR_PATH",  # type: ignore[valid-type]
        description="Folder holding tam.json and the PNG files",
    )
    assign: BoolProperty(
        name="Assign to Selected",
        default=True,  # type: ignore[valid-type]
        description="Assign the imported TAM to the selected mesh objects",
    )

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
