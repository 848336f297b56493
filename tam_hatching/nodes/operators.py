"""Operators of the TAM library: generation and built-ins, import/export, assets and assignment.

Scripting contract: ``bpy.ops.tam.export(filepath=...)``, ``bpy.ops.tam.import_tam(filepath=...)``; the
canvas's operators are in authoring/operators.py, the background-job plumbing in jobs.py.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from pathlib import Path
from typing import Any

import bpy
import numpy as np
from bpy.props import (
    BoolProperty,
    CollectionProperty,
    EnumProperty,
    FloatProperty,
    IntProperty,
    StringProperty,
)
from bpy_extras.io_utils import ExportHelper, ImportHelper

from ..core import images as tam_images
from ..core import tamfile
from ..core.builtins import BUILTINS, builtin_path, builtin_sizes, builtin_tam
from ..core.generate import DEFAULT_CANDIDATES, generate
from ..core.palette import parse_palette
from ..core.raster import stroke_image
from ..core.styles import PRESETS, SHADOW_FROM, STYLES, format_pressure, parse_pressure, style_params
from ..core.tam import MAX_TONES
from ..jobs import (
    UserError,
    _assign_note,
    _defaults,
    _JobOperator,
    _report,
    _selected_targets,
    levels_property,
    resolution_property,
    tones_property,
)
from . import assets as tam_assets

_HATCH = PRESETS["hatch"]

# The custom-stroke fields of the generate operator, which the sidebar mirrors as gen_<name>: one
# definition of each, starting from the default style's own values.
_STROKE_FIELDS: dict[str, Callable[[], Any]] = {
    "length_min": lambda: FloatProperty(
        name="Length Min", default=_HATCH.length[0], min=0.0, max=4.0, description="Shortest stroke, in tiles"
    ),
    "length_max": lambda: FloatProperty(
        name="Length Max", default=_HATCH.length[1], min=0.0, max=4.0, description="Longest stroke, in tiles"
    ),
    "width": lambda: FloatProperty(
        name="Width",
        default=_HATCH.width,
        min=0.1,
        max=32.0,
        description="Stroke width in texels (the same at every level)",
    ),
    "angle": lambda: FloatProperty(
        name="Angle",
        default=math.radians(_HATCH.angle),
        subtype="ANGLE",
        description="Stroke direction, from the tile's u axis",
    ),
    "angle_jitter": lambda: FloatProperty(
        name="Angle Jitter",
        default=math.radians(_HATCH.angle_jitter),
        min=0.0,
        subtype="ANGLE",
        description="Standard deviation of the direction",
    ),
    "taper": lambda: FloatProperty(
        name="Taper",
        default=_HATCH.taper,
        min=0.0,
        max=1.0,
        description="End width as a fraction of the full width",
    ),
    "taper_length": lambda: FloatProperty(
        name="Taper Length",
        default=_HATCH.taper_length,
        min=0.0,
        max=0.5,
        description="Fraction of the stroke over which each end thins",
    ),
    "pressure": lambda: StringProperty(
        name="Pressure",
        default=format_pressure(_HATCH.pressure),
        description="Width factors along the stroke, start to end, comma-separated (e.g. 0.8, 1, 0.6)",
    ),
    "curvature": lambda: FloatProperty(
        name="Curvature",
        default=_HATCH.curvature,
        min=0.0,
        max=0.5,
        description="Sideways bend at the middle of a stroke, as a fraction of its length",
    ),
    "wobble": lambda: FloatProperty(
        name="Wobble",
        default=_HATCH.wobble,
        min=0.0,
        max=0.5,
        description="Sideways tremor along a stroke, as a fraction of its length",
    ),
    "shadow_width": lambda: FloatProperty(
        name="Shadow Width",
        default=_HATCH.shadow_width,
        min=0.25,
        max=8.0,
        description="Width factor of the strokes at black: a pen pressed harder in the deep shadows "
        f"(strokes widen from tone {SHADOW_FROM:g}); 1 keeps one width",
    ),
    "stroke_image": lambda: StringProperty(
        name="Stroke Image",
        default="",
        subtype="FILE_PATH",
        description="A grey image of one pen or pencil mark, stretched along every stroke (empty: solid)",
    ),
}
STROKE_FIELDS = tuple(_STROKE_FIELDS)


def stroke_field(name: str) -> Any:
    """The property of one custom-stroke field (a new one each call: each class needs its own)."""
    return _STROKE_FIELDS[name]()


# --- generation and built-ins -------------------------------------------------------------------------


class TAM_OT_generate(_JobOperator, bpy.types.Operator):
    bl_idname = "tam.generate"
    bl_label = "Generate TAM"
    bl_description = (
        "Generate a tonal art map in a stroke style (Praun et al. 2001 with Webb et al.'s "
        "dense tone axis); takes seconds to a minute, Esc cancels"
    )
    bl_options = {"REGISTER", "UNDO"}

    style: EnumProperty(
        name="Style",
        items=[(s, s.title(), f"The {s} stroke style") for s in STYLES],  # type: ignore
        description="Stroke style",
    )
    tones: tones_property("Number of tones (default: preferences)")  # type: ignore[valid-type]
    resolution: resolution_property("Finest level size, a power of two (default: preferences)")  # type: ignore[valid-type]
    levels: levels_property("Resolution levels, each half the size of the one before")  # type: ignore[valid-type]
    seed: IntProperty(name="Seed", default=1, min=0, description="Random seed")  # type: ignore[valid-type]
    candidates: IntProperty(
        name="Candidates",
        default=DEFAULT_CANDIDATES,
        min=1,
        max=1000,  # type: ignore
        options={"SKIP_SAVE"},
        description="Random strokes tried for each stroke added (default: preferences)",
    )
    palette: StringProperty(
        name="Palette",
        default="",  # type: ignore[valid-type]
        description="Colour TAM: comma-separated #rrggbb colours from light to dark tones (empty: grey)",
    )
    custom_strokes: BoolProperty(
        name="Custom Strokes",
        default=False,  # type: ignore[valid-type]
        description="Override the style's stroke length, width, direction and shape",
    )
    length_min: stroke_field("length_min")  # type: ignore[valid-type]
    length_max: stroke_field("length_max")  # type: ignore[valid-type]
    width: stroke_field("width")  # type: ignore[valid-type]
    angle: stroke_field("angle")  # type: ignore[valid-type]
    angle_jitter: stroke_field("angle_jitter")  # type: ignore[valid-type]
    taper: stroke_field("taper")  # type: ignore[valid-type]
    taper_length: stroke_field("taper_length")  # type: ignore[valid-type]
    pressure: stroke_field("pressure")  # type: ignore[valid-type]
    curvature: stroke_field("curvature")  # type: ignore[valid-type]
    wobble: stroke_field("wobble")  # type: ignore[valid-type]
    shadow_width: stroke_field("shadow_width")  # type: ignore[valid-type]
    stroke_image: stroke_field("stroke_image")  # type: ignore[valid-type]
    tam_name: StringProperty(
        name="Name",
        default="",  # type: ignore[valid-type]
        description="Name of the new TAM (default: the style)",
    )
    assign: BoolProperty(
        name="Assign to Selected",
        default=True,  # type: ignore[valid-type]
        description="Assign the new TAM to the selected mesh objects",
    )

    @classmethod
    def poll(cls, context: Any) -> bool:
        return context.scene is not None and cls._poll_idle()

    def prepare(self, context: Any) -> tuple[str, Callable]:
        tones, resolution, candidates = _defaults(context)
        for name, value in (
            ("tones", min(tones, MAX_TONES)),
            ("resolution", min(resolution, 1024)),
            ("candidates", candidates),
        ):
            if not self.properties.is_property_set(name):
                setattr(self, name, value)
        sizes = builtin_sizes(self.resolution, self.levels)
        overrides: dict[str, Any] = {}
        if self.custom_strokes:
            if self.length_max < self.length_min:
                raise UserError("Length Max must not be less than Length Min")
            overrides = {
                "length": (self.length_min, self.length_max),
                "width": self.width,
                "angle": math.degrees(self.angle),
                "angle_jitter": math.degrees(self.angle_jitter),
                "taper": self.taper,
                "taper_length": self.taper_length,
                "pressure": parse_pressure(self.pressure),
                "curvature": self.curvature,
                "wobble": self.wobble,
                "shadow_width": self.shadow_width,
                "image": bpy.path.abspath(self.stroke_image) if self.stroke_image else "",
            }
        palette = [c.strip() for c in self.palette.split(",") if c.strip()] or None
        args = dict(
            style=self.style,
            tones=self.tones,
            sizes=sizes,
            seed=self.seed,
            candidates=self.candidates,
            palette=palette,
            **overrides,
        )
        # Bad parameters fail here, on the main thread, with the core's message.
        params = style_params(self.style, **overrides)
        if params.image:
            stroke_image(params.image)
        parse_palette(palette)
        self._targets = [o.name for o in _selected_targets(context)] if self.assign else []

        name = self.tam_name or f"TAM {self.style.title()}"

        def work(progress: Callable[[float], bool]) -> Any:
            tam = generate(progress=progress, **args)
            tam.name = name
            return tam, tamfile.to_bytes(tam)  # encoded here, off the main thread

        return f"Generating a {self.style} TAM", work

    def finish(self, context: Any, result: Any) -> set[str]:
        tam, data = result
        ng = tam_assets.new_tam(tam, tam.name, data)
        objects = [o for o in (bpy.data.objects.get(n) for n in self._targets) if o is not None]
        assigned = tam_assets.make_active(context, ng, objects)
        _report(
            self,
            "INFO",
            f"Generated {ng.name!r}: {len(tam.tones)} tones x "
            f"{'/'.join(map(str, tam.sizes))} px, {tam.stroke_count:,} strokes, "
            f"{tam.reached.mean():.0%} of images on tone{_assign_note(assigned)}",
        )
        return {"FINISHED"}


BUILTIN_ITEMS = [(key, b.label, b.description) for key, b in BUILTINS.items()]


class TAM_OT_add_builtin(_JobOperator, bpy.types.Operator):
    bl_idname = "tam.add_builtin"
    bl_label = "Add Built-in TAM"
    bl_description = (
        "Add one of the bundled TAMs (hatch, crosshatch, stipple, arcs, chalk, colour "
        "stipple). The first use generates it (seconds to a minute) and caches it in your user "
        "folder"
    )
    bl_options = {"REGISTER", "UNDO"}

    builtin: EnumProperty(name="TAM", items=BUILTIN_ITEMS, description="Which built-in TAM")  # type: ignore
    tones: tones_property("Number of tones (default: preferences)")  # type: ignore[valid-type]
    resolution: resolution_property("Finest level size (default: preferences)")  # type: ignore[valid-type]
    levels: levels_property("Resolution levels")  # type: ignore[valid-type]
    assign: BoolProperty(
        name="Assign to Selected",
        default=True,  # type: ignore[valid-type]
        description="Assign the TAM to the selected mesh objects",
    )

    @classmethod
    def poll(cls, context: Any) -> bool:
        return context.scene is not None and cls._poll_idle()

    def prepare(self, context: Any) -> tuple[str, Callable]:
        tones, resolution, _candidates = _defaults(context)
        if not self.properties.is_property_set("tones"):
            self.tones = min(tones, MAX_TONES)
        if not self.properties.is_property_set("resolution"):
            self.resolution = min(resolution, 1024)
        sizes = builtin_sizes(self.resolution, self.levels)
        name, tones = self.builtin, self.tones
        self._targets = [o.name for o in _selected_targets(context)] if self.assign else []
        folder = tam_assets.cache_dir()  # asked here, on the main thread: it calls into bpy
        self._cached = builtin_path(name, tones, sizes, folder=folder).is_file()

        def work(progress: Callable[[float], bool]) -> Any:
            tam = builtin_tam(name, tones, sizes, progress=progress, folder=folder)
            return tam, tamfile.to_bytes(tam)

        return f"Generating the built-in {BUILTINS[name].label} TAM", work

    def invoke(self, context: Any, event: Any) -> set[str]:
        self.prepare(context)
        if self._cached:  # instant: no need for a modal job
            return self.execute(context)
        return super().invoke(context, event)

    def finish(self, context: Any, result: Any) -> set[str]:
        tam, data = result
        label = BUILTINS[self.builtin].label
        name = f"TAM {label}"
        existing = tam_assets.find_tam(name)
        if existing is not None and tam_assets.tam_bytes(existing) == data:
            ng = existing  # the same built-in is already in this file: reuse it
        else:
            ng = tam_assets.write_tam(bpy.data.node_groups.new(name, tam_assets.NODE_TREE_TYPE), tam, data)
        objects = [o for o in (bpy.data.objects.get(n) for n in self._targets) if o is not None]
        assigned = tam_assets.make_active(context, ng, objects)
        where = "from the cache" if self._cached else f"generated and cached in {tam_assets.cache_dir()}"
        _report(self, "INFO", f"Added {ng.name!r} ({where}){_assign_note(assigned)}")
        return {"FINISHED"}


# --- files ---------------------------------------------------------------------------------------------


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


# --- assignment and assets -----------------------------------------------------------------------------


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


CLASSES = (
    TAM_OT_generate,
    TAM_OT_add_builtin,
    TAM_OT_export,
    TAM_OT_export_png,
    TAM_OT_import_tam,
    TAM_OT_import_png,
    TAM_OT_assign,
    TAM_OT_assign_asset,
    TAM_OT_mark_asset,
    TAM_OT_update_preview,
    TAM_OT_show_sheet,
)
