"""Settings of the TAM Hatching engine: per object (``obj.tam_hatching``), per scene (``scene.tam_hatching``),
and the carrier that keeps TAM data inside the .blend.

TAM carrier: a shader node group with fake user whose ``tam_hatching_tam`` ID property holds
``tamfile.to_bytes(tam)``; it can be an asset (see assets/datablocks.py).  All lookups go through
``get_tam_for_object``; ``store_tam`` writes one (both in assets/datablocks.py).
"""

from __future__ import annotations

import math
from typing import Any

import bpy
from bpy.props import (
    BoolProperty,
    EnumProperty,
    FloatProperty,
    FloatVectorProperty,
    IntProperty,
    PointerProperty,
    StringProperty,
)

from .assets.datablocks import poll_tam
from .core.generate import DEFAULT_STROKE_SCALE
from .core.styles import STYLES
from .core.tam import MAX_SIZE, MAX_TONES
from .preferences import DEFAULT_LEVELS, DEFAULT_TAM_RESOLUTION
from .render.shaders import MAX_LEVELS

SCHEME_ITEMS = [
    ("VOLUME", "Volume", "Webb 2002 volume texture: tone on the third texture axis; colour TAMs in colour"),
    ("THRESHOLD", "Thresholds", "Webb 2002 threshold textures: crisp strokes, per-pixel tone modulation"),
    ("BLEND6", "Six-tone blend", "Praun 2001: six tone images blended by per-vertex weights"),
]


GUIDE_ITEMS = [
    (
        "AROUND_Z",
        "Around Z",
        "Rings about the object's Z axis, as latitude lines: hatching around upright forms",
    ),
    ("AROUND_X", "Around X", "Rings about the object's X axis"),
    ("AROUND_Y", "Around Y", "Rings about the object's Y axis"),
    ("ALONG_Z", "Along Z", "Along the object's Z axis"),
    ("ALONG_X", "Along X", "Along the object's X axis"),
    ("ALONG_Y", "Along Y", "Along the object's Y axis"),
    ("ATTRIBUTE", "Attribute", "A direction painted on the mesh (Guide Attribute)"),
    ("NONE", "Form Only", "The curvature alone: flat and round parts take their neighbours' direction"),
]


# --- TAM carrier: assets/datablocks.py (a shader node group holding the .tam bytes; it can be an asset) ---


def _tag(self: Any, _context: Any) -> None:
    """Sync the evaluated copy: Blender does not re-evaluate an ID when a Python-defined property changes,
    and the engine reads settings from the evaluated depsgraph (so that animated settings work).
    """
    self.id_data.update_tag()


# --- settings -----------------------------------------------------------------------------------------


class TAM_ObjectSettings(bpy.types.PropertyGroup):
    scheme: EnumProperty(update=_tag, name="Scheme", items=SCHEME_ITEMS, default="VOLUME")
    volume_layout: EnumProperty(
        update=_tag,
        name="Volume Layout",
        items=[
            ("full", "Full", "Every tone at every level"),
            ("paper", "Paper", "Tones interleaved across levels, as in the paper (needs 2^L - 1 tones)"),
        ],
        default="full",
    )
    tam: PointerProperty(
        update=_tag,
        name="TAM",
        type=bpy.types.NodeTree,
        poll=poll_tam,
        override={"LIBRARY_OVERRIDABLE"},
        description="Tonal art map the object is drawn with (a TAM node group, e.g. from the Asset Browser); "
        "empty: the scene's built-in style",
    )
    tam_name: StringProperty(update=_tag, name="TAM Name", description="Fallback: name of a TAM node group")
    uv_map: StringProperty(
        update=_tag, name="UV Map", description="UV map of the strokes; empty: the active render map"
    )
    stroke_scale: FloatProperty(
        update=_tag,
        name="Stroke Scale",
        default=DEFAULT_STROKE_SCALE,
        min=1e-4,
        soft_max=64.0,
        description="TAM tiles per UV unit (per object unit with box projection)",
    )
    stroke_rotation: FloatProperty(
        update=_tag,
        name="Rotation",
        default=0.0,
        subtype="ANGLE",
        description="Rotation of the strokes in UV space",
    )
    stroke_guide: EnumProperty(
        update=_tag,
        name="Guide",
        items=GUIDE_ITEMS,
        default="AROUND_Z",
        description="Lapped patches: the strokes' direction where the surface is flat or bends both ways "
        "(a head, a sphere); where it bends one way (a limb, a tube, a fold) they run around the bend",
    )
    guide_strength: FloatProperty(
        update=_tag,
        name="Guide Strength",
        default=2.0,
        min=0.0,
        soft_max=10.0,
        description="How strongly the guide holds against the curvature where both act (lapped patches)",
    )
    guide_attribute: StringProperty(
        update=_tag,
        name="Guide Attribute",
        description="Mesh attribute with the painted guide: a vector, or a colour read as 2 x its value - 1 "
        "(mid grey: no guide there), per vertex or face corner, in object space",
    )
    lighting: EnumProperty(
        update=_tag,
        name="Lighting",
        items=[
            ("PIXEL", "Per Pixel", "Tone from lights at every pixel"),
            ("VERTEX", "Per Vertex", "Gouraud: tone at vertices, interpolated"),
        ],
        default="PIXEL",
    )
    use_material_tone: BoolProperty(
        update=_tag,
        name="Tone from Material",
        default=True,
        description="Scene Lighting tone: albedo from the material's base colour (and its image); "
        "off: Blender's default grey 0.8",
    )
    ambient: FloatProperty(
        update=_tag,
        name="Ambient",
        default=0.0,
        min=0.0,
        max=1.0,
        description="Added to the light (Scene Lighting: scene-linear, as a white world of that strength)",
    )
    tone_gamma: FloatProperty(
        update=_tag,
        name="Gamma",
        default=1.0,
        min=0.05,
        max=10.0,
        description="Darkness = 1 - I^gamma (above 1 darkens)",
    )
    tone_contrast: FloatProperty(
        update=_tag, name="Contrast", default=1.0, min=0.0, max=10.0, description="Darkness scaled about 0.5"
    )
    tone_offset: FloatProperty(
        update=_tag,
        name="Offset",
        default=0.0,
        min=-1.0,
        max=1.0,
        description="Added to darkness (positive darkens)",
    )
    lod_bias: FloatProperty(
        update=_tag,
        name="Level Bias",
        default=0.0,
        soft_min=-3.0,
        soft_max=3.0,
        description="Added to the level of detail: positive picks coarser levels",
    )
    modulation_image: PointerProperty(
        update=_tag,
        name="Modulation",
        type=bpy.types.Image,
        description="Image whose luminance multiplies the light, per pixel",
    )
    modulation_uv_map: StringProperty(
        update=_tag, name="Modulation UV", description="UV map of the modulation image"
    )
    modulation_strength: FloatProperty(update=_tag, name="Modulation Strength", default=1.0, min=0.0, max=1.0)
    tile_variation: BoolProperty(
        update=_tag,
        name="Break Repetition",
        default=True,
        description="Against wallpaper repetition on large surfaces: the TAM tile at a random offset per "
        "object and per UV island, and in patches about two tiles across, each at its own offset, whose "
        "strokes give way to each other's near their borders (tone is kept)",
    )
    tile_seed: IntProperty(
        update=_tag,
        name="Tile Seed",
        default=0,
        min=0,
        description="Seed of the tile offsets and patches (with the object's name)",
    )
    threshold_seed: IntProperty(
        update=_tag,
        name="Threshold Seed",
        default=0,
        min=0,
        description="Seed of the random choice of a transition in each bin",
    )


class TAM_SceneSettings(bpy.types.PropertyGroup):
    defaults_version: IntProperty(
        name="Defaults Version",
        default=0,
        options={"HIDDEN"},
        description="The add-on defaults this file was last opened or saved with (versioning.py)",
    )
    paper_color: FloatVectorProperty(
        update=_tag,
        name="Paper",
        subtype="COLOR_GAMMA",
        size=3,
        min=0.0,
        max=1.0,
        default=(1.0, 1.0, 1.0),
        description="Paper colour (display values)",
    )
    ink_color: FloatVectorProperty(
        update=_tag,
        name="Ink",
        subtype="COLOR_GAMMA",
        size=3,
        min=0.0,
        max=1.0,
        default=(0.0, 0.0, 0.0),
        description="Ink of grey TAMs (display values)",
    )
    default_style: EnumProperty(
        update=_tag,
        name="Default Style",
        items=[(s, s.title(), "") for s in STYLES],
        default="hatch",
        description="Built-in TAM for objects without one",
    )
    default_tones: IntProperty(update=_tag, name="Default Tones", default=64, min=6, max=MAX_TONES)
    default_size: IntProperty(
        update=_tag,
        name="Default Size",
        default=DEFAULT_TAM_RESOLUTION,
        min=32,
        max=MAX_SIZE,
        description="Finest level of the built-in TAM (power of two)",
    )
    default_levels: IntProperty(
        update=_tag, name="Default Levels", default=DEFAULT_LEVELS, min=1, max=MAX_LEVELS
    )
    default_seed: IntProperty(update=_tag, name="Default Seed", default=1, min=0)
    tone_from: EnumProperty(
        update=_tag,
        name="Tone From",
        items=[
            (
                "SCENE",
                "Scene Lighting",
                "Darkness = 1 - what EEVEE would show for diffuse shading: materials, lights and world "
                "in Blender's units, through the scene's colour management",
            ),
            (
                "SIMPLE",
                "Simple N.L",
                "Darkness = 1 - sum of N.L over the lights (sun strength 1 = full light)",
            ),
        ],
        default="SCENE",
    )
    light_scale: FloatProperty(
        update=_tag,
        name="Light Scale",
        default=1.0,
        min=0.0,
        soft_max=10.0,
        description="Multiplies every light",
    )
    stroke_size: EnumProperty(
        update=_tag,
        name="Stroke Size",
        items=[
            (
                "RELATIVE",
                "Relative",
                "Strokes and lines widen with the image height, as drawn 480 pixels tall (as Freestyle's "
                "Relative line thickness): a larger render is the same drawing, sharper",
            ),
            (
                "ABSOLUTE",
                "Absolute",
                "Strokes keep their width in pixels at any size: a larger render draws more, finer strokes",
            ),
            (
                "WORLD",
                "World",
                "Strokes belong to the surface, as a texture: the TAM's levels keep their width on screen "
                "only within their range, and closer or farther surfaces draw them wider or finer (as "
                "earlier versions did); Relative and Absolute read finer or coarser octaves of the TAM "
                "there, so every distance draws one pen width",
            ),
        ],
        default="RELATIVE",
    )
    supersample: IntProperty(
        update=_tag,
        name="Supersample",
        default=1,
        min=1,
        max=4,
        description="Render at N x N the resolution and average (smoother edges)",
    )
    use_shadows: BoolProperty(
        update=_tag, name="Shadows", default=True, description="Key light shadow map darkens tone"
    )
    shadow_size: IntProperty(
        update=_tag,
        name="Shadow Map Size",
        default=2048,
        min=64,
        max=8192,
        description="Texels across a light's shadow map; a sun's is smaller where the camera needs no more "
        "(a texel no larger than a pixel on the nearest surface)",
    )
    shadow_strength: FloatProperty(update=_tag, name="Shadow Strength", default=1.0, min=0.0, max=1.0)
    use_lines: BoolProperty(
        update=_tag, name="Lines", default=False, description="Draw silhouette and crease lines"
    )
    use_silhouettes: BoolProperty(update=_tag, name="Silhouettes", default=True)
    use_creases: BoolProperty(update=_tag, name="Creases", default=True)
    crease_angle: FloatProperty(
        update=_tag, name="Crease Angle", default=math.radians(60.0), min=0.0, max=math.pi, subtype="ANGLE"
    )
    line_width: FloatProperty(
        update=_tag, name="Line Width", default=1.5, min=0.1, max=20.0, description="Pixels"
    )
    line_color: FloatVectorProperty(
        update=_tag,
        name="Line Colour",
        subtype="COLOR_GAMMA",
        size=3,
        min=0.0,
        max=1.0,
        default=(0.0, 0.0, 0.0),
    )
    lapped_on_render: BoolProperty(
        update=_tag,
        name="Lapped Patches on Render",
        default=True,
        description=(
            "Final renders draw meshes that have no UV map and no lapped patches through lapped patches "
            "made from the base mesh, so strokes follow the form (made once, then cached; the mesh is not "
            "changed; the Rendered viewport and the Solid preview draw the same). Off: box projection"
        ),
    )
    use_solid_preview: BoolProperty(
        update=_tag,
        name="Solid Preview",
        default=True,
        description="Solid/Material Preview: hatch objects with their own TAM",
    )
