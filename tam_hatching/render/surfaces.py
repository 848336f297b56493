"""What EEVEE draws of an object's material slots: surface or not, holdout, backface culling, alpha.

Read once per material per frame (``SurfaceCache``) from the material's node tree (the EEVEE Material
Output) and the object's visibility, and handed to the shaders per slot:

- a material whose output has only a Volume (a fog box), or whose alpha is 0 everywhere (a Transparent
  BSDF, Principled Alpha 0), draws no surface; it casts no shadow unless its alpha comes from an image;
- a Holdout shader (or Object > Visibility > Holdout) cuts a hole in the film: alpha 0, hiding what lies
  behind, as EEVEE does;
- Material > Backface Culling (and its shadow counterpart) is honoured;
- alpha: Principled BSDF Alpha, a Mix Shader with a Transparent BSDF, fed by constants, an Image
  Texture's Alpha or Color (through Math add / subtract / multiply / greater than / less than, Invert and
  reroutes): folded into ``alpha = k * s + b`` of one image sample s, cut by lib_surface.glsl's dither.
  A node setup outside that is treated as opaque.  Image textures read their UV Map node's map, or the
  active render map.  Render Method Blended is cut the same way as Dithered (pen and ink has no partial
  cover), and Material > Transparent Shadows decides whether the shadow pass cuts too.
- objects hidden from camera rays (Object > Visibility > Camera) are not drawn but still cast shadows
  (unless hidden from shadow rays too);
- the view layer's Material Override (View Layer Properties > Override > Material; 2.7x render layers'
  Material Override carries over into it) stands in for every slot's material, and for a mesh without
  slots, as EEVEE draws it (``slot_materials``).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from .. import compat

STEP = 1.0e4  # slope standing in for a step (Math greater / less than): exact but within 1e-4 of the edge
REC709 = (0.2126, 0.7152, 0.0722)


@dataclass(frozen=True)
class AlphaSource:
    image: Any  # bpy Image
    channel: int  # 1: alpha, 2: luminance of the colour
    repeat: bool
    closest: bool  # interpolation 'Closest' (else linear)
    uv_map: str  # "": the active render UV map


@dataclass(frozen=True)
class Lin:
    """k * s + b, s being one image sample (``src``), or the constant b when src is None."""

    k: float = 0.0
    b: float = 1.0
    src: AlphaSource | None = None

    @property
    def cuts_nothing(self) -> bool:
        """Alpha 1 everywhere: the shaders' opaque variants, without the cut, draw the same pixels."""
        return self.src is None and self.b >= 1.0

    def scaled(self, f: float, add: float = 0.0) -> Lin:
        return Lin(self.k * f, self.b * f + add, self.src if self.k * f != 0.0 else None)


def _add(a: Lin | None, b: Lin | None, fa: float = 1.0, fb: float = 1.0) -> Lin | None:
    """Fa * a + fb * b; None where the two read different images."""
    if a is None or b is None:
        return None
    if a.src is not None and b.src is not None and a.src != b.src:
        return None
    k = fa * a.k + fb * b.k
    return Lin(k, fa * a.b + fb * b.b, (a.src or b.src) if k != 0.0 else None)


@dataclass(frozen=True)
class SlotSurface:
    draw: bool = True  # drawn for the camera
    holdout: bool = False
    cull: bool = False  # backface culling
    shadow: bool = True  # casts a shadow
    cull_shadow: bool = False
    alpha: Lin = Lin()
    shadow_alpha: Lin = Lin()

    @staticmethod
    def alpha_map(lin: Lin) -> tuple[float, float, float, float]:
        """The shader's alpha_map push constant: k, b, source, flags (1 repeat, 2 closest)."""
        if lin.src is None:
            return (0.0, float(lin.b), 0.0, 0.0)
        flags = (1 if lin.src.repeat else 0) + (2 if lin.src.closest else 0)
        return (float(lin.k), float(lin.b), float(lin.src.channel), float(flags))

    @property
    def uv_map(self) -> str:
        return self.alpha.src.uv_map if self.alpha.src is not None else ""


OPAQUE = SlotSurface()


def _range(lin: Lin) -> tuple[float, float]:
    """Smallest and largest alpha over s in [0, 1], clamped."""
    lo, hi = sorted((lin.b, lin.b + lin.k)) if lin.src is not None else (lin.b, lin.b)
    return min(max(lo, 0.0), 1.0), min(max(hi, 0.0), 1.0)


def _lum(value: Any) -> float:
    try:
        v = tuple(value)
    except TypeError:
        return float(value)
    return sum(w * float(c) for w, c in zip(REC709, v[:3], strict=False)) if len(v) >= 3 else float(v[0])


def _link(socket: Any) -> Any | None:
    if not socket.is_linked:
        return None
    link = socket.links[0]
    if not link.is_valid or link.is_muted or link.from_node.mute:
        return None
    return link


def _image_uv(node: Any) -> str | None:
    """The UV map an Image Texture reads: its UV Map node's, "" for the default; None: not UVs."""
    vec = node.inputs.get("Vector")
    link = _link(vec) if vec is not None else None
    while link is not None and link.from_node.type == "REROUTE":
        link = _link(link.from_node.inputs[0])
    if link is None:
        return ""
    if link.from_node.type == "UVMAP":
        return link.from_node.uv_map
    if link.from_node.type == "TEX_COORD" and link.from_socket.identifier == "UV":
        return ""
    return None


def scalar(socket: Any, depth: int = 0) -> Lin | None:
    """A float or colour input as k * s + b (colours by luminance); None when it cannot be read."""
    link = _link(socket)
    if link is None:
        return Lin(0.0, _lum(socket.default_value)) if hasattr(socket, "default_value") else Lin()
    if depth > 32:
        return None
    node, out = link.from_node, link.from_socket
    kind = node.type
    if kind == "REROUTE":
        return scalar(node.inputs[0], depth + 1)
    if kind == "VALUE":
        return Lin(0.0, float(out.default_value))
    if kind == "TEX_IMAGE":
        image = node.image
        alpha = out.identifier == "Alpha"
        if image is None or (alpha and getattr(image, "alpha_mode", "") == "NONE"):
            return Lin(0.0, 1.0)
        uv = _image_uv(node)
        if uv is None:
            return None
        closest = node.interpolation == "Closest"
        src = AlphaSource(image, 1 if alpha else 2, node.extension == "REPEAT", closest, uv)
        return Lin(1.0, 0.0, src)
    if kind == "INVERT":
        f = scalar(node.inputs[0], depth + 1)
        c = scalar(node.inputs[1], depth + 1)
        if f is None or c is None or f.src is not None:
            return None
        return c.scaled(1.0 - 2.0 * f.b, f.b)
    if kind == "MATH":
        a, b = scalar(node.inputs[0], depth + 1), scalar(node.inputs[1], depth + 1)
        op = node.operation
        if op == "ADD":
            return _add(a, b)
        if op == "SUBTRACT":
            return _add(a, b, 1.0, -1.0)
        if a is None or b is None:
            return None
        if op == "MULTIPLY":
            if b.src is None:
                return a.scaled(b.b)
            return b.scaled(a.b) if a.src is None else None
        if op in ("GREATER_THAN", "LESS_THAN") and b.src is None:
            sign = 1.0 if op == "GREATER_THAN" else -1.0
            return a.scaled(sign * STEP, -sign * STEP * b.b + 0.5)
        return None
    return None


def shader_alpha(socket: Any, depth: int = 0) -> Lin | str | None:
    """Coverage of the shader into ``socket``: a Lin, "HOLDOUT", or None (unreadable: treat as opaque)."""
    link = _link(socket)
    if link is None:
        return Lin()
    if depth > 32:
        return None
    node = link.from_node
    kind = node.type
    if kind == "REROUTE":
        return shader_alpha(node.inputs[0], depth + 1)
    if kind == "HOLDOUT":
        return "HOLDOUT"
    if kind == "BSDF_PRINCIPLED":
        return scalar(node.inputs["Alpha"], depth + 1)
    if kind == "BSDF_TRANSPARENT":
        c = scalar(node.inputs["Color"], depth + 1)
        return None if c is None else c.scaled(-1.0, 1.0)
    if kind in ("MIX_SHADER", "ADD_SHADER"):
        first = 1 if kind == "MIX_SHADER" else 0
        a, b = shader_alpha(node.inputs[first], depth + 1), shader_alpha(node.inputs[first + 1], depth + 1)
        if not isinstance(a, Lin) or not isinstance(b, Lin):  # unreadable, or a holdout mixed in
            return None
        if kind == "ADD_SHADER":
            return _add(a, b)
        f = scalar(node.inputs[0], depth + 1)
        if f is None:
            return None
        if f.src is None:  # (1 - f) a + f b
            return _add(a, b, 1.0 - f.b, f.b)
        if a.src is None and b.src is None:  # a + f (b - a)
            return f.scaled(b.b - a.b, a.b)
        return None
    return Lin()  # any other shader is an opaque surface


def material_surface(material: Any) -> SlotSurface:
    """What EEVEE draws of a material (no object settings): see the module docs."""
    if material is None:
        return OPAQUE
    cull = bool(getattr(material, "use_backface_culling", False))
    cull_shadow = bool(getattr(material, "use_backface_culling_shadow", False))
    transparent_shadow = bool(getattr(material, "use_transparent_shadow", True))
    tree = material.node_tree if compat.uses_node_tree(material) else None
    out = tree.get_output_node("EEVEE") if tree is not None else None
    if out is None:
        return SlotSurface(cull=cull, cull_shadow=cull_shadow)
    surface, volume = out.inputs["Surface"], out.inputs["Volume"]
    if _link(surface) is None and _link(volume) is not None:
        return SlotSurface(draw=False, shadow=False)  # volume only: no surface
    alpha = shader_alpha(surface)
    if alpha == "HOLDOUT":
        return SlotSurface(holdout=True, cull=cull, cull_shadow=cull_shadow)
    if not isinstance(alpha, Lin):
        alpha = Lin()
    lo, hi = _range(alpha)
    if hi >= 1.0 and lo >= 1.0:
        alpha = Lin()
    elif alpha.src is None:
        alpha = Lin(0.0, lo)
    draw = hi >= 1.0 / 32.0  # below the dither's first step nothing is drawn
    shadow_alpha = alpha if transparent_shadow else Lin()
    return SlotSurface(
        draw=draw,
        cull=cull,
        shadow=draw or not transparent_shadow,
        cull_shadow=cull_shadow,
        alpha=alpha,
        shadow_alpha=shadow_alpha,
    )


def view_layer_override(depsgraph: Any) -> Any:
    """The Material Override of the depsgraph's view layer (None: none)."""
    layer = getattr(depsgraph, "view_layer_eval", None) or getattr(depsgraph, "view_layer", None)
    return getattr(layer, "material_override", None)


def slot_materials(obj: Any, override: Any = None) -> list[Any]:
    """The material of each of the object's slots as EEVEE draws them: ``override`` (the view layer's
    Material Override) in place of every one, and as the one material of an object without slots.
    """
    slots = getattr(obj, "material_slots", None) or ()
    if override is None:
        return [slot.material for slot in slots]
    return [override] * max(len(slots), 1)


class SurfaceCache:
    """Material -> SlotSurface, read once per material (one cache per frame or depsgraph update).
    ``override``: the view layer's Material Override, drawn in place of every material.
    """

    def __init__(self, override: Any = None) -> None:
        self._by_material: dict[int, SlotSurface] = {}
        self._by_slots: dict[tuple, tuple[SlotSurface, ...]] = {}
        self.override = override

    def material(self, material: Any) -> SlotSurface:
        key = material.as_pointer() if material is not None else 0
        hit = self._by_material.get(key)
        if hit is None:
            hit = self._by_material[key] = material_surface(material)
        return hit

    def object_slots(self, obj: Any, mats: list[Any] | None = None) -> tuple[SlotSurface, ...]:
        """Per material slot (at least one) with the object's holdout and ray visibility applied: the
        same tuple for the objects of the same materials and flags (the drawer keys by its identity what
        it reads of an item's slots once a frame).  ``mats``: ``slot_materials(obj, self.override)``
        where the caller has it.
        """
        mats = slot_materials(obj, self.override) if mats is None else mats
        camera = bool(getattr(obj, "visible_camera", True))
        shadow = bool(getattr(obj, "visible_shadow", True))
        holdout = bool(getattr(obj, "is_holdout", False))
        key = (camera, shadow, holdout, *(m.as_pointer() if m is not None else 0 for m in mats))
        hit = self._by_slots.get(key)
        if hit is None:
            hit = self._by_slots[key] = self._object_slots(mats, camera, shadow, holdout)
        return hit

    def _object_slots(
        self, mats: list[Any], camera: bool, shadow: bool, holdout: bool
    ) -> tuple[SlotSurface, ...]:
        out = tuple(self.material(m) for m in mats) or (OPAQUE,)
        if camera and shadow and not holdout:
            return out
        return tuple(
            SlotSurface(
                draw=camera and (s.draw or holdout),
                holdout=s.holdout or holdout,
                cull=s.cull,
                shadow=shadow and s.shadow,
                cull_shadow=s.cull_shadow,
                alpha=s.alpha if not holdout else Lin(),
                shadow_alpha=s.shadow_alpha,
            )
            for s in out
        )


def texture_uv_map(slots: tuple[SlotSurface, ...]) -> str:
    """The UV map the object's alpha images read (the first slot's that names one)."""
    for s in slots:
        if s.uv_map:
            return s.uv_map
    return ""
