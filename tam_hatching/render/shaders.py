"""GPU shaders of the three hatching schemes, built from the GLSL files in ``glsl/`` with create-info.

``get_hatch_shader(scheme, n_levels)`` compiles on first use and caches per process (a shader is data
independent: one per scheme and level count).  Needs a GPU context (inside ``RenderEngine.render`` with
``bl_use_gpu_context``, or a viewport draw).

``pack_scene_data`` builds the bytes of the ``SceneData`` uniform buffer (std140, see scene_data.glsl) in
plain numpy, so its layout is testable without a GPU.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from functools import cache
from pathlib import Path
from typing import Any

import numpy as np

from ..core import display_curve, pack

GLSL_DIR = Path(__file__).parents[1] / "glsl"
SCHEMES = ("VOLUME", "THRESHOLD", "BLEND6")
MAX_LEVELS = 6
MAX_LIGHTS = 16  # the loop stops at the frame's count; beyond: pipeline.prepare_lights folds them
ALL_LIGHTS = (1 << MAX_LIGHTS) - 1  # ObjectData's light mask where every light reaches an object
MAX_SHADOWS = 4  # lights with a shadow map, the strongest (see pipeline.prepare_lights)
MAX_SHADOW_VIEWS = 6 * MAX_SHADOWS  # a point light's cube map is six views
MAX_SLOTS = 8  # material slots with their own albedo; later slots use slot 0's
LUT_SIZE = 1024
CURVE_SIZE = 1024  # samples of the display curve texture (both directions)

# SceneData layout in float32 slots (std140: mat4 = 16, vec4 = 4, arrays of vec4 are tight).
_OFF_VIEW_PROJ = 0
_OFF_CAMERA_POS = 16
_OFF_CAMERA_DIR = 20
_OFF_PAPER = 24
_OFF_INK = 28
_OFF_SHADOW_PARAMS = 32
_OFF_INFO = 36
_OFF_DISPLAY = 40
_OFF_WORLD_SH = 44
_OFF_LIGHT_POS = _OFF_WORLD_SH + 4 * 9
# Light rows in the order of scene_tone.pack_lights: pos, dir, spot, colour, area X, area Y; then shadows.
_LIGHT_ROW_OFFSETS = tuple(_OFF_LIGHT_POS + k * 4 * MAX_LIGHTS for k in range(6))
_OFF_LIGHT_DIR = _LIGHT_ROW_OFFSETS[1]
_OFF_LIGHT_SPOT = _LIGHT_ROW_OFFSETS[2]
_OFF_LIGHT_SHADOW = _OFF_LIGHT_POS + 6 * 4 * MAX_LIGHTS
_OFF_SHADOW_VIEWS = _OFF_LIGHT_SHADOW + 4 * MAX_LIGHTS
_OFF_SHADOW_RECTS = _OFF_SHADOW_VIEWS + 16 * MAX_SHADOW_VIEWS
SCENE_DATA_FLOATS = _OFF_SHADOW_RECTS + 4 * MAX_SHADOW_VIEWS


@cache
def glsl(name: str) -> str:
    return (GLSL_DIR / name).read_text(encoding="utf-8")


def _scene_typedef() -> str:
    return (
        glsl("scene_data.glsl")
        .replace("MAX_SHADOW_VIEWS", str(MAX_SHADOW_VIEWS))
        .replace("MAX_LIGHTS", str(MAX_LIGHTS))
        .replace("MAX_SLOTS", str(MAX_SLOTS))
        .replace("EDGE_VEC4S", str(EDGE_VEC4S))
    )


def _mat_cols(m: Any) -> np.ndarray:
    """A 4x4 (mathutils or array, row-major as written) as 16 floats in GLSL column-major order."""
    return np.asarray([list(r) for r in m], dtype=np.float32).T.ravel()


@dataclass
class ShadowData:
    """The shadow atlas as the shader reads it (see scene_data.glsl); built by engine.prepare_lights."""

    light_rows: np.ndarray  # (n_lights, 4): first view (-1 none), views, world texel, 1 / depth range
    views: np.ndarray  # (v, 4, 4) world -> atlas coordinates, row-major
    rects: np.ndarray  # (v, 4) tile rectangles in atlas uv
    texel: tuple[float, float]  # one atlas texel in uv


def pack_scene_data(
    view_proj: Any,
    camera_pos: tuple[float, float, float],
    camera_dir: tuple[float, float, float],
    perspective: bool,
    paper: tuple[float, float, float],
    ink: tuple[float, float, float],
    lights: np.ndarray,
    shadows: ShadowData | None = None,
    shadow_strength: float = 1.0,
    linear_output: bool = False,
    tone_model: float = 0.0,
    world_sh: Any = None,
    display_black: float = 0.0,
    luma_lut: bool = False,
) -> np.ndarray:
    """Float32 array of the SceneData uniform buffer.

    ``lights``: (n, 24) float rows as made by ``scene_tone.pack_lights``; only the first MAX_LIGHTS are
    used.  ``shadows``: shadow rows for those same lights.  ``tone_model``: 0 simple N.L, 1 scene
    lighting; ``world_sh``: (9, 3) diffuse SH coefficients of the world (scene model); ``display_black``:
    the view transform's display value of scene-linear 0; ``luma_lut``: the colour lookup of the display
    luma is bound (sampler ``luma_lut``, color_management.luma_correction).
    """
    data = np.zeros(SCENE_DATA_FLOATS, dtype=np.float32)
    data[_OFF_VIEW_PROJ : _OFF_VIEW_PROJ + 16] = _mat_cols(view_proj)
    data[_OFF_CAMERA_POS : _OFF_CAMERA_POS + 4] = (*camera_pos, 1.0 if perspective else 0.0)
    data[_OFF_CAMERA_DIR : _OFF_CAMERA_DIR + 3] = camera_dir
    data[_OFF_PAPER : _OFF_PAPER + 4] = (*paper, 1.0)
    data[_OFF_INK : _OFF_INK + 4] = (*ink, 1.0)
    lights = np.asarray(lights, dtype=np.float32).reshape(-1, 24)[:MAX_LIGHTS]
    n = len(lights)
    rows = np.tile(np.array([-1.0, 0.0, 0.0, 1.0], np.float32), (n, 1))
    if shadows is not None and len(shadows.views):
        m = min(len(shadows.views), MAX_SHADOW_VIEWS)
        rows[:] = np.asarray(shadows.light_rows, np.float32)[:n]
        rows[rows[:, 0] + rows[:, 1] > m, 0] = -1.0  # views cut off by the limit: no shadow
        data[_OFF_SHADOW_PARAMS : _OFF_SHADOW_PARAMS + 4] = (1.0, *shadows.texel, shadow_strength)
        views = np.asarray(shadows.views, np.float32)[:m]
        data[_OFF_SHADOW_VIEWS : _OFF_SHADOW_VIEWS + 16 * m] = views.transpose(0, 2, 1).ravel()
        rects = np.asarray(shadows.rects, np.float32)[:m]
        data[_OFF_SHADOW_RECTS : _OFF_SHADOW_RECTS + 4 * m] = rects.ravel()
    shadowed = int(np.count_nonzero(rows[:, 0] >= 0.0))
    data[_OFF_INFO : _OFF_INFO + 4] = (n, shadowed, 1.0 if linear_output else 0.0, tone_model)
    data[_OFF_DISPLAY] = display_black
    data[_OFF_DISPLAY + 1] = 1.0 if luma_lut else 0.0
    if world_sh is not None:
        sh = np.zeros((9, 4), np.float32)
        sh[:, :3] = np.asarray(world_sh, dtype=np.float32).reshape(9, 3)
        data[_OFF_WORLD_SH : _OFF_WORLD_SH + 36] = sh.ravel()
    for k, off in enumerate(_LIGHT_ROW_OFFSETS):
        data[off : off + 4 * n] = lights[:, 4 * k : 4 * k + 4].ravel()
    data[_OFF_LIGHT_SHADOW : _OFF_LIGHT_SHADOW + 4 * n] = rows.ravel()
    return data


EDGE_VEC4S = (pack.EDGE_SAMPLES * MAX_LEVELS + 3) // 4  # a row of lookup tones per level
OBJECT_DATA_FLOATS = 16 + 16 + 4 * 13 + 12 * MAX_SLOTS + 8 + 4 * EDGE_VEC4S


def normal_matrices(m3: Any) -> np.ndarray:
    """Inverse transposes of (k, 3, 3) matrices (identity where one is singular), from their cofactors:
    inside a render numpy's LAPACK calls took about 1 ms each (its threads wait on llvmpipe's), these
    microseconds.
    """
    r = np.asarray(m3, dtype=np.float64).reshape(-1, 3, 3)
    cof = np.stack(
        [np.cross(r[:, 1], r[:, 2]), np.cross(r[:, 2], r[:, 0]), np.cross(r[:, 0], r[:, 1])], axis=1
    )
    det = np.einsum("ij,ij->i", r[:, 0], cof[:, 0])
    ok = np.abs(det) > 1e-20
    out = np.tile(np.identity(3), (len(r), 1, 1))
    out[ok] = cof[ok] / det[ok, None, None]
    return out


def normal_matrix(m3: Any) -> np.ndarray:
    """Inverse transpose of a 3x3 matrix (identity where it is singular): see normal_matrices."""
    return normal_matrices(m3)[0]


def _per_slot(values: Any, columns: int = 3, rgb: float = 0.0) -> np.ndarray:
    """(MAX_SLOTS, 4): `columns` values per material slot (later slots repeat slot 0); without values,
    `rgb` in every slot's first three.
    """
    out = np.zeros((MAX_SLOTS, 4), np.float32)
    out[:, :3] = rgb
    if values is not None:
        b = np.asarray(values, dtype=np.float32).reshape(-1, columns)[:MAX_SLOTS]
        out[: len(b), :columns] = b
        if len(b):
            out[len(b) :, :columns] = b[0]
    return out


def pack_object_data(
    model: Any,
    uv_xform: tuple[float, float, float, float],
    tone_params: tuple[float, float, float, float],
    options: tuple[float, float, float, float],
    modulation: float | tuple[float, float, float, float],
    sizes: tuple[int, ...],
    six_tones: Any = None,
    slot_albedo: Any = None,
    slot_add: Any = None,
    slot_emission: Any = None,
    slot_lamp_share: Any = None,
    albedo: str = "",
    albedo_coords: tuple[bool, Any, Any] | None = None,
    checker_scale: float = 0.0,
    tile_vary: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 0.0),
    edge_tones: Any = None,
    octaves: bool = True,
    light_mask: int = ALL_LIGHTS,
) -> np.ndarray:
    """Float32 array of the ObjectData uniform buffer (see scene_data.glsl).

    ``modulation``: (strength, image width, image height, last mip level), or a strength alone.
    ``slot_albedo``: (k, 4) per material slot (rgb base colour, w: 1 = times the albedo image),
    ``slot_add``: (k, 3) added after the image; default: Blender's grey 0.8 in every slot.
    ``slot_emission``: (k, 3) light given off (scene-linear); default none.
    ``slot_lamp_share``: (k,) the share of the lamps' light each slot's surface shows (scene_shading's
    Albedo.lamp_share); default 1.
    ``albedo``: "image" (bound to the modulation sampler), "checker" (Blender's Checker Texture of scale
    ``checker_scale``) or "" (none), looked up at ``(source - lo) * inv`` with ``albedo_coords`` = (source
    is the object position, else (UV, 0); lo; inv), see ``pipeline.albedo_coords``.
    ``tile_vary``: (patches on, tile offset u, v, patch seed), see ``pipeline.tile_vary``.
    ``edge_tones``: (levels, EDGE_SAMPLES) the darkness each level is looked up at where it is magnified,
    for darkness 0, 1/32, ... 1 (pack.edge_tones); None, and levels beyond them: the darkness itself.
    ``octaves``: read the TAM at finer or coarser octaves where the footprint leaves its levels' range, so
    strokes keep their width on screen at any distance (False: the levels alone, magnified or minified).
    ``light_mask``: bit i set where light i reaches the object (light linking; default all).
    """
    m = np.asarray([list(r) for r in model], dtype=np.float64)
    normal = np.identity(4)
    normal[:3, :3] = normal_matrix(m[:3, :3])
    size_f = [float(x) for x in sizes] + [1.0] * (8 - len(sizes))
    lods = [float(np.log2(sizes[0] / x)) for x in sizes]
    lods += [lods[-1] + 1.0 + i for i in range(8 - len(lods))]
    six = [1.0] * 8 if six_tones is None else [float(x) for x in six_tones] + [1.0, 1.0]
    data = np.zeros(OBJECT_DATA_FLOATS, dtype=np.float32)
    data[0:16] = _mat_cols(m)
    data[16:32] = _mat_cols(normal)
    data[32:36] = uv_xform
    data[36:40] = tone_params
    data[40:44] = options
    data[44:48] = modulation
    data[48:56] = size_f
    data[56:64] = lods
    data[64:72] = six[:8]
    from_position, lo, inv = albedo_coords or (False, np.zeros(3), np.ones(3))
    kind = {"": 0.0, "image": 1.0, "checker": 2.0}[albedo]
    data[72:76] = (kind, 1.0 if from_position else 0.0, checker_scale, 0.0)
    data[76:79] = lo
    data[80:83] = inv
    data[84 : 84 + 4 * MAX_SLOTS] = _per_slot(slot_albedo, columns=4, rgb=0.8).ravel()
    data[84 + 4 * MAX_SLOTS : 84 + 8 * MAX_SLOTS] = _per_slot(slot_add).ravel()
    emission = _per_slot(slot_emission)
    emission[:, 3] = _per_slot(slot_lamp_share, columns=1, rgb=1.0)[:, 0]
    data[84 + 8 * MAX_SLOTS : 84 + 12 * MAX_SLOTS] = emission.ravel()
    end = 84 + 12 * MAX_SLOTS
    data[end : end + 4] = tile_vary
    data[end + 4] = 1.0 if octaves else 0.0
    data[end + 5] = float(light_mask & ALL_LIGHTS)  # exact: a float holds 24 bits
    edge = np.tile(np.linspace(0.0, 1.0, pack.EDGE_SAMPLES, dtype=np.float32), (MAX_LEVELS, 1))
    if edge_tones is not None:
        rows = np.asarray(edge_tones, np.float32).reshape(-1, pack.EDGE_SAMPLES)
        edge[: len(rows)] = rows
    data[end + 8 : end + 8 + edge.size] = edge.ravel()
    return data


def _hatch_info(
    scheme: str,
    n_levels: int,
    alpha_image: bool = True,
    modulation: bool = True,
    opaque: bool = False,
    instanced: bool = False,
) -> Any:
    import gpu

    if scheme not in SCHEMES:
        raise ValueError(f"unknown scheme {scheme!r}")
    if not 1 <= n_levels <= MAX_LEVELS:
        raise ValueError(f"{n_levels} levels: 1 to {MAX_LEVELS} are supported")

    iface = gpu.types.GPUStageInterfaceInfo(f"tam_hatch_{scheme.lower()}_iface")
    iface.smooth("VEC3", "v_wpos")
    iface.smooth("VEC3", "v_wnor")
    iface.smooth("VEC3", "v_opos")
    iface.smooth("VEC3", "v_onor")
    iface.smooth("VEC2", "v_uv")
    iface.smooth("VEC2", "v_muv")
    iface.smooth("VEC2", "v_tuv")
    iface.smooth("VEC3", "v_light")
    iface.smooth("FLOAT", "v_slot")
    iface.flat("VEC3", "v_island")
    iface.flat("VEC3", "v_tile")  # the object's tile offset and patch seed (ObjectData.tile_vary.yzw)
    for k in range(3):
        iface.smooth("VEC3", f"v_lap{k}")
    if scheme == "BLEND6":
        iface.smooth("VEC4", "v_w0")
        iface.smooth("VEC4", "v_w1")

    info = gpu.types.GPUShaderCreateInfo()
    info.define("N_LEVELS", str(n_levels))
    info.define("MAX_LIGHTS", str(MAX_LIGHTS))
    info.define("LUT_SIZE", str(LUT_SIZE))
    info.define("MAX_SLOTS", str(MAX_SLOTS))
    _curve_defines(info)
    info.define(f"SCHEME_{scheme}", "1")
    info.typedef_source(_scene_typedef() + _instance_typedef())
    info.uniform_buf(0, "SceneData", "scene")
    if instanced:
        _instanced(info)
    info.vertex_in(0, "VEC3", "pos")
    info.vertex_in(1, "VEC3", "nor")
    info.vertex_in(2, "VEC2", "uv")
    info.vertex_in(3, "VEC2", "muv")
    info.vertex_in(4, "FLOAT", "slot")
    info.vertex_in(5, "VEC2", "tuv")
    info.vertex_in(6, "VEC3", "island")
    for k in range(3):
        info.vertex_in(7 + k, "VEC3", f"lap{k}")  # mesh_batches.LAPPED_ATTRIBUTES
    info.vertex_out(iface)
    info.fragment_out(0, "VEC4", "frag_color")

    info.uniform_buf(1, "ObjectData", "obj")

    # Every level in one atlas (gpu_textures.atlas_origins): one sampler, not one per level.
    info.sampler(0, "FLOAT_3D" if scheme == "VOLUME" else "FLOAT_2D_ARRAY", "tam_atlas")
    info.sampler(1, "FLOAT_2D", "shadow_map")
    info.sampler(2, "FLOAT_2D", "modulation_image")
    info.sampler(3, "FLOAT_2D", "display_curve")
    info.sampler(6, "FLOAT_3D", "luma_lut")
    if alpha_image:
        info.define("ALPHA_IMAGE", "1")
        info.sampler(4, "FLOAT_2D", "alpha_image")
    if modulation:
        info.define("MODULATION", "1")
    if opaque:
        info.define("OPAQUE", "1")
    if scheme != "BLEND6":
        info.define("EDGE_TAP", f"{pack.EDGE_TAP:.3f}")
        info.define("EDGE_INK", f"{pack.EDGE_INK:.3f}")
        info.define("EDGE_SAMPLES", str(pack.EDGE_SAMPLES))
    if scheme == "VOLUME":
        info.sampler(5, "FLOAT_2D", "tone_lut")
    _surface_constants(info)
    info.push_constant("FLOAT", "holdout")

    lib = glsl("lib_display.glsl") + "\n" + glsl("lib_tone.glsl")
    info.vertex_source("\n".join((glsl("lib_position.glsl"), lib, glsl("hatch_vert.glsl"))))
    edge = glsl("lib_edge.glsl") if scheme != "BLEND6" else ""  # the six-tone blend shows strokes grey
    frag = (
        lib,
        glsl("lib_surface.glsl"),
        edge,
        glsl(f"scheme_{scheme.lower()}.glsl"),
        glsl("hatch_frag.glsl"),
    )
    info.fragment_source("\n".join(frag))
    return info


def _curve_defines(info: Any) -> None:
    info.define("CURVE_SIZE", str(CURVE_SIZE))
    info.define("CURVE_LOG2_MIN", f"({display_curve.LOG2_MIN:.1f})")
    info.define("CURVE_LOG2_MAX", f"({display_curve.LOG2_MAX:.1f})")
    info.define("LUT_N", str(display_curve.LUT_N))
    info.define("LUT_LOG2_MIN", f"({display_curve.LUT_LOG2[0]:.1f})")
    info.define("LUT_LOG2_MAX", f"({display_curve.LUT_LOG2[1]:.1f})")


def _surface_constants(info: Any) -> None:
    """Material alpha (lib_surface.glsl), set per material slot: see surfaces.SlotSurface.alpha_map."""
    info.push_constant("VEC4", "alpha_map")


_SHADERS: dict[tuple[str, int, bool, bool, bool, bool], Any] = {}


def _compile(info: Any, what: str) -> Any:
    """Compile a create-info and say so in the log (a shader is compiled once per process and variant)."""
    import gpu

    t0 = time.perf_counter()
    sh = gpu.shader.create_from_info(info)
    print(f"TAM Hatching: compiled the {what} shader ({time.perf_counter() - t0:.2f} s)", flush=True)
    return sh


def get_hatch_shader(
    scheme: str,
    n_levels: int,
    alpha_image: bool = True,
    modulation: bool = True,
    opaque: bool = False,
    instanced: bool = False,
) -> Any:
    """The hatch shader of a scheme and level count; ``alpha_image``: with the path that reads material
    alpha from an image, ``modulation``: with the modulation image's lookups.  The variants without leave
    that code out: llvmpipe runs the texture fetches of a branch not taken too.  ``opaque``: the variant of
    objects whose drawn slots cut nothing (constant alpha 1): no discard, so depth is tested and written
    before shading.  ``instanced`` (opaque only): the variant that draws up to INSTANCES objects of one
    mesh and ObjectData at once, their matrices and tile offsets in the InstanceData block ``inst``.
    """
    alpha_image = alpha_image and not opaque
    instanced = instanced and opaque
    key = (scheme, n_levels, alpha_image, modulation, opaque, instanced)
    sh = _SHADERS.get(key)
    if sh is None:
        what = f"{scheme.lower()} {n_levels}-level"
        flags = (("alpha image", alpha_image), ("modulation", modulation), ("opaque", opaque))
        extras = [name for name, on in flags if on]
        what = ("instanced " if instanced else "") + what + (f" ({', '.join(extras)})" if extras else "")
        info = _hatch_info(scheme, n_levels, alpha_image, modulation, opaque, instanced)
        sh = _SHADERS[key] = _compile(info, what)
    return sh


_PREPASS_SHADERS: dict[bool, Any] = {}
# Objects per instanced draw: their InstanceData (a model and a normal matrix, a tile offset each) fills
# 16 KB, the least uniform block GL promises.
INSTANCES = 112
INSTANCE_DATA_FLOATS = 36 * INSTANCES
INSTANCE_BINDING = 2  # after SceneData (0) and ObjectData (1)


def model_cols(model: Any) -> np.ndarray:
    """An object's model matrix as pack_object_data packs it into ObjectData.model (16 float32)."""
    return _mat_cols(np.asarray([list(r) for r in model], dtype=np.float64))


def _instance_typedef() -> str:
    return (
        "\nstruct InstanceData {\n"
        f"  mat4 model[{INSTANCES}];\n"
        f"  mat4 normal[{INSTANCES}];\n"
        f"  vec4 tile[{INSTANCES}]; /* as ObjectData.tile_vary, whose x the draw's ObjectData gives */\n"
        "};\n"
    )


def _instanced(info: Any) -> None:
    """The create-info of an instanced variant: the InstanceData block ``inst`` (lib_position.glsl)."""
    info.define("INSTANCED")
    info.uniform_buf(INSTANCE_BINDING, "InstanceData", "inst")


def pack_instance_data(models: Any, tiles: Any) -> np.ndarray:
    """Float32 array of the InstanceData uniform buffer of up to INSTANCES objects: ``models`` (k, 4, 4)
    row-major world matrices, ``tiles`` (k, 4) their ObjectData.tile_vary.  Each packs as
    pack_object_data packs one object (the same normal matrices), so an object drawn instanced gets the
    same floats as drawn alone.
    """
    m = np.asarray(models, np.float64).reshape(-1, 4, 4)
    k = len(m)
    if k > INSTANCES:
        raise ValueError(f"{k} instances: at most {INSTANCES} per draw")
    normal = np.tile(np.identity(4), (k, 1, 1))
    normal[:, :3, :3] = normal_matrices(m[:, :3, :3])
    data = np.zeros((3, INSTANCES, 16), np.float32)
    # Column-major, as _mat_cols: the transpose's rows.
    data[0, :k] = m.astype(np.float32).transpose(0, 2, 1).reshape(k, 16)
    data[1, :k] = normal.astype(np.float32).transpose(0, 2, 1).reshape(k, 16)
    out = np.zeros(INSTANCE_DATA_FLOATS, np.float32)
    out[: 32 * INSTANCES] = data[:2].ravel()
    out[32 * INSTANCES :].reshape(INSTANCES, 4)[:k] = np.asarray(tiles, np.float32).reshape(k, 4)
    return out


def get_prepass_shader(instanced: bool = False) -> Any:
    """Depth prepass of the hatch pass: the hatch shaders' vertex positions (lib_position.glsl), no colour.
    With the depth buffer already final, the hatch pass shades each pixel's front surface only (early
    depth test), not every surface behind it drawn before it.  ``instanced``: the variant that draws up
    to INSTANCES objects of one mesh at once, their matrices in the InstanceData block ``inst``.
    """
    sh = _PREPASS_SHADERS.get(instanced)
    if sh is None:
        import gpu

        info = gpu.types.GPUShaderCreateInfo()
        info.typedef_source(_scene_typedef() + _instance_typedef())
        if instanced:
            _instanced(info)
        else:
            info.uniform_buf(1, "ObjectData", "obj")
        info.uniform_buf(0, "SceneData", "scene")
        info.vertex_in(0, "VEC3", "pos")
        info.fragment_out(0, "VEC4", "frag_color")
        info.vertex_source(glsl("lib_position.glsl") + "\n" + glsl("prepass_vert.glsl"))
        info.fragment_source(glsl("prepass_frag.glsl"))
        what = "instanced depth prepass" if instanced else "depth prepass"
        sh = _PREPASS_SHADERS[instanced] = _compile(info, what)
    return sh


_LINEAR_PASS_SHADER: list[Any] = []


def get_linear_pass_shader() -> Any:
    """A full-frame pass from display values (sampler ``image``) to scene-linear through the display curve
    (sampler ``display_curve``, push constant ``display_black``); vertices ``pos`` in clip space.
    """
    if not _LINEAR_PASS_SHADER:
        import gpu

        info = gpu.types.GPUShaderCreateInfo()
        _curve_defines(info)
        info.vertex_in(0, "VEC2", "pos")
        info.sampler(0, "FLOAT_2D", "image")
        info.sampler(1, "FLOAT_2D", "display_curve")
        info.push_constant("FLOAT", "display_black")
        info.fragment_out(0, "VEC4", "frag_color")
        info.vertex_source(glsl("linear_pass_vert.glsl"))
        info.fragment_source(glsl("lib_display.glsl") + "\n" + glsl("linear_pass_frag.glsl"))
        _LINEAR_PASS_SHADER.append(_compile(info, "display-to-linear pass"))
    return _LINEAR_PASS_SHADER[0]


_DEPTH_SHADERS: dict[tuple[bool, bool, bool], Any] = {}


def get_depth_shader(alpha_image: bool = True, opaque: bool = False, instanced: bool = False) -> Any:
    """Shadow-map pass: writes linear depth from the light as colour; cuts what material alpha cuts.
    ``alpha_image``: the variant that reads alpha from an image; without, constant alpha only (the shadow
    pass draws millions of texels: the unused image path there cost a quarter of the demo's frame).
    ``opaque``: the variant of slots that cut nothing (constant alpha 1): without a discard in the shader
    llvmpipe tests and writes depth before shading.  ``instanced`` (opaque only): the variant that draws
    up to INSTANCES objects of one mesh at once, ``light_model_view`` then the light's view alone.
    """
    key = (alpha_image and not opaque, opaque, instanced and opaque)
    sh = _DEPTH_SHADERS.get(key)
    if sh is None:
        import gpu

        iface = gpu.types.GPUStageInterfaceInfo("tam_hatch_depth_iface")
        iface.smooth("VEC3", "v_lpos")
        iface.smooth("VEC2", "v_tuv")
        info = gpu.types.GPUShaderCreateInfo()
        info.vertex_in(0, "VEC3", "pos")
        info.vertex_in(5, "VEC2", "tuv")
        info.vertex_out(iface)
        info.fragment_out(0, "VEC4", "frag_color")
        info.push_constant("MAT4", "light_model_view")
        info.push_constant("VEC4", "shadow_proj")
        _surface_constants(info)
        if key[0]:
            info.define("ALPHA_IMAGE", "1")
            info.sampler(0, "FLOAT_2D", "alpha_image")
        if opaque:
            info.define("OPAQUE", "1")
        if key[2]:
            info.typedef_source(_instance_typedef())
            _instanced(info)
        info.vertex_source(glsl("depth_vert.glsl"))
        info.fragment_source(glsl("lib_surface.glsl") + "\n" + glsl("depth_frag.glsl"))
        what = "shadow depth" + (" (opaque)" if opaque else "" if key[0] else " (constant alpha)")
        what = ("instanced " if key[2] else "") + what
        sh = _DEPTH_SHADERS[key] = _compile(info, what)
    return sh
