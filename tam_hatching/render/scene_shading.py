"""What a scene's materials and world give the scene tone model (scene_tone.py): albedo and world light.

Materials: the Surface shader of the output EEVEE draws, when it is a Principled BSDF (Base Color) or a
Diffuse BSDF (Color), or a Mix Shader of one of them with a Glossy BSDF (or nothing) by a constant factor:
its share of the colour.  The colour is a constant, an Image Texture or a Checker Texture (at UV,
generated or object coordinates, possibly through a Mapping node without rotation), possibly through a
Mix (Mix or Multiply) with a constant colour: then the texture is looked up per pixel, as the paper's tone
modulation.  Emission (a Principled BSDF's constant Emission Color x Strength, or an Emission shader) adds
its light.  No material: Blender's default grey 0.8.  Anything else: the material's viewport display
colour, with a note.

World: a Background (or Emission) whose Color is a constant (uniform light, colour x strength) or an
Environment Texture (its irradiance: spherical harmonics, bands 0-1, of a downsampled copy, cached per
image, turned by a Mapping node's rotation); any other node tree (a Sky Texture, gradients, mixes) as
Blender's renderer evaluated it before the frame (world_probe.py: its spherical harmonics and the sun EEVEE
extracts from it); not evaluated yet: the world's viewport colour, with a note.  No world: black, as EEVEE.

Reads bpy objects passed in (the maths is in core.irradiance; version differences in compat).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from .. import compat
from ..core import irradiance
from . import scene_tone, world_probe

DEFAULT_ALBEDO = (0.8, 0.8, 0.8)


@dataclass(frozen=True)
class Coords:
    """Where a texture is looked up: ``source * scale + offset``, the source being a UV map (z = 0), the
    generated coordinates or the object's own.
    """

    source: str = "UV"  # "UV", "Generated" or "Object"
    uv_map: str = ""  # for "UV"; "" = the active render map
    scale: tuple[float, float, float] = (1.0, 1.0, 1.0)
    offset: tuple[float, float, float] = (0.0, 0.0, 0.0)


UV = Coords("UV")
GENERATED = Coords("Generated")


@dataclass(frozen=True)
class Texture:
    """The base-colour texture looked up per pixel: an image, or a Checker Texture of scale ``checker``
    (its 1 and 0), at ``coords``; neither: none.
    """

    image: Any = None
    checker: float = 0.0  # a Checker Texture's scale (0: no checker)
    coords: Coords = UV

    def __bool__(self) -> bool:
        return self.image is not None or self.checker != 0.0


NO_TEXTURE = Texture()


@dataclass
class Albedo:
    """albedo = color * texture + add: the texture's value is an image's colour, or a checker's 1 and 0
    (with color = color1 - color2 and add = color2); without one, 1.
    """

    color: tuple[float, float, float] = DEFAULT_ALBEDO
    add: tuple[float, float, float] = (0.0, 0.0, 0.0)
    texture: Texture = NO_TEXTURE
    emission: tuple[float, float, float] = (0.0, 0.0, 0.0)  # light the surface gives off (scene-linear)
    # The share of the lamps' light the surface shows: a Principled BSDF's metal and glass show the world
    # they reflect or let through (their diffuse part gets the lamps' light; principled_lamp_share).
    lamp_share: float = 1.0
    note: str = ""
    missing: str = ""  # the name of a base-colour image without pixels (the display colour stands in)

    def tinted(self, k: np.ndarray, add: np.ndarray) -> Albedo:
        """The same texture, ``self * k + add``."""
        return replace(
            self, color=tuple(np.asarray(self.color) * k), add=tuple(np.asarray(self.add) * k + add)
        )


Vec3 = tuple[float, float, float]


def _vec3(v: Any) -> Vec3:
    x, y, z = (float(c) for c in v)
    return (x, y, z)


def _rgb(v: Any) -> tuple[float, float, float]:
    """The first three values of a colour, negative and non-finite ones as 0."""
    r, g, b = (max(x, 0.0) if np.isfinite(x) else 0.0 for x in (float(c) for c in tuple(v)[:3]))
    return (r, g, b)


def _active_output(tree: Any, kind: str) -> Any:
    """The output node EEVEE draws with, by Blender's own rule: an output for EEVEE before one for All
    (whichever is active), the active one among equals.  Files from 2.8x often keep the untargeted output
    of their Cycles shaders and add one for EEVEE; preferring the active one read the Cycles shaders.
    """
    out = tree.get_output_node("EEVEE")
    return out if out is not None and out.type == kind else None


def _link_from(socket: Any) -> tuple[Any, Any] | None:
    """(node, output socket) feeding an input, through reroutes; None if unlinked."""
    seen = 0
    while socket.is_linked and seen < 64:
        link = socket.links[0]
        if not link.is_valid or getattr(link, "is_muted", False):
            return None
        node, out = link.from_node, link.from_socket
        if node.type == "REROUTE":
            socket = node.inputs[0]
            seen += 1
            continue
        return node, out
    return None


def _input(node: Any, *names: str) -> Any:
    for name in names:
        s = node.inputs.get(name)
        if s is not None:
            return s
    return None


def _coords(node: Any) -> Coords | None:
    """The coordinates a texture node's Vector input gets (unlinked: generated); None: not readable."""
    vec = _input(node, "Vector")
    src = _link_from(vec) if vec is not None else None
    if src is None:
        return GENERATED
    return _coords_from(*src)


def _coords_from(n: Any, out: Any, depth: int = 0) -> Coords | None:
    if n.type == "UVMAP":
        return Coords("UV", n.uv_map)
    if (
        n.type == "TEX_COORD"
        and out.name in ("UV", "Generated", "Object")
        and getattr(n, "object", None) is None
    ):
        return Coords(out.name)
    if n.type != "MAPPING" or depth > 4 or n.vector_type not in ("POINT", "TEXTURE"):
        return None
    loc, rot, scale, vec = (_input(n, k) for k in ("Location", "Rotation", "Scale", "Vector"))
    if any(x is None or x.is_linked for x in (loc, rot, scale)) or any(
        abs(a) > 1e-9 for a in rot.default_value
    ):
        return None
    src = _link_from(vec) if vec is not None else None
    inner = _coords_from(*src, depth + 1) if src is not None else None
    k, t = np.asarray(scale.default_value, np.float64), np.asarray(loc.default_value, np.float64)
    if inner is None or np.any(np.abs(k) < 1e-9):
        return None
    if n.vector_type == "TEXTURE":  # the inverse: (v - location) / scale
        k, t = 1.0 / k, -t / k
    k2 = np.asarray(inner.scale) * k
    t2 = np.asarray(inner.offset) * k + t
    return replace(inner, scale=_vec3(k2), offset=_vec3(t2))


def _image_source(node: Any) -> Albedo | None:
    """An Image Texture node as an albedo image; None: not readable."""
    img = node.image
    if img is None:
        return None
    vec = _input(node, "Vector")
    coords = _coords(node) if vec is not None and vec.is_linked else UV  # unlinked: UV
    return None if coords is None else Albedo((1.0, 1.0, 1.0), texture=Texture(img, coords=coords))


def _checker_source(node: Any, out: Any) -> Albedo | None:
    """A Checker Texture node (colours and scale unlinked) as a pattern of 1 and 0; None: not readable."""
    c1, c2, scale = _input(node, "Color1"), _input(node, "Color2"), _input(node, "Scale")
    coords = _coords(node)
    if coords is None or any(x is None or x.is_linked for x in (c1, c2, scale)):
        return None
    k = float(scale.default_value)
    if not np.isfinite(k) or abs(k) < 1e-9:
        return None
    if out.identifier == "Fac":  # its name reads "Factor" in Blender 5.3
        a, b = np.ones(3), np.zeros(3)
    else:
        a, b = np.asarray(_rgb(c1.default_value)), np.asarray(_rgb(c2.default_value))
    return Albedo(_vec3(a - b), _vec3(b), texture=Texture(checker=k, coords=coords))


def _mix_parts(node: Any) -> tuple[float, Any, Any, str] | None:
    """(factor, input A, input B, blend) of a colour Mix node; None if not one or its factor is linked."""
    if node.type == "MIX" and getattr(node, "data_type", "") == "RGBA":
        fac, a, b = node.inputs.get("Factor"), None, None
        for s in node.inputs:
            if s.identifier == "Factor_Float":
                fac = s
            elif s.identifier == "A_Color":
                a = s
            elif s.identifier == "B_Color":
                b = s
    elif node.type == "MIX_RGB":
        fac, a, b = _input(node, "Fac"), _input(node, "Color1"), _input(node, "Color2")
    else:
        return None
    if fac is None or a is None or b is None or fac.is_linked:
        return None
    return float(fac.default_value), a, b, node.blend_type


def _color_source(socket: Any, depth: int = 0) -> Albedo | None:
    """A colour input as an Albedo (constant, image, image mixed with a constant); None: not readable."""
    src = _link_from(socket)
    if src is None:
        return Albedo(_rgb(socket.default_value))
    node, out = src
    if node.type == "RGB":
        return Albedo(_rgb(out.default_value))
    if node.type == "TEX_IMAGE" and out.name == "Color":
        return _image_source(node)
    if node.type == "TEX_CHECKER":
        return _checker_source(node, out)
    parts = _mix_parts(node) if depth < 4 else None
    if parts is None:
        return None
    f, a_in, b_in, blend = parts
    a, b = _color_source(a_in, depth + 1), _color_source(b_in, depth + 1)
    if a is None or b is None or (a.texture and b.texture):
        return None
    tex, const = (a, b) if not b.texture else (b, a)
    k = np.asarray(const.color)
    if blend == "MULTIPLY":
        # lerp(A, A * B, f): the textured side times (1 - f + f * constant).
        return tex.tinted(1.0 - f + f * k, np.zeros(3))
    if blend == "MIX":
        w_tex = 1.0 - f if tex is a else f
        return tex.tinted(np.full(3, w_tex), k * (1.0 - w_tex))
    return None


def image_usable(img: Any) -> bool:
    """The image has pixels (a missing file loads as 0 x 0)."""
    try:
        return img is not None and img.size[0] > 0 and img.size[1] > 0
    except (AttributeError, RuntimeError, ReferenceError):
        return False


# Shaders without a diffuse part: mixed with a diffuse one, the mix shows the diffuse one's share of its
# colour (their highlights and reflections are left out of the tone).
_NO_DIFFUSE = {"BSDF_GLOSSY", "BSDF_ANISOTROPIC"}
_DIFFUSE = {"BSDF_PRINCIPLED", "BSDF_DIFFUSE"}


def _diffuse_share(mix: Any) -> tuple[Any, float] | None:
    """(the diffuse shader, its weight) of a Mix Shader, by a constant factor, of a Principled or Diffuse
    BSDF and a shader without a diffuse part (or nothing); None for any other mix.
    """
    fac = mix.inputs[0]
    if fac.is_linked or not np.isfinite(fac.default_value):
        return None
    f = min(max(float(fac.default_value), 0.0), 1.0)
    diffuse: list[tuple[Any, float]] = []
    others: list[tuple[Any, float]] = []
    for socket, weight in ((mix.inputs[1], 1.0 - f), (mix.inputs[2], f)):
        src = _link_from(socket)
        if src is not None:
            (diffuse if src[0].type in _DIFFUSE else others).append((src[0], weight))
    if len(diffuse) != 1 or any(n.type not in _NO_DIFFUSE for n, _ in others):
        return None
    return diffuse[0]


def material_albedo(mat: Any) -> Albedo:
    """What a material gives the scene tone model (see the module docs)."""
    if mat is None:
        return Albedo()
    fallback = Albedo(_rgb(mat.diffuse_color))
    tree = mat.node_tree
    if tree is None or not compat.uses_node_tree(mat):
        return fallback
    out = _active_output(tree, "OUTPUT_MATERIAL")
    surf = _input(out, "Surface") if out is not None else None
    src = _link_from(surf) if surf is not None else None
    if src is None:
        return Albedo((0.0, 0.0, 0.0))  # no surface shader: EEVEE draws it black
    node = src[0]
    if node.type == "EMISSION":
        emission = _emission(node, ("Color",), "Strength")
        if emission is None:
            fallback.note = f"material '{mat.name}': emission not read, its viewport display colour is used"
            return fallback
        return Albedo((0.0, 0.0, 0.0), emission=emission)
    weight = 1.0
    if node.type == "MIX_SHADER":
        share = _diffuse_share(node)
        if share is not None:
            node, weight = share
    socket = None
    if node.type == "BSDF_PRINCIPLED":
        socket = _input(node, "Base Color")
    elif node.type == "BSDF_DIFFUSE":
        socket = _input(node, "Color")
    result = _color_source(socket) if socket is not None else None
    if result is None:
        fallback.note = f"material '{mat.name}': node tree not read, its viewport display colour is used"
        return fallback
    image = result.texture.image
    if image is not None and not image_usable(image):
        fallback.note = (
            f"material '{mat.name}': image '{image.name}' has no pixels (missing file?), "
            "its viewport display colour is used"
        )
        fallback.missing = image.name
        return fallback
    if node.type == "BSDF_PRINCIPLED":
        result.lamp_share = principled_lamp_share(node)
        emission = _emission(node, ("Emission Color", "Emission"), "Emission Strength")
        if emission is None:
            result.note = f"material '{mat.name}': emission not read (a texture?), left out"
        else:
            result.emission = emission
    if weight != 1.0:
        emission = _vec3(np.asarray(result.emission) * weight)
        result = result.tinted(np.full(3, weight), np.zeros(3))
        result.emission = emission
    return result


def _constant(node: Any, *names: str, default: float = 0.0) -> float:
    """A float input's value in [0, 1] where it is not linked (``default`` where it is, or missing)."""
    sock = _input(node, *names)
    if sock is None or sock.is_linked:
        return default
    value = float(sock.default_value)
    return float(np.clip(value, 0.0, 1.0)) if np.isfinite(value) else default


def principled_lamp_share(node: Any) -> float:
    """The share of the lamps' light a Principled BSDF's surface shows, as a diffuse surface would:
    (1 - metallic) x (1 - transmission) for its diffuse part, plus metallic x roughness^2.  EEVEE shows
    glass as the world it lets through and a metal as the world it reflects (with a uniform world, base
    colour x the world's light, as a diffuse surface lit by the world alone), plus the lamps' glossy lobe,
    which spreads over more of a rougher metal.  Measured on a sphere under a sun and a grey world (AgX),
    mean display luminance against EEVEE's: metal at roughness 0.5 0.591 against 0.589 (0.687 with the
    lamps' full share), at 0.9 0.668 against 0.641, half metal 0.647 against 0.652, glass 0.520 against
    0.521.  Coat, sheen, specular and subsurface moved EEVEE's tone there by 0.006 or less: not read.
    Linked factors count as 0 (roughness as 0.5).
    """
    metallic = _constant(node, "Metallic")
    transmission = _constant(node, "Transmission Weight", "Transmission")
    rough = _constant(node, "Roughness", default=0.5)
    return (1.0 - metallic) * (1.0 - transmission) + metallic * rough**2


def _emission(node: Any, color_names: tuple[str, ...], strength_name: str) -> Vec3 | None:
    """Colour x strength of an emission (both constants); None: not readable."""
    color, strength = _input(node, *color_names), _input(node, strength_name)
    if color is None or strength is None:
        return (0.0, 0.0, 0.0)
    k = float(strength.default_value) if not strength.is_linked else float("nan")
    if not strength.is_linked and k == 0.0:
        return (0.0, 0.0, 0.0)
    if color.is_linked or not np.isfinite(k):
        return None
    return _vec3(np.asarray(_rgb(color.default_value)) * max(k, 0.0))


# --- world ---------------------------------------------------------------------------------------------


@dataclass
class WorldLight:
    coeffs: np.ndarray = field(default_factory=lambda: np.zeros((9, 3)))  # diffuse SH (core.irradiance)
    note: str = ""
    sun: Any = None  # scene_tone.SceneLight: the sun EEVEE takes out of a bright world (world_probe.py)
    probed: bool = False  # the node tree needs Blender's evaluation (world_probe.py), done or not

    @property
    def is_black(self) -> bool:
        return not np.any(self.coeffs[0] > 0.0)


_ENV_CACHE: dict[tuple, np.ndarray] = {}


def _srgb_decode(c: np.ndarray) -> np.ndarray:
    return np.where(c <= 0.04045, c / 12.92, np.power((np.clip(c, 0.0, None) + 0.055) / 1.055, 2.4))


def environment_coefficients(img: Any) -> np.ndarray:
    """Diffuse SH coefficients of an equirectangular image (cached per image and size)."""
    w, h = int(img.size[0]), int(img.size[1])
    key = (img.name_full, w, h, img.filepath, bool(getattr(img, "is_dirty", False)))
    hit = _ENV_CACHE.get(key)
    if hit is not None:
        return hit
    px = np.empty(w * h * img.channels, np.float32)
    img.pixels.foreach_get(px)
    px = px.reshape(h, w, img.channels)
    if img.channels < 3:
        px = np.repeat(px[..., :1], 3, axis=2)
    small = irradiance.downsample(px[..., :3], 64)
    if not img.is_float and img.colorspace_settings.name in ("sRGB", "sRGB 2.1"):
        small = _srgb_decode(small)
    # Bands 0-1, as EEVEE's world diffuse light: with band 2 the side facing away from a bright
    # environment came out darker than EEVEE shows it (measured in tests/render/test_scene_tone.py).
    coeffs = irradiance.diffuse_coefficients(irradiance.sh_project(small), bands=1)
    if len(_ENV_CACHE) > 8:
        _ENV_CACHE.clear()
    _ENV_CACHE[key] = coeffs
    return coeffs


def _mapping_rotation(node: Any, out: Any) -> np.ndarray | None:
    """The rotation a direction goes through before an environment lookup: identity from Texture
    Coordinate (Generated, Object), a Mapping node's rotation (its location and scale are left out);
    None for anything else.
    """
    if node.type == "TEX_COORD" and out.name in ("Generated", "Object", "Normal"):
        return np.identity(3)
    if node.type != "MAPPING" or node.vector_type not in ("POINT", "VECTOR", "TEXTURE"):
        return None
    rot = _input(node, "Rotation")
    if rot is None or rot.is_linked:
        return None
    vin = _input(node, "Vector")
    src = _link_from(vin) if vin is not None else None
    inner = np.identity(3) if src is None else _mapping_rotation(*src)
    if inner is None:
        return None
    r = irradiance.euler_xyz(*(float(a) for a in rot.default_value))
    return (r.T if node.vector_type == "TEXTURE" else r) @ inner


def drawn_world(scene: Any, view_layer: Any = None) -> Any:
    """The world EEVEE lights a view layer with: its World Override (View Layer Properties > Override),
    else the scene's world.
    """
    override = getattr(view_layer, "world_override", None) if view_layer is not None else None
    return override if override is not None else scene.world


def scene_worlds(scene: Any) -> list[Any]:
    """The worlds a render of the scene lights with: the scene's and its view layers' World Overrides."""
    worlds = [scene.world] if scene.world is not None else []
    for layer in getattr(scene, "view_layers", ()):
        w = getattr(layer, "world_override", None)
        if w is not None and all(w != other for other in worlds):
            worlds.append(w)
    return worlds


def world_light(world: Any, evaluate: bool = False) -> WorldLight:
    """The world's diffuse light (see the module docs).  ``evaluate``: render a world that needs it now,
    if it is not cached (world_probe.ensure: the main thread, outside a render).
    """
    if world is None:
        return WorldLight()
    fallback = WorldLight(irradiance.uniform_coefficients(_rgb(world.color)))
    tree = world.node_tree
    if tree is None or not compat.uses_node_tree(world):
        return fallback
    out = _active_output(tree, "OUTPUT_WORLD")
    surf = _input(out, "Surface") if out is not None else None
    src = _link_from(surf) if surf is not None else None
    if src is None:
        return WorldLight()
    node = src[0]
    color, strength = _input(node, "Color"), _input(node, "Strength")
    if node.type not in ("BACKGROUND", "EMISSION") or color is None or strength is None or strength.is_linked:
        return _evaluated(world, fallback, evaluate)
    k = max(float(strength.default_value), 0.0) if np.isfinite(strength.default_value) else 0.0
    csrc = _link_from(color)
    if csrc is None:
        return WorldLight(irradiance.uniform_coefficients(np.asarray(_rgb(color.default_value)) * k))
    cnode, cout = csrc
    if cnode.type == "RGB":
        return WorldLight(irradiance.uniform_coefficients(np.asarray(_rgb(cout.default_value)) * k))
    if cnode.type == "TEX_ENVIRONMENT" and image_usable(cnode.image):
        note = ""
        vec = _input(cnode, "Vector")
        vsrc = _link_from(vec) if vec is not None else None
        rotation = np.identity(3)
        if vsrc is not None:
            m = _mapping_rotation(vsrc[0], vsrc[1])
            if m is None:
                note = f"world '{world.name}': the environment's mapping is ignored"
            else:
                rotation = m
        try:
            coeffs = irradiance.rotate_bands01(environment_coefficients(cnode.image), rotation)
            return WorldLight(coeffs * k, note)
        except (RuntimeError, ValueError, AttributeError) as e:
            fallback.note = f"world '{world.name}': environment image not read ({e})"
            return fallback
    return _evaluated(world, fallback, evaluate)


def _evaluated(world: Any, fallback: WorldLight, evaluate: bool) -> WorldLight:
    """A world the node reading above does not cover, as Blender's renderer evaluated it (world_probe.py,
    before the frame); the fallback, with a note, when it has not been.
    """
    if evaluate:
        world_probe.ensure(world)
    ev, why = world_probe.cached(world)
    if ev is None:
        fallback.note = f"world '{world.name}': {why}, its viewport colour lights the scene"
        fallback.probed = True
        return fallback
    sun = None
    peak = float(np.max(ev.sun))
    if peak > 0.0:
        toward = np.asarray(ev.sun_direction, dtype=np.float64)
        sun = scene_tone.SceneLight(
            "SUN",
            (0.0, 0.0, 0.0),
            _vec3(-toward),
            scene_tone.scene_strength("SUN", peak),
            use_shadow=ev.sun_shadow,
            name=f"{world.name} (sun)",
            color=_vec3(np.asarray(ev.sun) / peak),
        )
    return WorldLight(np.array(ev.coeffs, dtype=np.float64), sun=sun, probed=True)


# --- missing images, for the render panel -----------------------------------------------------------


def _world_images(world: Any) -> list[Any]:
    tree = getattr(world, "node_tree", None) if world is not None else None
    if tree is None or not compat.uses_node_tree(world):
        return []
    return [n.image for n in tree.nodes if n.type in ("TEX_ENVIRONMENT", "TEX_IMAGE") and n.image is not None]


def missing_images(scene: Any, objects: Any) -> list[str]:
    """What the tone reads from a missing image (a file that is gone loads without pixels), one line
    each: a material's base-colour image, an object's modulation image, the world's.  ``objects``: the
    view layer's objects (those drawn).  The render panel shows these; the log has them too.
    """
    notes: list[str] = []
    seen: set[str] = set()
    for ob in objects:
        if ob.type not in ("MESH", "CURVE", "SURFACE", "META", "FONT"):
            continue
        mod = getattr(getattr(ob, "tam_hatching", None), "modulation_image", None)
        if mod is not None and not image_usable(mod) and f"mod {ob.name}" not in seen:
            seen.add(f"mod {ob.name}")
            notes.append(f"Object '{ob.name}': modulation image '{mod.name}' is missing, not applied")
        for slot in getattr(ob, "material_slots", ()):
            mat = slot.material
            if mat is None or mat.name in seen:
                continue
            seen.add(mat.name)
            missing = material_albedo(mat).missing
            if missing:
                notes.append(
                    f"Material '{mat.name}': image '{missing}' is missing, its display colour is drawn"
                )
    world = scene.world
    for img in _world_images(world):
        if not image_usable(img):
            notes.append(
                f"World '{world.name}': image '{img.name}' is missing, it lights as magenta (as EEVEE)"
            )
            break
    return notes
