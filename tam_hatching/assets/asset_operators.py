"""Operators on TAM data-blocks: assignment to objects, assets (linked or appended, marked, previews) and
the contact sheet.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import bpy
import numpy as np
from bpy.props import EnumProperty, StringProperty

from ..core import images as tam_images
from ..jobs import UserError, _assign_note, _report, _selected_targets
from . import datablocks as tam_assets
from .file_operators import _poll_has_tam, _tam_or_error


def _poll_targets(cls: Any, context: Any) -> bool:
    if not _selected_targets(context):
        cls.poll_message_set("Select the mesh objects to draw with the TAM")
        return False
    return True


class TAM_OT_assign(bpy.types.Operator):
    bl_idname = "tam.assign"
    bl_label = "Assign TAM to Selected"
    bl_description = "Draw the selected objects with the active TAM (or the one named)"
    bl_options = {"REGISTER", "UNDO"}

    tam_name: StringProperty(
        name="TAM",
        default="",  # type: ignore[valid-type]
        description="Name of the TAM to assign (default: the active one)",
    )

    @classmethod
    def poll(cls, context: Any) -> bool:
        return _poll_has_tam(cls, context) and _poll_targets(cls, context)

    def execute(self, context: Any) -> set[str]:
        try:
            ng = _tam_or_error(context, self.tam_name)
        except UserError as exc:
            _report(self, "ERROR", str(exc))
            return {"CANCELLED"}
        assigned = tam_assets.make_active(context, ng, _selected_targets(context))
        _report(self, "INFO", f"{ng.name!r}{_assign_note(assigned)}")
        return {"FINISHED"}


IMPORT_METHOD_ITEMS = [
    (
        "AUTO",
        "Follow Asset Browser",
        "As the Asset Browser or the asset library's preferences say (else "
        "append, reusing an identical TAM already in this file)",
    ),
    ("LINK", "Link", "Link the TAM: it stays in its library file"),
    ("APPEND", "Append", "Copy the TAM into this file"),
    ("APPEND_REUSE", "Append (Reuse)", "Copy the TAM into this file unless an identical one is already here"),
]


class TAM_OT_assign_asset(bpy.types.Operator):
    bl_idname = "tam.assign_asset"
    bl_label = "Assign TAM Asset to Selected"
    bl_description = (
        "Assign the TAM asset active in the Asset Browser (or the one named from a library "
        "file) to the selected objects, linking or appending it as needed"
    )
    bl_options = {"REGISTER", "UNDO"}

    filepath: StringProperty(
        name="Library File",
        subtype="FILE_PATH",
        default="",  # type: ignore
        description="The .blend holding the asset (default: the Asset Browser's active asset)",
    )
    asset_name: StringProperty(
        name="Asset",
        default="",  # type: ignore[valid-type]
        description="Name of the TAM node group in the library file",
    )
    import_method: EnumProperty(
        name="Import",
        items=IMPORT_METHOD_ITEMS,
        default="AUTO",  # type: ignore
        description="Link or append the asset",
    )

    @classmethod
    def poll(cls, context: Any) -> bool:
        asset = getattr(context, "asset", None)
        if asset is not None and asset.id_type != "NODETREE":
            cls.poll_message_set("The active asset is not a TAM (TAMs are node group assets)")
            return False
        return _poll_targets(cls, context)

    def _method(self, context: Any, library_path: str) -> str:
        if self.import_method != "AUTO":
            return self.import_method
        params = getattr(getattr(context, "space_data", None), "params", None)
        method = getattr(params, "import_method", "FOLLOW_PREFS")
        if method == "FOLLOW_PREFS":
            method = "APPEND_REUSE"
            for lib in context.preferences.filepaths.asset_libraries:
                root = bpy.path.abspath(lib.path)
                if root and Path(library_path).resolve().is_relative_to(Path(root).resolve()):
                    method = getattr(lib, "import_method", method)
        # 5.0+ also has PACK (link, packed into this file; the default for new libraries): like
        # APPEND_REUSE, the file then holds the TAM itself.
        return method if method in {"LINK", "APPEND", "APPEND_REUSE"} else "APPEND_REUSE"

    def execute(self, context: Any) -> set[str]:
        try:
            ng, how = self._resolve(context)
        except (UserError, OSError, ValueError) as exc:
            _report(self, "ERROR", str(exc))
            return {"CANCELLED"}
        assigned = tam_assets.make_active(context, ng, _selected_targets(context))
        _report(self, "INFO", f"{how} {ng.name_full!r}{_assign_note(assigned)}")
        return {"FINISHED"}

    def _resolve(self, context: Any) -> tuple[Any, str]:
        path, name = bpy.path.abspath(self.filepath), self.asset_name
        if not path:
            asset = getattr(context, "asset", None)
            if asset is None:
                raise UserError("No asset: pick a TAM in the Asset Browser, or give a library file and name")
            if asset.local_id is not None:
                if not tam_assets.is_tam(asset.local_id):
                    raise UserError(f"{asset.name!r} is a node group but not a TAM")
                return asset.local_id, "Assigned"
            path, name = asset.full_library_path, asset.name
        if not Path(path).is_file():
            raise UserError(f"Library file {path!r} not found")
        method = self._method(context, path)
        with bpy.data.libraries.load(path, link=method == "LINK") as (src, _dst):
            available = list(src.node_groups)
        if name not in available:
            raise UserError(f"{Path(path).name} has no node group {name!r}")
        for ng in tam_assets.all_tams():  # already here: linked from that file, or appended and identical
            if (
                ng.name == name
                and ng.library is not None
                and method == "LINK"
                and Path(bpy.path.abspath(ng.library.filepath)).resolve() == Path(path).resolve()
            ):
                return ng, "Assigned linked"
        with bpy.data.libraries.load(path, link=method == "LINK") as (_src, dst):
            dst.node_groups = [name]
        ng = dst.node_groups[0]
        if ng is None or not tam_assets.is_tam(ng):
            if ng is not None and ng.users == 0 and ng.library is None:
                bpy.data.node_groups.remove(ng)
            raise UserError(f"{name!r} in {Path(path).name} is a node group but not a TAM")
        if method == "APPEND_REUSE":
            digest = ng.get(tam_assets.HASH_KEY)
            for other in tam_assets.all_tams():
                if other != ng and other.library is None and other.get(tam_assets.HASH_KEY) == digest:
                    bpy.data.node_groups.remove(ng)
                    return other, "Reused"
        if ng.library is None:
            ng.use_fake_user = True
        return ng, "Linked" if method == "LINK" else "Appended"


class _OnNamedTam:
    """Operators on one TAM: the one named, else the active one."""

    tam_name: StringProperty(
        name="TAM",
        default="",  # type: ignore[valid-type]
        description="Name of the TAM (default: the active one)",
    )

    @classmethod
    def poll(cls, context: Any) -> bool:
        return _poll_has_tam(cls, context)


class TAM_OT_mark_asset(_OnNamedTam, bpy.types.Operator):
    bl_idname = "tam.mark_asset"
    bl_label = "Mark TAM as Asset"
    bl_description = (
        "Mark the active TAM as an asset, with a tone ramp preview, a description and tags, "
        "so it shows in the Asset Browser once this file is saved in an asset library"
    )
    bl_options = {"REGISTER", "UNDO"}

    def execute(self, context: Any) -> set[str]:
        try:
            ng = _tam_or_error(context, self.tam_name)
            if ng.library is not None:
                raise UserError(f"{ng.name_full!r} is linked: mark it in its own file")
            tam_assets.mark_asset(ng)
        except (UserError, ValueError) as exc:
            _report(self, "ERROR", str(exc))
            return {"CANCELLED"}
        _report(self, "INFO", f"Marked {ng.name!r} as an asset")
        return {"FINISHED"}


class TAM_OT_update_preview(_OnNamedTam, bpy.types.Operator):
    bl_idname = "tam.update_preview"
    bl_label = "Update Preview"
    bl_description = "Render the active TAM's tone ramp into its preview (the Asset Browser thumbnail)"
    bl_options = {"REGISTER", "UNDO"}

    def execute(self, context: Any) -> set[str]:
        try:
            ng = _tam_or_error(context, self.tam_name)
            if ng.library is not None:
                raise UserError(f"{ng.name_full!r} is linked: update it in its own file")
            tam_assets.set_preview(ng, tam_assets.tam_from_block(ng))
        except (UserError, ValueError) as exc:
            _report(self, "ERROR", str(exc))
            return {"CANCELLED"}
        _report(self, "INFO", f"Updated the preview of {ng.name!r}")
        return {"FINISHED"}


class TAM_OT_show_sheet(_OnNamedTam, bpy.types.Operator):
    bl_idname = "tam.show_sheet"
    bl_label = "Show Sheet"
    bl_description = (
        "Put the active TAM's contact sheet (tones across, levels down) into an image, shown "
        "in an Image Editor if one is open"
    )
    bl_options = {"REGISTER", "UNDO"}

    def execute(self, context: Any) -> set[str]:
        try:
            ng = _tam_or_error(context, self.tam_name)
            tam = tam_assets.tam_from_block(ng)
        except (UserError, ValueError) as exc:
            _report(self, "ERROR", str(exc))
            return {"CANCELLED"}
        sheet = tam_images.contact_sheet(tam)
        h, w = sheet.shape[:2]
        name = f"TAM Sheet: {ng.name}"
        image = bpy.data.images.get(name)
        if image is None or tuple(image.size) != (w, h):
            if image is not None:
                bpy.data.images.remove(image)
            image = bpy.data.images.new(name, w, h, alpha=False)
        rgb = sheet[::-1].astype(np.float32) / 255.0  # Blender's rows run bottom to top
        rgba = np.concatenate([rgb, np.ones((h, w, 1), np.float32)], axis=2)
        image.pixels.foreach_set(rgba.ravel())
        image.update()
        for area in getattr(context.screen, "areas", []):
            if area.type == "IMAGE_EDITOR":
                area.spaces.active.image = image
                break
        _report(self, "INFO", f"Sheet of {ng.name!r} in image {name!r}")
        return {"FINISHED"}
