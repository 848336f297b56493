"""Scene lights, world and materials -> hatching tone.

Two models (``scene.tam_hatching.tone_from``), identical in numpy here and in GLSL (``glsl/lib_tone.glsl``):

Scene Lighting (default): darkness = 1 - the display luma that the scene's own EEVEE render would show for
diffuse shading:

    E = sum over lights of colour * e_light * shadow + world(N) + ambient        (scene-linear, per RGB)
    darkness = tone_curve(1 - luma(display(albedo * E)))

with ``display`` the scene's measured view transform (color_management.py) and e_light what a white
Lambertian surface shows under the light, as EEVEE (calibrated against EEVEE renders in the tests):
- sun of strength S at incidence theta: S cos(theta) / pi;
- point or spot of power P at distance r: P cos(theta) / (4 pi^2 (r^2 + R^2)) (R: the light's radius when
  Soft Falloff is on, else 0); spots times Blender's cone mask
  smoothstep(0, 1, (cos a - cos(size/2)) / ((1 - cos(size/2)) * blend));
- area light of power P, area A: P / (pi A) times the form factor of its rectangle (disks and ellipses as
  the rectangle of the same area), so P cos cos / (pi^2 r^2) when small;
- colour: light colour (or blackbody temperature) x Diffuse factor x 2^exposure; world: the irradiance of
  a uniform colour, an environment image or any world Cycles renders (spherical harmonics, scene_shading.py
  and world_probe.py; a bright world's sun as a SUN light, as EEVEE extracts it).
The shader takes shaders.MAX_LIGHTS lights: beyond, split_lights keeps the strongest at the scene's centre
and merge_lights adds each other one to the nearest kept light of its type (folded_coefficients: ambient).
albedo: the material's base colour (and image), 0.8 grey without a material (material_albedo.py).

Simple N.L (the original model):

    I = clamp(ambient + sum over lights of clamp(N.L, 0, 1) * E_light * shadow, 0, 1) * modulation
    darkness = tone_curve(1 - I)

so with the defaults a surface lit at angle theta by one sun of strength 1 gets darkness 1 - cos(theta).
E_light there: sun energy; point and spot energy / (4 pi r^2); area energy cos(a_emit) / (pi r^2), times
the luminance of the light colour.

tone_curve (gamma, contrast, offset) is identity by default; light scale multiplies every light.
With no light and no world light, a headlight along the camera's view stands in.

Pure math here has no bpy import; ``lights_from_depsgraph`` reads bpy objects passed in.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, overload

import numpy as np

from ..core import irradiance

LIGHT_TYPES = {"SUN": 0, "POINT": 1, "SPOT": 2, "AREA": 3}
REC709 = (0.2126, 0.7152, 0.0722)
TONE_MODES = {"SIMPLE": 0.0, "SCENE": 1.0}
LIGHT_ROWS = 24  # floats per light in the uniform buffer (see pack_lights)


@dataclass(frozen=True)
class LightLinks:
    """The objects a light reaches (its receiver collection) or that block it (its blocker collection),
    as Blender's light and shadow linking reads a linking collection: with objects included, those only;
    the excluded never.  Objects by ``name_full``.
    """

    include: frozenset[str]
    exclude: frozenset[str]

    def admits(self, name: str) -> bool:
        return name not in self.exclude and (not self.include or name in self.include)


def linking_of(collection: Any) -> LightLinks | None:
    """The LightLinks of a linking collection (None: none set, every object admitted).  A child
    collection's state holds for every object in it.
    """
    if collection is None:
        return None
    sets: dict[str, set[str]] = {"INCLUDE": set(), "EXCLUDE": set()}
    for ob, entry in zip(collection.objects, collection.collection_objects, strict=False):
        sets[entry.light_linking.link_state].add(ob.name_full)
    for child, entry in zip(collection.children, collection.collection_children, strict=False):
        sets[entry.light_linking.link_state].update(ob.name_full for ob in child.all_objects)
    return LightLinks(frozenset(sets["INCLUDE"]), frozenset(sets["EXCLUDE"]))


@dataclass
class SceneLight:
    type: str  # SUN, POINT, SPOT, AREA
    position: tuple[float, float, float]
    direction: tuple[float, float, float]  # unit: the direction the light shines along (its -Z axis)
    strength: float  # E for a sun; E * r^2 for the others (see module docs)
    spot_cos: float = -1.0  # cos(spot_size / 2)
    spot_inv_blend: float = 1e6  # 1 / ((1 - spot_cos) * spot_blend)
    is_key: bool = False  # has a shadow map (light_split puts it in the second column)
    use_shadow: bool = True
    name: str = ""
    color: tuple[float, float, float] = (1.0, 1.0, 1.0)  # scene model: RGB factor (simple model: 1)
    soft_r2: float = 0.0  # scene model, point and spot: radius^2 of the soft falloff
    axis_x: tuple[float, float, float] = (0.0, 0.0, 0.0)  # area: the light's X axis times half its size
    axis_y: tuple[float, float, float] = (0.0, 0.0, 0.0)  # area: Y axis times half its size
    receivers: LightLinks | None = None  # light linking: the objects it lights (None: all)
    blockers: LightLinks | None = None  # shadow linking: the objects that cast its shadow (None: all)


def normalized_strength(kind: str, energy: float, color: tuple[float, float, float] = (1, 1, 1)) -> float:
    """E (sun) or E * r^2 (the others) of a Blender light, in units of full light.  See module docs."""
    lum = float(np.dot(REC709, color))
    if kind == "SUN":
        return energy * lum
    if kind in ("POINT", "SPOT"):
        return energy / (4.0 * math.pi) * lum
    if kind == "AREA":
        return energy / math.pi * lum
    raise ValueError(f"unknown light type {kind!r}")


def scene_strength(kind: str, energy: float, area: float = 1.0) -> float:
    """e_light factor of the scene model (what a white surface shows: see module docs), before colour."""
    if kind == "SUN":
        return energy / math.pi
    if kind in ("POINT", "SPOT"):
        return energy / (4.0 * math.pi**2)
    if kind == "AREA":
        return energy / (math.pi * max(area, 1e-12))
    raise ValueError(f"unknown light type {kind!r}")


def spot_params(spot_size: float, spot_blend: float) -> tuple[float, float]:
    c = math.cos(spot_size / 2.0)
    width = (1.0 - c) * spot_blend
    return c, 1.0 / max(width, 1e-6)


def headlight(camera_dir: tuple[float, float, float]) -> SceneLight:
    """A light along the camera's view: full light in the simple model; in the scene model a white
    surface facing it shows 1.0 (a sun of strength pi).
    """
    d = np.asarray(camera_dir, dtype=np.float64)
    d = d / max(float(np.linalg.norm(d)), 1e-12)
    return SceneLight("SUN", (0.0, 0.0, 0.0), tuple(d), 1.0, name="headlight", use_shadow=False)


def light_at(li: SceneLight, center: tuple[float, float, float] = (0, 0, 0)) -> float:
    """How strong a light is at ``center`` (facing it, shadows and spot cones aside): what ranks lights."""
    e = li.strength
    if li.type != "SUN":
        r2 = max(float(np.sum((np.asarray(li.position) - np.asarray(center)) ** 2)), 1e-8)
        e = li.strength / r2
        if li.type == "AREA" and any(li.axis_x):  # scene model: strength is per unit area
            e *= 4.0 * float(np.linalg.norm(li.axis_x) * np.linalg.norm(li.axis_y)) / math.pi
    return e * max(li.color)


def choose_shadow_lights(
    lights: list[SceneLight], center: tuple[float, float, float] = (0, 0, 0), limit: int = 4
) -> list[int]:
    """Indices (in light order) of the lights that get a shadow map: the ``limit`` strongest at ``center``
    among those with shadows on.
    """
    scored = [
        (-light_at(li, center), i) for i, li in enumerate(lights) if li.use_shadow and li.strength > 0.0
    ]
    return sorted(i for _, i in sorted(scored)[:limit])


def split_lights(
    lights: list[SceneLight], center: tuple[float, float, float], limit: int
) -> tuple[list[SceneLight], list[SceneLight]]:
    """(the ``limit`` strongest lights at ``center``, in their order; the others): the shader takes
    ``limit`` lights, the rest become ambient light (``folded_coefficients``).
    """
    if len(lights) <= limit:
        return list(lights), []
    ranked = sorted(range(len(lights)), key=lambda i: (-light_at(lights[i], center), i))
    kept = set(ranked[:limit])
    return [li for i, li in enumerate(lights) if i in kept], [
        li for i, li in enumerate(lights) if i not in kept
    ]


def _area(li: SceneLight) -> float:
    return 4.0 * float(np.linalg.norm(li.axis_x) * np.linalg.norm(li.axis_y)) if any(li.axis_x) else 1.0


def merge_lights(kept: list[SceneLight], rest: list[SceneLight]) -> tuple[list[SceneLight], list[SceneLight]]:
    """Each light of ``rest`` added to the nearest kept light of its type (suns: the nearest direction),
    its power and colour summed there, so it still lights the side it lit; (the kept lights, merged
    copies; the lights with no kept light of their type, for ``folded_coefficients``).
    """
    out = [SceneLight(**li.__dict__) for li in kept]
    left: list[SceneLight] = []
    for li in rest:
        same = [k for k in out if k.type == li.type]
        if not same:
            left.append(li)
            continue
        if li.type == "SUN":
            k = max(same, key=lambda o: float(np.dot(o.direction, li.direction)))
        else:
            k = min(
                same, key=lambda o: float(np.sum((np.asarray(o.position) - np.asarray(li.position)) ** 2))
            )
        # Power in the kept light's units (an area light's strength is per unit of its area).
        add = li.strength * _area(li) / _area(k) if li.type == "AREA" else li.strength
        ca, cb = np.asarray(k.color) * k.strength, np.asarray(li.color) * add
        total = k.strength + add
        if total <= 0.0:
            continue
        if li.type == "SUN":  # the direction between the two, by their strength
            d = np.asarray(k.direction) * k.strength + np.asarray(li.direction) * add
            k.direction = _unit(d, k.direction)
        k.color = (float((ca + cb)[0] / total), float((ca + cb)[1] / total), float((ca + cb)[2] / total))
        k.strength = total
    return out, left


def _unit(v: np.ndarray, default: tuple[float, float, float]) -> tuple[float, float, float]:
    n = float(np.linalg.norm(v))
    if n <= 1e-12:
        return default
    return (float(v[0] / n), float(v[1] / n), float(v[2] / n))


def folded_coefficients(lights: list[SceneLight], center: tuple[float, float, float]) -> np.ndarray:
    """(9, 3) diffuse SH (bands 0-1, as the world's) of lights seen from ``center``: each a distant light
    from its direction there, as strong as it lights a white surface at ``center`` facing it.  A light far
    off the centre is then approximate; shadows and spot cones of folded lights are left out.
    """
    c = np.asarray(center, dtype=np.float64)
    out = np.zeros((9, 3))
    for li in lights:
        if li.type == "SUN":
            toward = -np.asarray(li.direction, dtype=np.float64)
            shown = li.strength * np.asarray(li.color)
        else:
            d = np.asarray(li.position, dtype=np.float64) - c
            toward = d / max(float(np.linalg.norm(d)), 1e-9)
            one = SceneLight(**{**li.__dict__, "is_key": False, "spot_cos": -1.0, "spot_inv_blend": 1e6})
            shown = scene_light_rgb(toward[None], c[None], [one])[0].sum(axis=0)
        # A delta of irradiance pi * shown along ``toward``, projected and convolved as the world is.
        radiance = (math.pi * shown)[None, :] * irradiance.sh_basis(toward)[:, None]
        out += irradiance.diffuse_coefficients(radiance, bands=1)
    return out


def pack_lights(lights: list[SceneLight]) -> np.ndarray:
    """(n, 24) float32 rows for the SceneData uniform buffer: pos+type, dir+strength, spot (cos, 1/blend,
    key, soft radius^2), colour, area X axis, area Y axis.
    """
    rows = np.zeros((len(lights), LIGHT_ROWS), dtype=np.float32)
    for i, li in enumerate(lights):
        rows[i, 0:3] = li.position
        rows[i, 3] = LIGHT_TYPES[li.type]
        rows[i, 4:7] = li.direction
        rows[i, 7] = li.strength
        rows[i, 8] = li.spot_cos
        rows[i, 9] = li.spot_inv_blend
        rows[i, 10] = 1.0 if li.is_key else 0.0
        rows[i, 11] = li.soft_r2
        rows[i, 12:15] = li.color
        rows[i, 16:19] = li.axis_x
        rows[i, 20:23] = li.axis_y
    return rows


def _smoothstep(x: np.ndarray) -> np.ndarray:
    t = np.clip(x, 0.0, 1.0)
    return t * t * (3.0 - 2.0 * t)


def light_split(normals: np.ndarray, positions: np.ndarray, lights: list[SceneLight]) -> np.ndarray:
    """(n, 2): irradiance from the non-key lights and from the key light, per point (numpy reference)."""
    normals = np.asarray(normals, dtype=np.float64).reshape(-1, 3)
    positions = np.asarray(positions, dtype=np.float64).reshape(-1, 3)
    out = np.zeros((len(normals), 2))
    for li in lights:
        ld = np.asarray(li.direction, dtype=np.float64)
        if li.type == "SUN":
            L = np.broadcast_to(-ld, normals.shape)
            E = np.full(len(normals), li.strength)
        else:
            d = np.asarray(li.position, dtype=np.float64) - positions
            r2 = np.maximum(np.sum(d * d, axis=1), 1e-8)
            L = d / np.sqrt(r2)[:, None]
            E = li.strength / r2
            c = np.sum(-L * ld, axis=1)
            if li.type == "SPOT":
                E = E * _smoothstep((c - li.spot_cos) * li.spot_inv_blend)
            elif li.type == "AREA":
                E = E * np.maximum(c, 0.0)
        e = np.clip(np.sum(normals * L, axis=1), 0.0, 1.0) * E
        out[:, 1 if li.is_key else 0] += e
    return out


@overload
def tone_curve(
    darkness: np.ndarray, gamma: float = ..., contrast: float = ..., offset: float = ...
) -> np.ndarray: ...
@overload
def tone_curve(darkness: float, gamma: float = ..., contrast: float = ..., offset: float = ...) -> float: ...
def tone_curve(
    darkness: np.ndarray | float, gamma: float = 1.0, contrast: float = 1.0, offset: float = 0.0
) -> np.ndarray | float:
    """The per-object tone curve applied to darkness 1 - I (identity with the defaults)."""
    intensity = 1.0 - np.asarray(darkness, dtype=np.float64)
    d = 1.0 - np.power(np.clip(intensity, 0.0, 1.0), gamma)
    return np.clip((d - 0.5) * contrast + 0.5 + offset, 0.0, 1.0)


def darkness_from_light(
    light: np.ndarray,
    shadow: np.ndarray | float = 1.0,
    modulation: np.ndarray | float = 1.0,
    gamma: float = 1.0,
    contrast: float = 1.0,
    offset: float = 0.0,
    ambient: float = 0.0,
) -> np.ndarray:
    light = np.asarray(light, dtype=np.float64).reshape(-1, 2)
    intensity = np.clip(ambient + light[:, 0] + light[:, 1] * shadow, 0.0, 1.0) * modulation
    return tone_curve(1.0 - intensity, gamma, contrast, offset)


def sun_darkness(theta: float) -> float:
    """Darkness of a surface lit by one sun of strength 1 at angle theta (radians), default settings."""
    return 1.0 - max(math.cos(theta), 0.0)


def sun_angle_for_darkness(d: float) -> float:
    """Inverse of ``sun_darkness``: the incidence angle (radians) that gives darkness d in [0, 1]."""
    return math.acos(min(max(1.0 - d, 0.0), 1.0))


def rect_form_factor(
    normals: np.ndarray, positions: np.ndarray, center: np.ndarray, ax: np.ndarray, ay: np.ndarray
) -> np.ndarray:
    """(n,) form factor from points (normal, position) to the rectangle center +- ax +- ay (Lambert's
    polygon formula, clamped at 0; the rectangle seen from its -Z side, where cross(ax, ay) is +Z).
    """
    corners = [center - ax - ay, center + ax - ay, center + ax + ay, center - ax + ay]
    v = [c[None, :] - positions for c in corners]
    v = [x / np.maximum(np.linalg.norm(x, axis=1, keepdims=True), 1e-12) for x in v]
    total = np.zeros(len(positions))
    for i in range(4):
        a, b = v[i], v[(i + 1) % 4]
        c = np.cross(a, b)
        ln = np.linalg.norm(c, axis=1)
        theta = np.arccos(np.clip(np.sum(a * b, axis=1), -1.0, 1.0))
        total += np.where(ln > 1e-9, theta * np.sum(c * normals, axis=1) / np.maximum(ln, 1e-12), 0.0)
    return np.maximum(total, 0.0) / (2.0 * math.pi)


def scene_light_rgb(normals: np.ndarray, positions: np.ndarray, lights: list[SceneLight]) -> np.ndarray:
    """(n, 2, 3): scene-model light (what a white surface shows, RGB) from the non-key lights and from the
    key light, per point (numpy reference of the shader's lights_at).
    """
    normals = np.asarray(normals, dtype=np.float64).reshape(-1, 3)
    positions = np.asarray(positions, dtype=np.float64).reshape(-1, 3)
    out = np.zeros((len(normals), 2, 3))
    for li in lights:
        ld = np.asarray(li.direction, dtype=np.float64)
        if li.type == "SUN":
            e = np.clip(normals @ -ld, 0.0, None) * li.strength
        elif li.type == "AREA":
            p = np.asarray(li.position, dtype=np.float64)
            front = (positions - p) @ ld > 0.0
            f = rect_form_factor(normals, positions, p, np.asarray(li.axis_x), np.asarray(li.axis_y))
            e = np.where(front, f, 0.0) * li.strength
        else:
            d = np.asarray(li.position, dtype=np.float64) - positions
            r2 = np.maximum(np.sum(d * d, axis=1), 1e-8)
            L = d / np.sqrt(r2)[:, None]
            e = li.strength / (r2 + li.soft_r2)
            if li.type == "SPOT":
                e = e * _smoothstep((np.sum(-L * ld, axis=1) - li.spot_cos) * li.spot_inv_blend)
            e = np.clip(np.sum(normals * L, axis=1), 0.0, 1.0) * e
        out[:, 1 if li.is_key else 0] += e[:, None] * np.asarray(li.color)[None, :]
    return out


def scene_darkness(
    albedo: np.ndarray,
    light: np.ndarray,
    display: Any,
    shadow: np.ndarray | float = 1.0,
    world: np.ndarray | float = 0.0,
    gamma: float = 1.0,
    contrast: float = 1.0,
    offset: float = 0.0,
    ambient: float = 0.0,
) -> np.ndarray:
    """Scene-model darkness (numpy reference of the shader's): ``albedo`` (n, 3) or (3,), ``light``
    (n, 2, 3) from scene_light_rgb, ``display`` a core.display_curve.DisplayCurve, ``world`` (n, 3).
    """
    light = np.asarray(light, dtype=np.float64).reshape(-1, 2, 3)
    sh = np.asarray(shadow, dtype=np.float64).reshape(-1, 1)
    e = light[:, 0] + light[:, 1] * sh + np.asarray(world, dtype=np.float64) + ambient
    shown = display.forward(np.asarray(albedo, dtype=np.float64) * e)
    return tone_curve(1.0 - np.clip(shown @ np.asarray(REC709), 0.0, 1.0), gamma, contrast, offset)


# --- reading Blender lights ----------------------------------------------------------------------------


def _finite(v: Any, default: float = 0.0) -> float:
    try:
        v = float(v)
    except (TypeError, ValueError):
        return default
    return v if math.isfinite(v) else default


def light_color(data: Any) -> tuple[float, float, float]:
    """RGB factor of a light in the scene model: colour (or blackbody colour) x Diffuse x 2^exposure."""
    if getattr(data, "use_temperature", False):
        rgb = tuple(getattr(data, "temperature_color", data.color))
    else:
        rgb = tuple(data.color)
    k = _finite(getattr(data, "diffuse_factor", 1.0), 1.0) * 2.0 ** _finite(getattr(data, "exposure", 0.0))
    r, g, b = (max(_finite(c), 0.0) * k for c in rgb[:3])
    return (r, g, b)


def scene_light_from_object(
    obj: Any, matrix: Any, light_scale: float = 1.0, mode: str = "SIMPLE", notes: list[str] | None = None
) -> SceneLight | None:
    """A SceneLight from an evaluated light object and its world matrix; None for unsupported or black.

    ``mode``: "SIMPLE" (strength in units of full light) or "SCENE" (EEVEE's units); ``notes`` collects
    what was approximated (a negative or non-finite energy counts as 0).
    """
    data = obj.data
    kind = data.type
    if kind not in LIGHT_TYPES:
        return None
    raw = getattr(data, "energy", 0.0)
    energy = _finite(raw)
    if energy < 0.0 or energy != _finite(raw, -1.0):
        if notes is not None:
            notes.append(f"light '{obj.name}' has energy {raw}: treated as off")
        return None
    m = np.asarray([list(r) for r in matrix], dtype=np.float64)
    if not np.all(np.isfinite(m)):
        if notes is not None:
            notes.append(f"light '{obj.name}' has a non-finite transform: ignored")
        return None
    d = -m[:3, 2]
    d = d / max(float(np.linalg.norm(d)), 1e-12)
    li = SceneLight(
        kind,
        (float(m[0, 3]), float(m[1, 3]), float(m[2, 3])),
        (float(d[0]), float(d[1]), float(d[2])),
        0.0,
        use_shadow=bool(getattr(data, "use_shadow", True)),
        name=obj.name,
    )
    links = getattr(getattr(obj, "original", obj), "light_linking", None)  # Blender 4.0 and later
    if links is not None:
        li.receivers = linking_of(links.receiver_collection)
        li.blockers = linking_of(links.blocker_collection)
    if kind == "SPOT":
        li.spot_cos, li.spot_inv_blend = spot_params(float(data.spot_size), float(data.spot_blend))
    if mode == "SCENE":
        li.color = light_color(data)
        area = 1.0
        if kind == "AREA":
            sx = _finite(data.size)
            sy = _finite(data.size_y) if data.shape in ("RECTANGLE", "ELLIPSE") else sx
            area = sx * sy
            half = 0.5
            if data.shape in ("DISK", "ELLIPSE"):
                area *= math.pi / 4.0
                half *= math.sqrt(math.pi / 4.0)  # the rectangle of the same area
            if not getattr(data, "normalize", True):
                energy *= area  # power per unit area
            ax, ay = m[:3, 0] * (sx * half), m[:3, 1] * (sy * half)
            li.axis_x = (float(ax[0]), float(ax[1]), float(ax[2]))
            li.axis_y = (float(ay[0]), float(ay[1]), float(ay[2]))
            # Object scale scales the light; the power stays the same.
            area *= float(np.linalg.norm(m[:3, 0]) * np.linalg.norm(m[:3, 1]))
        elif kind in ("POINT", "SPOT") and getattr(data, "use_soft_falloff", True):
            li.soft_r2 = _finite(getattr(data, "shadow_soft_size", 0.0)) ** 2
        li.strength = scene_strength(kind, energy, area) * light_scale
        if li.strength <= 0.0 or max(li.color) <= 0.0:
            return None
    else:
        li.strength = normalized_strength(kind, energy, tuple(data.color)) * light_scale
        if li.strength <= 0.0:
            return None
    return li


def light_mask(lights: list[SceneLight], name: str) -> int:
    """Bit i set where ``lights[i]`` reaches the object ``name`` (light linking)."""
    mask = 0
    for i, li in enumerate(lights):
        if li.receivers is None or li.receivers.admits(name):
            mask |= 1 << i
    return mask


def lights_from_depsgraph(
    depsgraph: Any, light_scale: float = 1.0, mode: str = "SIMPLE", notes: list[str] | None = None
) -> list[SceneLight]:
    """Every light instance of the evaluated depsgraph (collection instances included), but those hidden
    from diffuse rays (Object > Visibility > Ray Visibility > Diffuse, where 2.7x files' Cycles lamp
    settings went): EEVEE and Cycles give them no diffuse light, the only light the tone takes.
    """
    lights = []
    for inst in depsgraph.object_instances:
        obj = inst.object
        if obj.type != "LIGHT" or not getattr(obj, "visible_diffuse", True):
            continue
        li = scene_light_from_object(obj, inst.matrix_world, light_scale, mode, notes)
        if li is not None:
            lights.append(li)
    return lights
