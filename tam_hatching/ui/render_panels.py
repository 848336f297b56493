"""Properties editor panels of the renderer: an object's TAM and drawing settings (Object Properties), the
engine's scene settings (Render Properties). They draw what properties.py defines.
"""

from __future__ import annotations

from typing import Any

import bpy

from ..assets import datablocks as assets
from ..core.builtins import builtin_sizes
from ..render import color_management, lapped_on_render, mesh_batches, pipeline, scene_shading
from ..render.engine import ENGINE_ID
from .common import _prop, draw_cost

MAX_PANEL_NOTES = 4  # missing images listed in the render panel (the log has them all)

# --- Properties editor: object ----------------------------------------------------------------------------


class _ObjectPanel:
    bl_space_type = "PROPERTIES"
    bl_region_type = "WINDOW"
    bl_context = "object"

    @classmethod
    def poll(cls, context: Any) -> bool:
        obj = context.object
        return (
            obj is not None
            and obj.type in {"MESH", "CURVE", "SURFACE", "META", "FONT"}
            and hasattr(obj, "tam_hatching")
        )


class TAM_PT_object(_ObjectPanel, bpy.types.Panel):
    bl_label = "TAM Hatching"
    bl_options = {"DEFAULT_CLOSED"}

    def draw_header(self, context: Any) -> None:
        self.layout.label(text="", icon="BRUSH_DATA")

    def draw(self, context: Any) -> None:
        layout = self.layout
        settings = context.object.tam_hatching
        if context.engine != ENGINE_ID:
            row = layout.row()
            row.label(text="Shows in renders with the TAM Hatching engine", icon="INFO")
        layout.template_ID(settings, "tam", open="tam.import_tam")
        row = layout.row(align=True)
        row.menu("TAM_MT_builtin", text="Built-in", icon="ADD")
        row.operator("tam.assign_asset", text="From Asset", icon="ASSET_MANAGER")
        if settings.tam is None:
            scene = context.scene.tam_hatching if hasattr(context.scene, "tam_hatching") else None
            style = getattr(scene, "default_style", "hatch")
            layout.label(text=f"No TAM: drawn with the scene's built-in {style}", icon="INFO")
        layout.use_property_split = True
        layout.use_property_decorate = False
        col = layout.column()
        _prop(col, settings, "scheme")
        if getattr(settings, "scheme", "") == "VOLUME":
            _prop(col, settings, "volume_layout")
        mesh = context.object.data if context.object.type == "MESH" else None
        if mesh is not None:
            col.prop_search(settings, "uv_map", mesh, "uv_layers", icon="GROUP_UVS")
            layer = mesh_batches.uv_layer(mesh, settings.uv_map)
            if mesh_batches.has_lapped(mesh):
                col.label(text="Lapped patches (Unwrap for Hatching): UV maps unused", icon="INFO")
            elif layer is None and lapped_on_render.applies(context.object, context.scene):
                col.label(text="No UV map: lapped patches made on render", icon="INFO")
            elif context.mode != "EDIT_MESH" and lapped_on_render.applies(context.object, context.scene):
                share = lapped_on_render.stretched_uv(context.object, settings) or 0.0
                col.label(
                    text=f"UV map stretched over {share:.0%}: lapped patches made on render", icon="INFO"
                )
            elif layer is None:
                col.label(text="No UV map: box projection from object coordinates", icon="INFO")
            elif settings.uv_map and layer.name != settings.uv_map:
                col.label(text=f"No UV map '{settings.uv_map}': using '{layer.name}'", icon="ERROR")
            if layer is not None and context.mode != "EDIT_MESH":  # edit mode holds the UVs in BMesh
                for i, line in enumerate(mesh_batches.uv_density_note(mesh, layer)):
                    col.label(text=line, icon="INFO" if i == 0 else "BLANK1")
            col.operator("tam.unwrap_for_hatching", icon="UV")
            # Unwrap for Hatching and the patches made on render follow the guide.
            _prop(col, settings, "stroke_guide")
            if getattr(settings, "stroke_guide", "") == "ATTRIBUTE":
                col.prop_search(settings, "guide_attribute", mesh, "attributes")
            if getattr(settings, "stroke_guide", "") != "NONE":
                _prop(col, settings, "guide_strength")
        else:
            _prop(col, settings, "uv_map")
        _prop(col, settings, "stroke_scale")
        _prop(col, settings, "stroke_rotation")
        _prop(col, settings, "tile_variation")
        if getattr(settings, "tile_variation", False):
            _prop(col, settings, "tile_seed")


class TAM_PT_object_tone(_ObjectPanel, bpy.types.Panel):
    bl_label = "Tone"
    bl_parent_id = "TAM_PT_object"

    def draw(self, context: Any) -> None:
        layout = self.layout
        layout.use_property_split = True
        layout.use_property_decorate = False
        settings = context.object.tam_hatching
        col = layout.column(align=True)
        _prop(col, settings, "lighting")
        _prop(col, settings, "use_material_tone")
        _prop(col, settings, "ambient")
        col = layout.column(align=True, heading="Tone Curve")
        for name in ("tone_gamma", "tone_contrast", "tone_offset"):
            _prop(col, settings, name)
        _prop(layout, settings, "lod_bias")
        _prop(layout, settings, "threshold_seed")


class TAM_PT_object_modulation(_ObjectPanel, bpy.types.Panel):
    bl_label = "Modulation"
    bl_parent_id = "TAM_PT_object"
    bl_options = {"DEFAULT_CLOSED"}

    def draw(self, context: Any) -> None:
        layout = self.layout
        layout.use_property_split = True
        layout.use_property_decorate = False
        settings = context.object.tam_hatching
        if "modulation_image" in settings.bl_rna.properties:
            layout.template_ID(settings, "modulation_image", open="image.open")
        mesh = context.object.data if context.object.type == "MESH" else None
        if mesh is not None and "modulation_uv_map" in settings.bl_rna.properties:
            layout.prop_search(settings, "modulation_uv_map", mesh, "uv_layers", icon="GROUP_UVS")
        else:
            _prop(layout, settings, "modulation_uv_map")
        _prop(layout, settings, "modulation_strength")


# --- Properties editor: render (scene settings of the engine) ----------------------------------------------


class _RenderPanel:
    bl_space_type = "PROPERTIES"
    bl_region_type = "WINDOW"
    bl_context = "render"
    COMPAT_ENGINES = {ENGINE_ID}

    @classmethod
    def poll(cls, context: Any) -> bool:
        return context.engine in cls.COMPAT_ENGINES and hasattr(context.scene, "tam_hatching")


class TAM_PT_render(_RenderPanel, bpy.types.Panel):
    bl_label = "TAM Hatching"

    def draw(self, context: Any) -> None:
        layout = self.layout
        layout.use_property_split = True
        layout.use_property_decorate = False
        s = context.scene.tam_hatching
        col = layout.column()
        _prop(col, s, "paper_color")
        _prop(col, s, "ink_color")
        _prop(col, s, "tone_from")
        _prop(col, s, "light_scale")
        _prop(col, s, "stroke_size")
        _prop(col, s, "supersample")
        _prop(col, s, "lapped_on_render")
        _prop(col, s, "use_solid_preview")
        note = color_management.ui_note(context.scene)
        if note:
            layout.label(text=note, icon="ERROR")
        if getattr(s, "tone_from", "SCENE") == "SCENE":
            missing = scene_shading.missing_images(context.scene, context.view_layer.objects)
            for line in missing[:MAX_PANEL_NOTES]:
                layout.label(text=line, icon="IMAGE")
            if len(missing) > MAX_PANEL_NOTES:
                layout.label(
                    text=f"... and {len(missing) - MAX_PANEL_NOTES} more missing images", icon="BLANK1"
                )
        if not any(ob.type == "LIGHT" and ob.visible_get() for ob in context.view_layer.objects):
            if getattr(s, "tone_from", "SCENE") == "SIMPLE" or context.scene.world is None:
                layout.label(text="No lights: a headlight from the camera lights the scene", icon="LIGHT_SUN")
            else:
                layout.label(text="No lights: the world lights the scene", icon="WORLD")
        col = layout.column(heading="Objects Without a TAM")
        for name in ("default_style", "default_tones", "default_size", "default_levels", "default_seed"):
            _prop(col, s, name)
        # What a larger default costs, before it is generated (and, once saved, in the file).
        saved = assets.default_carrier(pipeline.default_key(*pipeline.default_settings(context.scene)))
        file_bytes = assets.info(saved).get("file_bytes", 0) if saved is not None else 0
        sizes = builtin_sizes(s.default_size, s.default_levels)
        draw_cost(col, sizes, s.default_tones, file_bytes=file_bytes)


class TAM_PT_render_shadows(_RenderPanel, bpy.types.Panel):
    bl_label = "Shadows"
    bl_parent_id = "TAM_PT_render"
    bl_options = {"DEFAULT_CLOSED"}

    def draw_header(self, context: Any) -> None:
        _prop(self.layout, context.scene.tam_hatching, "use_shadows", text="")

    def draw(self, context: Any) -> None:
        layout = self.layout
        layout.use_property_split = True
        s = context.scene.tam_hatching
        layout.active = bool(getattr(s, "use_shadows", True))
        _prop(layout, s, "shadow_size")
        _prop(layout, s, "shadow_strength")


class TAM_PT_render_lines(_RenderPanel, bpy.types.Panel):
    bl_label = "Silhouettes and Creases"
    bl_parent_id = "TAM_PT_render"
    bl_options = {"DEFAULT_CLOSED"}

    def draw_header(self, context: Any) -> None:
        _prop(self.layout, context.scene.tam_hatching, "use_lines", text="")

    def draw(self, context: Any) -> None:
        layout = self.layout
        layout.use_property_split = True
        s = context.scene.tam_hatching
        layout.active = bool(getattr(s, "use_lines", True))
        for name in ("use_silhouettes", "use_creases", "crease_angle", "line_width", "line_color"):
            _prop(layout, s, name)


CLASSES = (
    TAM_PT_object,
    TAM_PT_object_tone,
    TAM_PT_object_modulation,
    TAM_PT_render,
    TAM_PT_render_shadows,
    TAM_PT_render_lines,
)
