"""Settings of the TAM Hatching engine: per object (``obj.tam_hatching``), per scene (``scene.tam_hatching``),
and the carrier that keeps TAM data inside the .blend.

TAM carrier (temporary, until TAMs become first-class assets): a Text data-block named ``.tam:<name>``
with fake user, its ``tam_bytes`` ID property holding ``tamfile.to_bytes(tam)`` (bytes ID properties are
saved in the .blend as they are).  The Text body is a one-line human note.  All lookups go through
``get_tam_for_object``; ``store_tam`` writes one.
"""

from __future__ import annotations

import hashlib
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

from .core import tamfile
from .core.tam import Tam

TAM_PREFIX = ".tam:"
TAM_KEY = "tam_bytes"
STYLES = ("hatch", "crosshatch", "stipple", "arcs", "chalk")

SCHEME_ITEMS = [
    ("VOLUME", "Volume", "Webb 2002 volume texture: tone on the third texture axis; colour TAMs in colour"),
    ("THRESHOLD", "Thresholds", "Webb 2002 threshold textures: crisp strokes, per-pixel tone modulation"),
    ("BLEND6", "Six-tone blend", "Praun 2001: six tone images blended by per-vertex weights"),
]


# --- TAM carrier ----------------------------------------------------------------------------------------

_DECODED: dict[str, Tam] = {}


def store_tam(tam: Tam, name: str) -> Any:
    """Write a TAM into the .blend as the Text data-block ``.tam:<name>`` (replacing its data); return it."""
    full = TAM_PREFIX + name
    text = bpy.data.texts.get(full) or bpy.data.texts.new(full)
    text.from_string(
        f"TAM '{name}': style {tam.style}, {len(tam.tones)} tones, sizes {list(tam.sizes)} "
        f"(data in the '{TAM_KEY}' property)\n"
    )
    text[TAM_KEY] = tamfile.to_bytes(tam)
    text.use_fake_user = True
    return text


def tam_from_text(text: Any) -> Tam | None:
    """Decode the TAM a carrier Text holds (cached per process by content hash)."""
    if text is None:
        return None
    data = text.get(TAM_KEY)
    if not isinstance(data, bytes | bytearray):
        return None
    key = hashlib.blake2b(bytes(data), digest_size=16).hexdigest()
    tam = _DECODED.get(key)
    if tam is None:
        tam = tamfile.from_bytes(bytes(data), source=text.name)
        if len(_DECODED) > 32:
            _DECODED.clear()
        _DECODED[key] = tam
    return tam


def get_tam_for_object(obj: Any) -> Tam | None:
    """The TAM an object is drawn with, or None (then the scene's default style applies)."""
    settings = getattr(obj, "tam_hatching", None)
    if settings is None:
        return None
    text = settings.tam
    if text is None and settings.tam_name:
        text = bpy.data.texts.get(TAM_PREFIX + settings.tam_name)
    return tam_from_text(text)


def _tag(self: Any, _context: Any) -> None:
    """Sync the evaluated copy: Blender does not re-evaluate an ID when a Python-defined property changes,
    and the engine reads settings from the evaluated depsgraph (so that animated settings work)."""
    self.id_data.update_tag()


def _poll_tam_text(_self: Any, text: Any) -> bool:
    return text.name.startswith(TAM_PREFIX)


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
        type=bpy.types.Text,
        poll=_poll_tam_text,
        description="Text data-block carrying the TAM (.tam:<name>); empty: scene default",
    )
    tam_name: StringProperty(
        update=_tag, name="TAM Name", description="Fallback: name of a .tam:<name> Text data-block"
    )
    uv_map: StringProperty(
        update=_tag, name="UV Map", description="UV map of the strokes; empty: the active render map"
    )
    stroke_scale: FloatProperty(
        update=_tag,
        name="Stroke Scale",
        default=4.0,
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
    lighting: EnumProperty(
        update=_tag,
        name="Lighting",
        items=[
            ("PIXEL", "Per Pixel", "Tone from lights at every pixel"),
            ("VERTEX", "Per Vertex", "Gouraud: tone at vertices, interpolated"),
        ],
        default="PIXEL",
    )
    ambient: FloatProperty(
        update=_tag, name="Ambient", default=0.0, min=0.0, max=1.0, description="Added to the light"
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
    threshold_seed: IntProperty(
        update=_tag,
        name="Threshold Seed",
        default=0,
        min=0,
        description="Seed of the random choice of a transition in each bin",
    )


class TAM_SceneSettings(bpy.types.PropertyGroup):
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
    default_tones: IntProperty(update=_tag, name="Default Tones", default=64, min=6, max=255)
    default_size: IntProperty(
        update=_tag,
        name="Default Size",
        default=256,
        min=32,
        max=1024,
        description="Finest level of the built-in TAM (power of two)",
    )
    default_levels: IntProperty(update=_tag, name="Default Levels", default=4, min=1, max=6)
    default_seed: IntProperty(update=_tag, name="Default Seed", default=1, min=0)
    light_scale: FloatProperty(
        update=_tag,
        name="Light Scale",
        default=1.0,
        min=0.0,
        soft_max=10.0,
        description="Multiplies every light (1 W/m^2 is full light)",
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
    shadow_size: IntProperty(update=_tag, name="Shadow Map Size", default=2048, min=64, max=8192)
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


# Registered through registration.py (CLASSES, POINTER_PROPERTIES): obj.tam_hatching, scene.tam_hatching.
PROPERTY_CLASSES = (TAM_ObjectSettings, TAM_SceneSettings)
