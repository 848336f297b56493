"""The "TAM Hatching" shader node group: hatching inside EEVEE materials (volume scheme).

What it computes, per pixel, as the TAM engine's GLSL does (``glsl/hatch_frag.glsl``, ``scheme_volume.glsl``):

1. Tone: Shader to RGB of the material's own shading (plus the Color input), through the scene's view
   transform (a curve measured by Blender's colour management, ``view_curve``) to display values, Rec. 709
   luminance I; darkness d = 1 - I ** gamma, then contrast about 0.5 and offset, clamped.
2. Level of detail without derivatives: texels of the finest level per pixel
   rho = footprint * depth * density * stroke scale * size0 / (c a) with c = max(|N.V|, 0.1) and
   a = clamp(1 / c - 1, 1, 4) (the engine's anisotropic level of detail), where footprint
   (world units per pixel at depth 1, or per pixel for orthographic cameras) comes from drivers on the
   scene's camera
   and resolution, depth is Camera Data's View Z Depth, and density (UV units per object unit, an object
   custom property, divided by the object's mean scale) is computed by ``eevee_materials``. Levels blend as
   hat functions of log2(rho) around log2(size0 / size_l), as the GLSL's two-level blend.  Stroke space
   starts at the engine's per-object tile offset (an object custom property, ``TILE_PROP``, from *Break
   Repetition* and *Tile Seed*); the engine's UV-island offsets and tile patches are not built here.
   Lapped patches (Unwrap for Hatching's ``TAM_lapped_0..2`` attributes) take the place of the Vector
   input where a mesh has them: each slot is read at its own coordinates and takes its share of the tone
   in log-reflectance, as the engine's hatch_lapped.
   Beyond the levels' range the TAM is read at octaves st x 2^k, two blended, as the engine's infinite
   zoom (hatch_frag.glsl).
3. The TAM: per level an atlas of all tone slices (``tam_images``); a float curve per level maps darkness to
   the slice position (slice centres exactly at their measured tones, paper at darkness 0), the two
   neighbouring slices are read and blended, and the two levels' results are blended.
4. Output: display colour mix(ink, paper, reflectance) (colour TAMs: reflectance * paper), mapped back
   through the inverse of the measured view curve to the scene-linear emission that displays as exactly
   that colour. Paper and Ink are colour sockets (scene-linear, as Blender shows them); they are shown as
   their sRGB-encoded display values.

Image lookups a pixel: two slices x every level (levels out of reach weigh 0) x two octaves x three lapped
slots, which keeps the group to one image per level and no 3D textures. Cycles has no Shader to RGB: the
group is for EEVEE only.
"""

from __future__ import annotations

import math
from typing import Any

import bpy
import numpy as np

from .. import compat
from ..core import display_curve, pack
from ..core.generate import DEFAULT_STROKE_SCALE
from ..render.mesh_batches import LAPPED_ATTRIBUTES
from ..render.view import STROKE_SIZE_HEIGHT, stroke_size_factor
from . import tam_images, view_curve

GROUP_KEY = "tam_hatching_eevee"  # on the group: format version; marks the add-on's hatching groups
SOURCE_KEY = "tam_hatching_source"  # on the group: the TAM carrier node group it was built from (ID)
TAM_HASH_KEY = "tam_hatching_source_hash"  # on the group: the carrier's content hash it was built from
LUT_NODE = "Luma Lookup"  # the names of the colour lookup's image nodes start so (not the TAM's images)
VIEW_KEY = "tam_hatching_view"  # on the group: the view settings its curves were measured with
DENSITY_PROP = "tam_uv_density"  # on an object: UV units per object unit (what the group's Attribute reads)
TILE_PROP = (
    "tam_tile_offset"  # on an object: the engine's per-object tile offset, in tiles (an Attribute too)
)
FORMAT = 1
# EEVEE's engine id: "BLENDER_EEVEE_NEXT" from 4.2 to 4.5, "BLENDER_EEVEE" again from 5.0.
EEVEE_ENGINE = compat.EEVEE_ENGINE
GROUP_PREFIX = "TAM Hatching"
MIN_COS = 0.1  # foreshortening cap of the level of detail (silhouettes)
MAX_ANISO = 4.0  # as hatch_frag.glsl's (the samples its anisotropic level of detail counts at most)
OCTAVE_WRAP = 256.0  # tiles, as hatch_frag.glsl's
LAPPED_CUT = 0.15  # as hatch_frag.glsl's (hatch_lapped)

INPUTS = (
    # name, socket type, default, (min, max)
    ("Shader", "NodeSocketShader", None, None),
    ("Color", "NodeSocketColor", (0.0, 0.0, 0.0, 1.0), None),
    ("Vector", "NodeSocketVector", (0.0, 0.0, 0.0), None),
    ("Stroke Scale", "NodeSocketFloat", DEFAULT_STROKE_SCALE, (1e-4, 1e4)),
    ("Rotation", "NodeSocketFloat", 0.0, None),
    ("Paper", "NodeSocketColor", (1.0, 1.0, 1.0, 1.0), None),
    ("Ink", "NodeSocketColor", (0.0, 0.0, 0.0, 1.0), None),
    ("Tone Gamma", "NodeSocketFloat", 1.0, (0.05, 10.0)),
    ("Tone Contrast", "NodeSocketFloat", 1.0, (0.0, 10.0)),
    ("Tone Offset", "NodeSocketFloat", 0.0, (-1.0, 1.0)),
    ("Level Bias", "NodeSocketFloat", 0.0, (-8.0, 8.0)),
)
OUTPUTS = (("Shader", "NodeSocketShader"), ("Color", "NodeSocketColor"), ("Darkness", "NodeSocketFloat"))

# Driver of the pixel footprint: world units per pixel at view depth 1 (perspective) or per pixel (ortho).
# Sensor fit AUTO = 0, HORIZONTAL = 1, VERTICAL = 2; camera type ORTHO = 1. Simple expressions only, so it
# runs without Python script execution.
# The floors keep a scene without a camera (every variable reads 0) from a division by zero on every
# frame: the footprint is then 0, as footprint() says.
# Times the stroke size factor (render.pipeline.stroke_size_factor; Relative = item 0).
FOOTPRINT_EXPR = (
    "(os if ty == 1 else (sh if fit == 2 else sw) / max(lens, 1e-6))"
    " / max((ry if fit == 2 else (rx if fit == 1 else max(rx, ry))) * pct / 100, 1e-6)"
    f" * (max(ry * pct / 100 / {STROKE_SIZE_HEIGHT}, 1) if sz == 0 else 1)"
)
FOOTPRINT_VARS = (
    ("os", "camera.data.ortho_scale"),
    ("ty", "camera.data.type"),
    ("sw", "camera.data.sensor_width"),
    ("sh", "camera.data.sensor_height"),
    ("fit", "camera.data.sensor_fit"),
    ("lens", "camera.data.lens"),
    ("rx", "render.resolution_x"),
    ("ry", "render.resolution_y"),
    ("pct", "render.resolution_percentage"),
    ("sz", "tam_hatching.stroke_size"),
)


def is_hatching_group(tree: Any) -> bool:
    try:
        return tree is not None and tree.bl_idname == "ShaderNodeTree" and GROUP_KEY in tree
    except (ReferenceError, AttributeError, TypeError):
        return False


def srgb_encode(c: np.ndarray) -> np.ndarray:
    c = np.clip(c, 0.0, 1.0)
    return np.where(c <= 0.0031308, 12.92 * c, 1.055 * np.power(c, 1.0 / 2.4) - 0.055)


# --- building ------------------------------------------------------------------------------------------


class _Builder:
    """Small helpers over a node tree: numbers or sockets wherever an input is wanted."""

    def __init__(self, tree: Any) -> None:
        self.tree = tree
        self.col = 0

    def node(self, kind: str, name: str | None = None, x: float | None = None, **props: Any) -> Any:
        n = self.tree.nodes.new(kind)
        if name:
            n.name = n.label = name
        for k, v in props.items():
            setattr(n, k, v)
        self.col += 1
        n.location = (x if x is not None else 180.0 * (self.col // 12), -120.0 * (self.col % 12))
        return n

    def feed(self, socket: Any, value: Any) -> None:
        if hasattr(value, "is_output"):
            self.tree.links.new(value, socket)
        elif value is not None:
            socket.default_value = value

    def math(self, op: str, a: Any, b: Any = None, c: Any = None, clamp: bool = False) -> Any:
        n = self.node("ShaderNodeMath", operation=op, use_clamp=clamp)
        for sock, v in zip(n.inputs, (a, b, c), strict=False):
            self.feed(sock, v)
        return n.outputs[0]

    def vmath(self, op: str, a: Any, b: Any = None, c: Any = None, scale: Any = None) -> Any:
        n = self.node("ShaderNodeVectorMath", operation=op)
        self.feed(n.inputs[0], a)
        self.feed(n.inputs[1], b)
        self.feed(n.inputs[2], c)
        if scale is not None:
            self.feed(n.inputs["Scale"], scale)
        return n.outputs["Value"] if op in ("DOT_PRODUCT", "LENGTH", "DISTANCE") else n.outputs["Vector"]

    def mix(self, data_type: str, fac: Any, a: Any, b: Any, blend: str = "MIX") -> Any:
        n = self.node("ShaderNodeMix", data_type=data_type, blend_type=blend, clamp_factor=True)
        suffix = {"FLOAT": "Float", "RGBA": "Color", "VECTOR": "Vector"}[data_type]
        by_id = {s.identifier: s for s in n.inputs}
        self.feed(by_id["Factor_Float"], fac)
        self.feed(by_id[f"A_{suffix}"], a)
        self.feed(by_id[f"B_{suffix}"], b)
        return next(s for s in n.outputs if s.identifier == f"Result_{suffix}")

    def xyz(self, x: Any, y: Any, z: Any = 0.0) -> Any:
        n = self.node("ShaderNodeCombineXYZ")
        for sock, v in zip(n.inputs, (x, y, z), strict=True):
            self.feed(sock, v)
        return n.outputs[0]

    def map_range(self, value: Any, a: float, b: float) -> Any:
        """(value - a) / (b - a), clamped to [0, 1] (b < a ramps down)."""
        n = self.node("ShaderNodeMapRange", clamp=True)
        self.feed(n.inputs["Value"], value)
        n.inputs["From Min"].default_value, n.inputs["From Max"].default_value = a, b
        n.inputs["To Min"].default_value, n.inputs["To Max"].default_value = 0.0, 1.0
        return n.outputs["Result"]


def set_curve(curve: Any, xs: np.ndarray, ys: np.ndarray) -> None:
    """Make a CurveMap the polyline through (xs, ys): vector handles, so the table is linear between knots."""
    pts = curve.points
    while len(pts) > 2:
        pts.remove(pts[-1])
    pts[0].location = (float(xs[0]), float(ys[0]))
    pts[-1].location = (float(xs[-1]), float(ys[-1]))
    for x, y in zip(xs[1:-1], ys[1:-1], strict=True):
        pts.new(float(x), float(y))
    for p in pts:
        p.handle_type = "VECTOR"


def _curve_node(b: _Builder, kind: str, name: str, xs: np.ndarray, ys: np.ndarray) -> Any:
    n = b.node(kind, name)
    mapping = n.mapping
    mapping.use_clip = True
    mapping.extend = "HORIZONTAL"
    curve = mapping.curves[3] if kind == "ShaderNodeRGBCurve" else mapping.curves[0]
    set_curve(curve, xs, ys)
    mapping.update()
    return n


def _thin(xs: np.ndarray, ys: np.ndarray, n: int = 96) -> tuple[np.ndarray, np.ndarray]:
    """At most n knots of a polyline, evenly spaced along it (so steep and flat parts both keep detail)."""
    if len(xs) <= n:
        return xs, ys
    seg = np.hypot(np.diff(xs), np.diff(ys))
    arc = np.concatenate([[0.0], np.cumsum(seg)])
    idx = np.unique(np.searchsorted(arc, np.linspace(0.0, arc[-1], n)).clip(0, len(xs) - 1))
    return xs[idx], ys[idx]


def slice_position_curve(tones: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Darkness -> slice position / T (T slices after paper): position k at tone k, paper (0) at darkness 0.

    The GLSL's tone LUT in slice units: slice centres are hit exactly at their measured tones.
    """
    t = np.maximum.accumulate(np.clip(np.asarray(tones, np.float64), 0.0, 1.0))
    n = len(t)
    xs = np.concatenate([[0.0], t])
    ys = np.arange(n + 1) / n
    if xs[-1] < 1.0:
        xs, ys = np.append(xs, 1.0), np.append(ys, 1.0)
    # Equal tones: keep the later knot (the darker slice wins), as np.interp in the LUT does.
    keep = np.append(np.diff(xs) > 1e-9, True)
    return xs[keep], ys[keep]


def new_group(name: str) -> Any:
    ng = bpy.data.node_groups.new(name, "ShaderNodeTree")
    iface = ng.interface
    for out_name, kind in OUTPUTS:
        iface.new_socket(out_name, in_out="OUTPUT", socket_type=kind)
    for in_name, kind, default, limits in INPUTS:
        s = iface.new_socket(in_name, in_out="INPUT", socket_type=kind)
        if default is not None:
            s.default_value = default
        if limits is not None:
            s.min_value, s.max_value = limits
        if in_name == "Vector":
            s.hide_value = True
        if in_name == "Rotation" and hasattr(s, "subtype"):
            s.subtype = "ANGLE"
    ng[GROUP_KEY] = FORMAT
    if hasattr(ng, "description"):
        ng.description = "Hatching from a tonal art map, with the material's own EEVEE light and shade"
    return ng


def tam_levels(
    b: _Builder,
    atlases: list[pack.AtlasLevel],
    images: list[Any],
    centres: list[float],
    t: Any,
    lod: Any,
    dark: Any,
) -> Any:
    """The TAM's reflectance at tile coordinates ``t`` for darkness ``dark``: each level's two slices around
    the tone blended, the levels blended as hat functions of ``lod`` around their centres (clamped at both
    ends).
    """
    refl = None
    for lv, (atlas, image) in enumerate(zip(atlases, images, strict=True)):
        up = b.map_range(lod, centres[lv - 1], centres[lv]) if lv > 0 else None
        down = b.map_range(lod, centres[lv + 1], centres[lv]) if lv + 1 < len(atlases) else None
        w = up if down is None else down if up is None else b.math("MINIMUM", up, down)
        if w is None:
            w = 1.0  # a single level
        n_slices = atlas.tiles - 1
        pos_curve = _curve_node(
            b, "ShaderNodeFloatCurve", f"Tone to Slice L{atlas.size}", *slice_position_curve(atlas.tones)
        )
        b.feed(pos_curve.inputs["Value"], dark)
        pos = b.math("MULTIPLY", pos_curve.outputs[0], float(n_slices))
        i0 = b.math("MINIMUM", b.math("FLOOR", pos), float(max(n_slices - 1, 0)))
        f = b.math("SUBTRACT", pos, i0)
        pitch = float(atlas.size + 2)
        h, wpx = atlas.image.shape[:2]
        tex = []
        for i in (i0, b.math("ADD", i0, 1.0)):
            col = b.math("MODULO", i, float(atlas.cols))
            row = b.math("FLOOR", b.math("DIVIDE", b.math("ADD", i, 0.5), float(atlas.cols)))
            offset = b.xyz(b.math("MULTIPLY_ADD", col, pitch, 1.0), b.math("MULTIPLY_ADD", row, pitch, 1.0))
            px = b.vmath("MULTIPLY_ADD", t, (float(atlas.size), float(atlas.size), 0.0), offset)
            uv = b.vmath("MULTIPLY", px, (1.0 / wpx, 1.0 / h, 0.0))
            node = b.node(
                "ShaderNodeTexImage",
                f"Atlas L{atlas.size}",
                image=image,
                interpolation="Closest",
                extension="EXTEND",
            )
            b.feed(node.inputs["Vector"], uv)
            tex.append(node.outputs["Color"])
        level = b.mix("RGBA", f, tex[0], tex[1])
        term = b.vmath("SCALE", level, scale=w)
        refl = term if refl is None else b.vmath("ADD", refl, term)
    return refl


def _luma_lookup(b: _Builder, lin: Any, image: Any) -> Any:
    """The colour lookup of the display luma at scene-linear colour ``lin``, as lib_tone.glsl's
    display_luma reads it: log-spaced per channel, trilinear (bilinear within a blue slice of the image,
    tam_images.lut_image, then between the two slices).
    """
    n = display_curve.LUT_N
    lo, hi = display_curve.LUT_LOG2
    k = (n - 1) / (hi - lo)
    sep = b.node("ShaderNodeSeparateXYZ")
    b.feed(sep.inputs[0], lin)
    pr, pg, pb = (
        b.math(
            "MINIMUM",
            b.math("MULTIPLY_ADD", b.math("LOGARITHM", b.math("MAXIMUM", c, 2.0**lo), 2.0), k, -lo * k),
            n - 1.0,
        )
        for c in sep.outputs[:3]
    )
    b0 = b.math("MINIMUM", b.math("FLOOR", pb), n - 2.0)
    f = b.math("SUBTRACT", pb, b0)
    u0 = b.math("MULTIPLY", b.math("ADD", b.math("MULTIPLY_ADD", b0, float(n), pr), 0.5), 1.0 / (n * n))
    v = b.math("MULTIPLY", b.math("ADD", pg, 0.5), 1.0 / n)
    vals = []
    for i, u in enumerate((u0, b.math("ADD", u0, 1.0 / n))):
        co = b.node("ShaderNodeCombineXYZ")
        b.feed(co.inputs[0], u)
        b.feed(co.inputs[1], v)
        tex = b.node("ShaderNodeTexImage", name=f"{LUT_NODE} {i}", interpolation="Linear", extension="EXTEND")
        tex.image = image
        b.feed(tex.inputs["Vector"], co.outputs[0])
        vals.append(tex.outputs["Color"])  # grey: any weights of its channels read the value
    corr = b.math("MULTIPLY_ADD", b.math("SUBTRACT", vals[1], vals[0]), f, vals[0])
    return b.math("SUBTRACT", corr, tam_images.LUT_OFFSET)


def build(
    ng: Any,
    atlases: list[pack.AtlasLevel],
    images: list[Any],
    curve: view_curve.ViewCurve,
    scene: Any,
    is_color: bool,
    lut_image: Any = None,
) -> Any:
    """(Re)build the inside of a hatching group; its interface, and so the links to it, stay as they are.
    ``lut_image``: tam_images.lut_image of ``curve.luma_lut`` (None: the grey curve per channel alone).
    """
    if ng.animation_data is not None:
        for fc in list(ng.animation_data.drivers):
            ng.animation_data.drivers.remove(fc)
    ng.nodes.clear()
    b = _Builder(ng)
    gin = b.node("NodeGroupInput", x=-400.0)
    gout = b.node("NodeGroupOutput", x=4000.0)
    size0 = atlases[0].size

    # 1. Tone.
    to_rgb = b.node("ShaderNodeShaderToRGB")
    b.feed(to_rgb.inputs["Shader"], gin.outputs["Shader"])
    lin = b.vmath("ADD", to_rgb.outputs["Color"], gin.outputs["Color"])
    x = b.vmath("SCALE", lin, scale=1.0 / curve.y_max)
    gam = b.node("ShaderNodeGamma")
    b.feed(gam.inputs["Color"], x)
    gam.inputs["Gamma"].default_value = 1.0 / view_curve.POWER
    fwd = _curve_node(b, "ShaderNodeRGBCurve", "View Transform", *_thin(curve.xs, curve.display))
    b.feed(fwd.inputs["Color"], gam.outputs[0])
    lum = b.node("ShaderNodeRGBToBW")
    b.feed(lum.inputs[0], fwd.outputs[0])
    shown = lum.outputs[0]
    if lut_image is not None:  # where the view mixes channels, as the engine's display_luma
        shown = b.math("ADD", shown, _luma_lookup(b, lin, lut_image))
    intensity = b.math("MINIMUM", shown, 1.0)
    d = b.math("SUBTRACT", 1.0, b.math("POWER", b.math("MAXIMUM", intensity, 0.0), gin.outputs["Tone Gamma"]))
    d = b.math(
        "MULTIPLY_ADD",
        b.math("SUBTRACT", d, 0.5),
        gin.outputs["Tone Contrast"],
        b.math("ADD", gin.outputs["Tone Offset"], 0.5),
        clamp=True,
    )
    dark = d

    # 2. Stroke space and level of detail.  Lapped patches (Unwrap for Hatching): per slot its coordinates
    # and weight, as the engine's hatch_lapped; an Attribute a mesh lacks reads 0, so without them the
    # weights sum to 0 and the Vector input alone is drawn, exactly as before (slot 0 takes it, with share
    # 1; slots 1 and 2 share 0 of the tone: paper).
    lap = []
    for k, attr in enumerate(LAPPED_ATTRIBUTES):
        node = b.node("ShaderNodeAttribute", f"Lapped {k}", attribute_type="GEOMETRY", attribute_name=attr)
        xyz = b.node("ShaderNodeSeparateXYZ")
        b.feed(xyz.inputs[0], node.outputs["Vector"])
        lap.append((b.vmath("MULTIPLY", node.outputs["Vector"], (1.0, 1.0, 0.0)), xyz.outputs["Z"]))
    total = b.math("ADD", b.math("ADD", lap[0][1], lap[1][1]), lap[2][1])
    has_lap = b.math("GREATER_THAN", total, 0.5)
    # Each weight less LAPPED_CUT, renormalized (hatch_lapped): most of the surface draws one slot.
    cut = [b.math("MAXIMUM", b.math("SUBTRACT", w, LAPPED_CUT), 0.0) for _, w in lap]
    norm = b.math("MAXIMUM", b.math("ADD", b.math("ADD", cut[0], cut[1]), cut[2]), 1e-8)
    slots = []
    for k, ((uv, _), c) in enumerate(zip(lap, cut, strict=True)):
        e = b.math("DIVIDE", c, norm)
        if k == 0:
            vec, share = b.mix("VECTOR", has_lap, gin.outputs["Vector"], uv), b.mix("FLOAT", has_lap, 1.0, e)
        else:
            vec, share = uv, b.math("MULTIPLY", e, has_lap)
        rot = b.node("ShaderNodeVectorRotate", rotation_type="Z_AXIS")
        b.feed(rot.inputs["Vector"], vec)
        b.feed(rot.inputs["Angle"], gin.outputs["Rotation"])
        rot.inputs["Center"].default_value = (0.0, 0.0, 0.0)
        slots.append((b.vmath("SCALE", rot.outputs[0], scale=gin.outputs["Stroke Scale"]), share))
    # The object's tile offset, as the engine's (pipeline.tile_vary); no UV islands or patches here.  Lapped
    # patches have none (each patch lies at its own place in the tile).
    tile = b.node("ShaderNodeAttribute", "Tile Offset", attribute_type="OBJECT", attribute_name=TILE_PROP)
    tile_offset = b.vmath("SCALE", tile.outputs["Vector"], scale=b.math("SUBTRACT", 1.0, has_lap))

    foot = b.node("ShaderNodeValue", "Footprint")
    ortho = b.node("ShaderNodeValue", "Orthographic")
    cam = b.node("ShaderNodeCameraData")
    depth = b.mix("FLOAT", ortho.outputs[0], cam.outputs["View Z Depth"], 1.0)
    dens = b.node("ShaderNodeAttribute", "UV Density", attribute_type="OBJECT", attribute_name=DENSITY_PROP)
    # Lapped coordinates are in object units: density 1.
    density = b.mix("FLOAT", has_lap, dens.outputs["Fac"], 1.0)
    scl = b.node("ShaderNodeAttribute", "Object Scale", attribute_type="OBJECT", attribute_name="scale")
    scale_len = b.vmath("LENGTH", b.vmath("ABSOLUTE", scl.outputs["Vector"]))
    mean_scale = b.math("MAXIMUM", b.math("DIVIDE", scale_len, math.sqrt(3.0)), 1e-8)
    geo = b.node("ShaderNodeNewGeometry")
    cos = b.math(
        "MAXIMUM",
        b.math("ABSOLUTE", b.vmath("DOT_PRODUCT", geo.outputs["Normal"], geo.outputs["Incoming"])),
        MIN_COS,
    )
    rho = b.math("MULTIPLY", b.math("MULTIPLY", foot.outputs[0], depth), density)
    rho = b.math("MULTIPLY", b.math("DIVIDE", rho, mean_scale), gin.outputs["Stroke Scale"])
    # As the engine's anisotropic level of detail (hatch_frag.glsl): the footprint's long axis (the short
    # one over the slant) over its anisotropy less 1, that clamped to 1..MAX_ANISO.
    aniso = b.math(
        "MINIMUM", b.math("MAXIMUM", b.math("SUBTRACT", b.math("DIVIDE", 1.0, cos), 1.0), 1.0), MAX_ANISO
    )
    rho = b.math("DIVIDE", b.math("DIVIDE", b.math("MULTIPLY", rho, float(size0)), cos), aniso)
    lod = b.math("ADD", b.math("LOGARITHM", b.math("MAXIMUM", rho, 1e-12), 2.0), gin.outputs["Level Bias"])
    centres = [math.log2(size0 / a.size) for a in atlases]

    # 3. Octaves (as hatch_frag.glsl's infinite zoom): beyond the levels' range the TAM is read at
    # st x 2^k, the two octaves nearest the footprint blended by sharing the tone in log-reflectance; inside
    # it k = 0 alone (the second octave's share is 0: paper).  Off with World stroke size (a driver).
    on = b.node("ShaderNodeValue", "Octaves")
    near = b.math("MULTIPLY", b.math("MAXIMUM", b.math("SUBTRACT", 0.0, lod), 0.0), on.outputs[0])
    far = b.math("MULTIPLY", b.math("MAXIMUM", b.math("SUBTRACT", lod, centres[-1]), 0.0), on.outputs[0])
    k0 = b.math("SUBTRACT", b.math("FLOOR", near), b.math("FLOOR", far))
    w1 = b.math("ADD", b.math("FRACT", near), b.math("FRACT", far))
    k1 = b.math("ADD", k0, b.math("SUBTRACT", b.math("SIGN", near), b.math("SIGN", far)))
    one_minus = b.math("SUBTRACT", 1.0, dark)

    def octave(wrapped: Any, offset_k: Any, k: Any, share: Any) -> tuple[Any, Any, Any]:
        """(tile coordinates, level of detail, darkness) of octave k of (wrapped) stroke space, taking
        ``share`` of the tone.
        """
        s = b.math("POWER", 2.0, k)
        offset = b.vmath(
            "SCALE", b.vmath("FRACTION", b.vmath("SCALE", (0.7548777, 0.5698403, 0.0), scale=k)), scale=16.0
        )
        # The object's tile offset after the scaling, as the engine adds it (levels_at).
        t = b.vmath("MULTIPLY_ADD", wrapped, b.xyz(s, s, s), b.vmath("ADD", offset, offset_k))
        # Beyond the range each octave reads one level, the finest or the coarsest, as the engine's.
        lod_k = b.math("ADD", lod, k)
        pinned = b.math(
            "ADD",
            lod_k,
            b.math("MULTIPLY", b.math("SIGN", near), b.math("MINIMUM", b.math("SUBTRACT", 0.0, lod_k), 0.0)),
        )
        pinned = b.math(
            "ADD",
            pinned,
            b.math(
                "MULTIPLY",
                b.math("SIGN", far),
                b.math("MAXIMUM", b.math("SUBTRACT", centres[-1], pinned), 0.0),
            ),
        )
        return b.vmath("FRACTION", t), pinned, b.math("SUBTRACT", 1.0, b.math("POWER", one_minus, share))

    # 4. The TAM, level by level, for each octave of each slot: every lookup takes its share of the tone
    # (slot share x octave share) and the reflectances multiply, as hatch_lapped and hatch_at do.
    refl = None
    for k, (st, slot_share) in enumerate(slots):
        offset_k = tile_offset if k == 0 else (0.0, 0.0, 0.0)
        # Wrapped before scaling as the engine's octave_st (float precision at fine octaves; the tile
        # repeats, so k = 0 reads the same), and offset by the same function of k.
        centred = b.vmath("ADD", b.vmath("SCALE", st, scale=1 / OCTAVE_WRAP), (0.5, 0.5, 0.0))
        wrapped = b.vmath("SUBTRACT", st, b.vmath("SCALE", b.vmath("FLOOR", centred), scale=OCTAVE_WRAP))
        for oct_k, share in ((k0, b.math("SUBTRACT", 1.0, w1)), (k1, w1)):
            t, lod_k, dark_k = octave(wrapped, offset_k, oct_k, b.math("MULTIPLY", share, slot_share))
            r = tam_levels(b, atlases, images, centres, t, lod_k, dark_k)
            refl = r if refl is None else b.mix("RGBA", 1.0, refl, r, blend="MULTIPLY")

    # 5. Colour and output.
    enc_x = np.linspace(0.0, 1.0, 257)
    encode = [
        _curve_node(b, "ShaderNodeRGBCurve", f"Display {n}", *_thin(enc_x, srgb_encode(enc_x)))
        for n in ("Paper", "Ink")
    ]
    b.feed(encode[0].inputs["Color"], gin.outputs["Paper"])
    b.feed(encode[1].inputs["Color"], gin.outputs["Ink"])
    if is_color:
        shown = b.mix("RGBA", 1.0, refl, encode[0].outputs[0], blend="MULTIPLY")
    else:
        fac = b.node("ShaderNodeSeparateXYZ")
        b.feed(fac.inputs[0], refl)
        shown = b.mix("RGBA", fac.outputs[0], encode[1].outputs[0], encode[0].outputs[0])
    inv = _curve_node(b, "ShaderNodeRGBCurve", "Inverse View Transform", *_thin(curve.display, curve.xs))
    b.feed(inv.inputs["Color"], shown)
    ungam = b.node("ShaderNodeGamma")
    b.feed(ungam.inputs["Color"], inv.outputs[0])
    ungam.inputs["Gamma"].default_value = view_curve.POWER
    linear = b.vmath("SCALE", ungam.outputs[0], scale=curve.y_max)
    emit = b.node("ShaderNodeEmission")
    b.feed(emit.inputs["Color"], linear)
    emit.inputs["Strength"].default_value = 1.0
    b.feed(gout.inputs["Shader"], emit.outputs[0])
    b.feed(gout.inputs["Color"], linear)
    b.feed(gout.inputs["Darkness"], dark)

    add_camera_drivers(ng, scene)
    ng[VIEW_KEY] = repr(curve.key)
    return ng


def add_camera_drivers(ng: Any, scene: Any) -> None:
    """Footprint and Orthographic follow the scene's camera and resolution (animated lenses too)."""
    targets = (
        ("Footprint", FOOTPRINT_EXPR),
        ("Orthographic", "1.0 if ty == 1 else 0.0"),
        ("Octaves", "0.0 if sz == 2 else 1.0"),  # World stroke size (item 2): the levels alone
    )
    for node_name, expr in targets:
        sock = ng.nodes[node_name].outputs[0]
        fc = sock.driver_add("default_value")
        drv = fc.driver
        drv.type = "SCRIPTED"
        drv.expression = expr
        for var_name, path in FOOTPRINT_VARS:
            v = drv.variables.new()
            v.name = var_name
            v.type = "SINGLE_PROP"
            v.targets[0].id_type = "SCENE"
            v.targets[0].id = scene
            v.targets[0].data_path = path
    # Current values now, for the first frame before the drivers ran.
    foot, is_ortho = footprint(scene)
    ng.nodes["Footprint"].outputs[0].default_value = foot
    ng.nodes["Orthographic"].outputs[0].default_value = 1.0 if is_ortho else 0.0
    size = getattr(getattr(scene, "tam_hatching", None), "stroke_size", "RELATIVE")
    ng.nodes["Octaves"].outputs[0].default_value = 0.0 if size == "WORLD" else 1.0


def revive_drivers(ng: Any, scene: Any) -> None:
    """Blender marks a driver invalid for good when a target path fails (no camera when it first ran); once
    the scene has a camera, setting the expression again clears the mark.
    """
    if scene.camera is None or ng.animation_data is None:
        return
    for fc in ng.animation_data.drivers:
        if not fc.driver.is_valid:
            fc.driver.expression = fc.driver.expression


def footprint(scene: Any) -> tuple[float, bool]:
    """What the drivers compute (world units per pixel at depth 1, or per pixel for ortho, times the stroke
    size factor), in Python.
    """
    cam = scene.camera
    if cam is None or cam.type != "CAMERA":
        return 0.0, False
    data, r = cam.data, scene.render
    pct = r.resolution_percentage / 100.0
    fit = data.sensor_fit
    res = (
        r.resolution_y
        if fit == "VERTICAL"
        else r.resolution_x
        if fit == "HORIZONTAL"
        else max(r.resolution_x, r.resolution_y)
    ) * pct
    size = stroke_size_factor(getattr(scene, "tam_hatching", None), r.resolution_y * pct)
    if data.type == "ORTHO":
        return data.ortho_scale / res * size, True
    sensor = data.sensor_height if fit == "VERTICAL" else data.sensor_width
    return sensor / data.lens / res * size, False
