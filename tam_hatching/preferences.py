"""Add-on preferences: the defaults new tonal art maps are generated with."""

from __future__ import annotations

from typing import Any

import bpy
from bpy.props import IntProperty

from .core.generate import DEFAULT_CANDIDATES, DEFAULT_SIZES, MAX_CANDIDATES
from .core.replay import BAKE_SIZES
from .core.tam import MAX_SIZE, MAX_TONES, MIN_SIZE

# Blender finds an add-on's preferences by the add-on's module name. This file sits directly in
# the top-level package, so __package__ is exactly that: "tam_hatching" from a checkout,
# "bl_ext.<repo>.tam_hatching" as an installed extension.
ADDON_PACKAGE: str = __package__ or __name__.rpartition(".")[0]

# The core's defaults, so a TAM made from the interface equals one made by `scripts/tam generate`.
DEFAULT_TAM_RESOLUTION = DEFAULT_SIZES[0]
DEFAULT_LEVELS = len(DEFAULT_SIZES)
DEFAULT_BAKE_RESOLUTION = BAKE_SIZES[0]
DEFAULT_TONE_COUNT = 64
DEFAULT_CANDIDATE_COUNT = DEFAULT_CANDIDATES


def _resolution(name: str, description: str, default: int) -> Any:
    return IntProperty(
        name=name, description=description, default=default, min=MIN_SIZE, max=MAX_SIZE, subtype="PIXEL"
    )


class TAM_AddonPreferences(bpy.types.AddonPreferences):
    bl_idname = ADDON_PACKAGE

    tam_resolution: _resolution(  # type: ignore[valid-type]
        "TAM Resolution",
        "Width and height in pixels of the finest image of a new generated tonal art map "
        "(coarser mip levels halve it)",
        DEFAULT_TAM_RESOLUTION,
    )
    bake_resolution: _resolution(  # type: ignore[valid-type]
        "Bake Resolution",
        "Finest image of a tonal art map baked from a Grease Pencil drawing: a stroke of radius r is "
        "2 r x resolution texels wide, so this sets how bold the drawing prints",
        DEFAULT_BAKE_RESOLUTION,
    )
    tone_count: IntProperty(  # type: ignore[valid-type]
        name="Tones",
        description="Number of tone levels, light to dark, in a new tonal art map",
        default=DEFAULT_TONE_COUNT,
        min=1,
        max=MAX_TONES,
    )
    candidate_count: IntProperty(  # type: ignore[valid-type]
        name="Candidate Strokes",
        description="Random strokes tried for each stroke added while generating a tonal art map; "
        "more gives more even hatching and takes longer",
        default=DEFAULT_CANDIDATE_COUNT,
        min=1,
        soft_max=100,
        max=MAX_CANDIDATES,
    )

    def draw(self, context: bpy.types.Context) -> None:
        layout = self.layout
        layout.use_property_split = True
        col = layout.column(heading="New Tonal Art Maps")
        col.prop(self, "tam_resolution")
        col.prop(self, "bake_resolution")
        col.prop(self, "tone_count")
        col.prop(self, "candidate_count")


def get_preferences(context: bpy.types.Context | None = None) -> TAM_AddonPreferences | None:
    """This add-on's preferences, or None when it is not enabled (e.g. modules imported in a test)."""
    context = context or bpy.context
    addon = context.preferences.addons.get(ADDON_PACKAGE)
    return addon.preferences if addon is not None else None
