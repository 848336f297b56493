"""Operators of the TAM library: generation and built-ins here; import/export in file_operators.py,
assignment and assets in asset_operators.py (CLASSES registers all three).

The canvas's operators are in authoring/operators.py, the background-job plumbing in jobs.py.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import bpy
from bpy.props import (
    BoolProperty,
    EnumProperty,
    FloatProperty,
    IntProperty,
    StringProperty,
)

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
from . import asset_operators, file_operators
from . import datablocks as tam_assets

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


CLASSES = (
    TAM_OT_generate,
    TAM_OT_add_builtin,
    file_operators.TAM_OT_export,
    file_operators.TAM_OT_export_png,
    file_operators.TAM_OT_import_tam,
    file_operators.TAM_OT_import_png,
    asset_operators.TAM_OT_assign,
    asset_operators.TAM_OT_assign_asset,
    asset_operators.TAM_OT_mark_asset,
    asset_operators.TAM_OT_update_preview,
    asset_operators.TAM_OT_show_sheet,
)
