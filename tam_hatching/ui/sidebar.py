"""The TAM sidebar (3D View > Sidebar > TAM: canvas, TAM library, generation), its menus, and .tam drops.

Panels draw the settings properties.py defines (``obj.tam_hatching``, ``scene.tam_hatching``) and never
define their own; a setting the renderer has not added (yet) is simply not drawn. The only properties
defined here are the sidebar's inputs for bakes and generation (``wm.tam_hatching``: window-manager
properties are not saved, which suits what is only the next button press's settings). The Properties
editor's panels: render_panels.py.
"""

from __future__ import annotations

from typing import Any

import bpy
import bpy.utils.previews
import numpy as np
from bpy.props import BoolProperty, EnumProperty, IntProperty, StringProperty

from .. import jobs
from ..assets import datablocks as tam_assets
from ..assets import operators
from ..authoring import canvas as gpen
from ..authoring import operators as authoring_operators
from ..core.images import contact_sheet
from ..core.replay import BAKE_SIZES
from ..core.styles import STYLES
from ..core.tam import MAX_SIZE, MAX_TONES, MIN_SIZE
from ..core.tones import tone_table
from ..preferences import DEFAULT_BAKE_RESOLUTION, DEFAULT_LEVELS, DEFAULT_TAM_RESOLUTION, get_preferences
from ..render.shaders import MAX_LEVELS
from .common import draw_cost

CATEGORY = "TAM"


# --- window-manager settings (sidebar inputs) -----------------------------------------------------------


class TAM_WindowSettings(bpy.types.PropertyGroup):
    bake_custom: BoolProperty(
        name="Custom Size",
        default=False,  # type: ignore[valid-type]
        description="Bake with the tones and resolution below instead of the add-on preferences'",
    )
    bake_tones: IntProperty(
        name="Tones",
        default=64,
        min=1,
        max=MAX_TONES,  # type: ignore[valid-type]
        description="Number of target tones",
    )
    bake_resolution: IntProperty(
        name="Resolution",
        default=DEFAULT_BAKE_RESOLUTION,
        min=MIN_SIZE,
        max=MAX_SIZE,  # type: ignore
        subtype="PIXEL",
        description="Finest level size (a power of two)",
    )
    bake_levels: IntProperty(
        name="Levels",
        default=len(BAKE_SIZES),
        min=1,
        max=MAX_LEVELS,  # type: ignore[valid-type]
        description="Resolution levels, each half the size of the one before",
    )
    bake_unreached: EnumProperty(
        name="Unreached Tones",
        items=authoring_operators.UNREACHED_ITEMS,  # type: ignore
        default="STOP",
        description="What to do when the drawing does not reach the darkest tone",
    )
    bake_compositing: EnumProperty(
        name="Compositing",
        items=authoring_operators.COMPOSITING_ITEMS,  # type: ignore
        default="ink",
        description="How overlapping strokes combine",
    )
    bake_skip_invalid: BoolProperty(
        name="Skip Broken Strokes",
        default=False,  # type: ignore
        description="Leave out strokes with NaN coordinates or absurd positions",
    )
    gen_style: EnumProperty(
        name="Style",
        items=[(s, s.title(), f"The {s} stroke style") for s in STYLES],  # type: ignore
        description="Stroke style of the TAM to generate",
    )
    gen_custom: BoolProperty(
        name="Custom Size",
        default=False,  # type: ignore[valid-type]
        description="Generate with the tones and resolution below instead of the preferences'",
    )
    gen_tones: IntProperty(
        name="Tones",
        default=64,
        min=1,
        max=MAX_TONES,  # type: ignore[valid-type]
        description="Number of tones",
    )
    gen_resolution: IntProperty(
        name="Resolution",
        default=DEFAULT_TAM_RESOLUTION,
        min=MIN_SIZE,
        max=MAX_SIZE,  # type: ignore
        subtype="PIXEL",
        description="Finest level size (a power of two)",
    )
    gen_levels: IntProperty(
        name="Levels",
        default=DEFAULT_LEVELS,
        min=1,
        max=MAX_LEVELS,  # type: ignore[valid-type]
        description="Resolution levels",
    )
    gen_seed: IntProperty(name="Seed", default=1, min=0, description="Random seed")  # type: ignore
    gen_palette: StringProperty(
        name="Palette",
        default="",  # type: ignore[valid-type]
        description="Colour TAM: #rrggbb colours from light to dark, comma-separated",
    )
    gen_custom_strokes: BoolProperty(
        name="Custom Strokes",
        default=False,  # type: ignore[valid-type]
        description="Override the style's stroke length, width and direction",
    )
    gen_length_min: operators.stroke_field("length_min")  # type: ignore[valid-type]
    gen_length_max: operators.stroke_field("length_max")  # type: ignore[valid-type]
    gen_width: operators.stroke_field("width")  # type: ignore[valid-type]
    gen_angle: operators.stroke_field("angle")  # type: ignore[valid-type]
    gen_angle_jitter: operators.stroke_field("angle_jitter")  # type: ignore[valid-type]
    gen_taper: operators.stroke_field("taper")  # type: ignore[valid-type]
    gen_taper_length: operators.stroke_field("taper_length")  # type: ignore[valid-type]
    gen_pressure: operators.stroke_field("pressure")  # type: ignore[valid-type]
    gen_curvature: operators.stroke_field("curvature")  # type: ignore[valid-type]
    gen_wobble: operators.stroke_field("wobble")  # type: ignore[valid-type]
    gen_shadow_width: operators.stroke_field("shadow_width")  # type: ignore[valid-type]
    gen_stroke_image: operators.stroke_field("stroke_image")  # type: ignore[valid-type]
    builtin: EnumProperty(
        name="Built-in",
        items=operators.BUILTIN_ITEMS,  # type: ignore[valid-type]
        description="Built-in TAM to add",
    )
    show_all_tones: BoolProperty(
        name="All Tones",
        default=False,  # type: ignore[valid-type]
        description="List every tone, not only every few",
    )


def _wm_settings(context: Any) -> Any:
    return getattr(context.window_manager, "tam_hatching", None)


# --- shared drawing ---------------------------------------------------------------------------------------


def _draw_job(layout: Any) -> bool:
    job = jobs.current_job()
    if job is None:
        return False
    row = layout.row(align=True)
    if hasattr(row, "progress"):
        row.progress(factor=job.progress, type="BAR", text=f"{job.label}: {job.progress:.0%}")
    else:
        row.label(text=f"{job.label}: {job.progress:.0%}")
    row.operator("tam.cancel_job", text="", icon="CANCEL")
    return True


def _draw_tam_info(layout: Any, ng: Any) -> None:
    meta = tam_assets.info(ng)
    col = layout.column(align=True)
    if not meta:
        col.label(text="No summary stored", icon="INFO")
        return
    sizes = "/".join(str(s) for s in meta.get("sizes", []))
    col.label(text=f"{meta.get('style', '?')}, {'colour' if meta.get('color') else 'grey'}", icon="TEXTURE")
    col.label(text=f"{meta.get('tones', '?')} tones x {sizes} px")
    col.label(text=f"{meta.get('strokes', 0):,} strokes, darkest {meta.get('darkest', 0.0):.3f}")
    reached = float(meta.get("reached", 0.0))
    col.label(text=f"{reached:.0%} of images on tone", icon="CHECKMARK" if reached > 0.99 else "ERROR")
    if meta.get("sizes") and meta.get("tones"):
        draw_cost(col, meta["sizes"], int(meta["tones"]), bool(meta.get("color")), meta.get("file_bytes", 0))
    if ng.library is not None:
        col.label(text=f"Linked from {ng.library.name}", icon="LINKED")
    if ng.asset_data is not None:
        col.label(text="Asset", icon="ASSET_MANAGER")


def _draw_preview(layout: Any, ng: Any, scale: float = 6.0) -> None:
    preview = ng.preview
    if preview is not None and preview.icon_id:
        layout.template_icon(icon_value=preview.icon_id, scale=scale)


# --- 3D View sidebar ------------------------------------------------------------------------------------


class _SidebarPanel:
    bl_space_type = "VIEW_3D"
    bl_region_type = "UI"
    bl_category = CATEGORY


class TAM_PT_canvas(_SidebarPanel, bpy.types.Panel):
    bl_label = "Drawing Canvas"

    def draw(self, context: Any) -> None:
        layout = self.layout
        obj = context.active_object
        layout.operator("tam.new_canvas", icon="GREASEPENCIL")
        if not gpen.is_grease_pencil(obj):
            layout.label(text="Draw on a canvas, then bake it", icon="INFO")
            return
        box = layout.box()
        state = gpen.readout(obj)
        if state is None:
            gpen.request_readout(obj)
            box.label(text="Measuring tone ...", icon="TIME")
        else:
            n = _readout_tones(context)
            reached = sum(1 for j in range(1, n + 1) if state.darkness >= j / (n + 1) - 0.01)
            row = box.row()
            row.label(text=f"Tone reached: {state.darkness:.3f}", icon="SHADING_SOLID")
            row.operator("tam.measure_canvas", text="", icon="FILE_REFRESH")
            box.label(text=f"{reached} of {n} tones at {state.resolution} px")
            if not state.done:
                box.label(text=f"measuring {state.measured:,} / {state.total:,} strokes ...")
            else:
                box.label(text=f"{state.total:,} strokes with ink of {state.strokes:,}")
        s = _wm_settings(context)
        if s is None:
            return
        col = layout.column()
        col.use_property_split = True
        col.use_property_decorate = False
        col.prop(s, "bake_unreached", text="Unreached")
        col.prop(s, "bake_compositing")
        col.prop(s, "bake_skip_invalid")
        col.prop(s, "bake_custom")
        if s.bake_custom:
            sub = col.column(align=True)
            sub.prop(s, "bake_tones")
            sub.prop(s, "bake_resolution")
            sub.prop(s, "bake_levels")
        if not _draw_job(layout):
            op = layout.operator("tam.bake_grease_pencil", icon="RENDER_STILL")
            op.unreached, op.compositing, op.skip_invalid = (
                s.bake_unreached,
                s.bake_compositing,
                s.bake_skip_invalid,
            )
            if s.bake_custom:
                op.tones, op.resolution, op.levels = s.bake_tones, s.bake_resolution, s.bake_levels
        ng = obj.tam_hatching.tam if hasattr(obj, "tam_hatching") else None
        if tam_assets.is_tam(ng):
            layout.label(text=f"Last bake: {ng.name}", icon="TEXTURE")


def _readout_tones(context: Any) -> int:
    prefs = get_preferences(context)
    return int(prefs.tone_count) if prefs is not None else 64


class TAM_PT_tam(_SidebarPanel, bpy.types.Panel):
    bl_label = "Tonal Art Map"

    def draw(self, context: Any) -> None:
        layout = self.layout
        obj = context.active_object
        if obj is not None and hasattr(obj, "tam_hatching"):
            layout.template_ID(obj.tam_hatching, "tam", open="tam.import_tam")
            if obj.type == "MESH":
                layout.operator("tam.unwrap_for_hatching", icon="UV")
        ng = tam_assets.active_tam(context)
        if ng is None:
            layout.label(text="No active TAM", icon="INFO")
        else:
            if obj is None or getattr(getattr(obj, "tam_hatching", None), "tam", None) != ng:
                layout.label(text=f"Scene's active TAM: {ng.name}", icon="TEXTURE")
            _draw_preview(layout, ng)
            _draw_tam_info(layout, ng)
            row = layout.row(align=True)
            row.operator("tam.assign", icon="CHECKMARK").tam_name = ng.name_full
            row = layout.row(align=True)
            row.operator("tam.mark_asset", text="Mark Asset", icon="ASSET_MANAGER").tam_name = ng.name_full
            row.operator("tam.update_preview", text="", icon="FILE_REFRESH").tam_name = ng.name_full
            row = layout.row(align=True)
            row.operator("tam.export", text="Export .tam", icon="EXPORT").tam_name = ng.name_full
            row.operator("tam.export_png", text="PNG", icon="IMAGE_DATA").tam_name = ng.name_full
        row = layout.row(align=True)
        row.operator("tam.import_tam", text="Import .tam", icon="IMPORT")
        row.operator("tam.import_png", text="PNG", icon="IMAGE_DATA")


class TAM_PT_tone_table(_SidebarPanel, bpy.types.Panel):
    bl_label = "Tone Table"
    bl_parent_id = "TAM_PT_tam"
    bl_options = {"DEFAULT_CLOSED"}

    @classmethod
    def poll(cls, context: Any) -> bool:
        return tam_assets.active_tam(context) is not None

    def draw(self, context: Any) -> None:
        layout = self.layout
        ng = tam_assets.active_tam(context)
        try:
            tam = tam_assets.tam_from_block(ng)
        except ValueError as exc:
            layout.label(text=str(exc), icon="ERROR")
            return
        s = _wm_settings(context)
        if s is not None:
            layout.prop(s, "show_all_tones")
        rows = tone_table(tam)
        step = 1 if (s is not None and s.show_all_tones) or len(rows) <= 12 else max(len(rows) // 8, 1)
        shown = rows[::step] if rows[-1] in rows[::step] else [*rows[::step], rows[-1]]
        grid = layout.grid_flow(row_major=True, columns=2 + len(tam.sizes), even_columns=True, align=True)
        for head in ("Tone", "Target", *[f"{sz}" for sz in tam.sizes]):
            grid.label(text=head)
        for j, target, achieved, ok in shown:
            grid.label(text=str(j))
            grid.label(text=f"{target:.3f}")
            for a, good in zip(achieved, ok, strict=True):
                grid.label(text=f"{a:.3f}", icon="NONE" if good else "ERROR")


class TAM_PT_sheet(_SidebarPanel, bpy.types.Panel):
    bl_label = "Sheet"
    bl_parent_id = "TAM_PT_tam"
    bl_options = {"DEFAULT_CLOSED"}

    @classmethod
    def poll(cls, context: Any) -> bool:
        return tam_assets.active_tam(context) is not None

    def draw(self, context: Any) -> None:
        layout = self.layout
        ng = tam_assets.active_tam(context)
        icon = sheet_icon(ng)
        if icon:
            layout.template_icon(icon_value=icon, scale=10.0)
        layout.operator("tam.show_sheet", icon="IMAGE").tam_name = ng.name_full


class TAM_PT_generate(_SidebarPanel, bpy.types.Panel):
    bl_label = "New TAM"
    bl_options = {"DEFAULT_CLOSED"}

    def draw(self, context: Any) -> None:
        layout = self.layout
        s = _wm_settings(context)
        if s is None:
            return
        busy = _draw_job(layout)
        box = layout.box()
        box.label(text="Built-in", icon="PRESET")
        row = box.row(align=True)
        row.prop(s, "builtin", text="")
        sub = row.row(align=True)
        sub.enabled = not busy
        sub.operator("tam.add_builtin", text="Add", icon="ADD").builtin = s.builtin
        box = layout.box()
        box.label(text="Generate in a Style", icon="BRUSH_DATA")
        col = box.column()
        col.use_property_split = True
        col.use_property_decorate = False
        col.prop(s, "gen_style")
        col.prop(s, "gen_seed")
        col.prop(s, "gen_palette")
        col.prop(s, "gen_custom")
        if s.gen_custom:
            sub = col.column(align=True)
            sub.prop(s, "gen_tones")
            sub.prop(s, "gen_resolution")
            sub.prop(s, "gen_levels")
        col.prop(s, "gen_custom_strokes")
        if s.gen_custom_strokes:
            sub = col.column(align=True)
            for name in operators.STROKE_FIELDS:
                sub.prop(s, "gen_" + name)
        row = box.row()
        row.enabled = not busy
        op = row.operator("tam.generate", icon="PLAY")
        op.style, op.seed, op.palette = s.gen_style, s.gen_seed, s.gen_palette
        if s.gen_custom:
            op.tones, op.resolution, op.levels = s.gen_tones, s.gen_resolution, s.gen_levels
        op.custom_strokes = s.gen_custom_strokes
        if s.gen_custom_strokes:
            for name in operators.STROKE_FIELDS:
                setattr(op, name, getattr(s, "gen_" + name))


# --- sheet icons (in memory only) ---------------------------------------------------------------------

_PREVIEWS: Any = None
_SHEET_PIXELS = 256


def sheet_icon(ng: Any) -> int:
    """An icon of a TAM's contact sheet (4 tones across, levels down), made once per content."""
    global _PREVIEWS
    if _PREVIEWS is None or ng is None:
        return 0
    key = str(ng.get(tam_assets.HASH_KEY, ng.name_full))
    if key in _PREVIEWS:
        return _PREVIEWS[key].icon_id
    try:
        tam = tam_assets.tam_from_block(ng)
    except ValueError:
        return 0

    sheet = contact_sheet(tam, columns=4).astype(np.float32) / 255.0
    h, w = sheet.shape[:2]
    side = max(h, w)
    square = np.full((side, side, 3), 200 / 255.0, np.float32)
    square[(side - h) // 2 : (side - h) // 2 + h, (side - w) // 2 : (side - w) // 2 + w] = sheet
    idx = np.arange(_SHEET_PIXELS) * side // _SHEET_PIXELS
    small = square[np.ix_(idx, idx)]
    rgba = np.concatenate([small, np.ones((*small.shape[:2], 1), np.float32)], axis=2)[::-1]
    preview = _PREVIEWS.new(key)
    preview.image_size = (_SHEET_PIXELS, _SHEET_PIXELS)
    preview.image_pixels_float.foreach_set(np.ascontiguousarray(rgba).ravel())
    return preview.icon_id


# --- menus, drop handler, hooks -------------------------------------------------------------------------


class TAM_MT_builtin(bpy.types.Menu):
    bl_idname = "TAM_MT_builtin"
    bl_label = "Built-in TAMs"
    bl_description = "Add one of the bundled tonal art maps"

    def draw(self, context: Any) -> None:
        for key, label, _desc in operators.BUILTIN_ITEMS:
            self.layout.operator("tam.add_builtin", text=label).builtin = key


class TAM_FH_tam(bpy.types.FileHandler):
    bl_idname = "TAM_FH_tam"
    bl_label = "Tonal Art Map"
    bl_import_operator = "tam.import_tam"
    bl_file_extensions = ".tam"

    @classmethod
    def poll_drop(cls, context: Any) -> bool:
        return context.area is not None and context.area.type in {
            "VIEW_3D",
            "PROPERTIES",
            "OUTLINER",
            "FILE_BROWSER",
        }


def _menu_add(self: Any, context: Any) -> None:
    self.layout.operator("tam.new_canvas", text="TAM Canvas", icon="GREASEPENCIL")


def _menu_import(self: Any, context: Any) -> None:
    self.layout.operator("tam.import_tam", text="Tonal Art Map (.tam)")
    self.layout.operator("tam.import_png", text="Tonal Art Map (PNG folder)")


def _menu_export(self: Any, context: Any) -> None:
    self.layout.operator("tam.export", text="Tonal Art Map (.tam)")
    self.layout.operator("tam.export_png", text="Tonal Art Map (PNG folder)")


def _menu_asset(self: Any, context: Any) -> None:
    asset = getattr(context, "asset", None)
    if asset is not None and asset.id_type == "NODETREE":
        self.layout.separator()
        self.layout.operator("tam.assign_asset", text="Assign TAM to Selected Objects", icon="BRUSH_DATA")


_MENUS = (
    ("VIEW3D_MT_add", _menu_add),
    ("TOPBAR_MT_file_import", _menu_import),
    ("TOPBAR_MT_file_export", _menu_export),
    ("ASSETBROWSER_MT_context_menu", _menu_asset),
)


def add_menus() -> None:
    global _PREVIEWS
    _PREVIEWS = bpy.utils.previews.new()
    for menu_name, draw in _MENUS:
        menu = getattr(bpy.types, menu_name, None)
        if menu is not None:
            menu.append(draw)


def remove_menus() -> None:
    global _PREVIEWS
    for menu_name, draw in _MENUS:
        menu = getattr(bpy.types, menu_name, None)
        if menu is not None:
            menu.remove(draw)
    if _PREVIEWS is not None:
        bpy.utils.previews.remove(_PREVIEWS)
        _PREVIEWS = None


CLASSES = (
    TAM_WindowSettings,
    TAM_PT_canvas,
    TAM_PT_tam,
    TAM_PT_tone_table,
    TAM_PT_sheet,
    TAM_PT_generate,
    TAM_MT_builtin,
    TAM_FH_tam,
)
