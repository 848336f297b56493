"""Upload of packed TAMs to GPU textures, cached by TAM content.

Python-made GPU textures are linearly filtered, clamp-to-edge and have one mip level, so:
- the shader picks and blends levels from UV derivatives; all levels lie in one texture, an atlas
  (``atlas_origins``: the finest at the left, the others stacked in a column to its right), since a
  sampler per level costs every lookup all of them on a SIMD rasterizer (llvmpipe runs every branch of
  the shader's choice of sampler: the demo's frame took 1.8x as long);
- every tile gets a one-texel border copied from the opposite edge ("wrap padding"), so bilinear
  filtering with clamp-to-edge still wraps around the tile: the shader samples at (t * s + 1) / (s + 2);
- rows are flipped: TAM image row 0 is the top of the tile (v = 1), texture row 0 is v = 0.

Array preparation is plain numpy (``volume_arrays``, ``tone_lut``, ``threshold_arrays``, ``six_arrays``)
and testable without a GPU; ``get_textures`` uploads them (GPU context needed).
"""

from __future__ import annotations

from collections import OrderedDict
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..assets.datablocks import cache_dir
from ..core import pack, pack_cache
from ..core.tam import Tam, darkness
from .shaders import CURVE_SIZE, LUT_SIZE, MAX_LEVELS

CACHE_LIMIT = 12  # TAM uploads kept per process (a 64-tone 512^2 volume is ~22 MB of R8)


def wrap_pad(a: np.ndarray, h_axis: int, w_axis: int) -> np.ndarray:
    """One texel of toroidal border on the two spatial axes."""
    pad = [(0, 0)] * a.ndim
    pad[h_axis] = (1, 1)
    pad[w_axis] = (1, 1)
    return np.pad(a, pad, mode="wrap")


def atlas_origins(sizes: list[tuple[int, int]]) -> tuple[list[tuple[int, int]], tuple[int, int]]:
    """Where each of ``sizes`` ((width, height), borders included) lies in an atlas: the first at the origin,
    the rest stacked from the bottom in a column to its right; (origins (x, y), (atlas width, height)).
    lib_tone.glsl (tile_coord, modulation_level) reads this layout.
    """
    origins = [(0, 0)]
    x, y = sizes[0][0], 0
    for _w, h in sizes[1:]:
        origins.append((x, y))
        y += h
    col_w = max((w for w, _h in sizes[1:]), default=0)
    return origins, (x + col_w, max(sizes[0][1], y))


def atlas(levels: list[np.ndarray], h_axis: int, w_axis: int, fill: float = 0.0) -> np.ndarray:
    """``levels`` (equal but for their two spatial axes) in one array, as ``atlas_origins`` lays them."""
    sizes = [(a.shape[w_axis], a.shape[h_axis]) for a in levels]
    origins, (w, h) = atlas_origins(sizes)
    shape = list(levels[0].shape)
    shape[h_axis], shape[w_axis] = h, w
    out = np.full(shape, fill, levels[0].dtype)
    for a, (x0, y0) in zip(levels, origins, strict=True):
        idx = [slice(None)] * a.ndim
        idx[h_axis] = slice(y0, y0 + a.shape[h_axis])
        idx[w_axis] = slice(x0, x0 + a.shape[w_axis])
        out[tuple(idx)] = a
    return out


def _flip_rows(a: np.ndarray, h_axis: int) -> np.ndarray:
    return np.flip(a, axis=h_axis)


def slice_darkness(stack: np.ndarray) -> np.ndarray:
    """Mean darkness (1 - value/255, Rec. 709 luma for RGB) of each slice of a (T, s, s, C) uint8 stack."""
    return darkness(stack[..., 0], False) if stack.shape[-1] == 1 else darkness(stack[..., :3], True)


def volume_arrays(vp: Any) -> list[np.ndarray]:
    """Per level float32 (T_l + 1, s + 2, s + 2, C) in [0, 1]: a blank paper slice, then the TAM slices."""
    out = []
    for stack in vp.levels:
        t, s, c = stack.shape[0], stack.shape[1], stack.shape[3]
        # Filled in place (a 512 px level of 64 tones is 69 MB of float32), then scaled in one contiguous
        # pass: a ufunc reading the flipped uint8 stack directly is 30x slower.
        vol = np.empty((t + 1, s + 2, s + 2, c), np.float32)
        vol[0] = 255.0
        vol[1:, 1:-1, 1:-1] = _flip_rows(stack, 1)
        vol[1:, 0, 1:-1], vol[1:, -1, 1:-1] = vol[1:, -2, 1:-1], vol[1:, 1, 1:-1]  # wrapped border rows
        vol[1:, :, 0], vol[1:, :, -1] = vol[1:, :, -2], vol[1:, :, 1]  # and columns, with the corners
        out.append(np.divide(vol, np.float32(255.0), out=vol))
    return out


def tone_lut(level_tones: list[np.ndarray], size: int = LUT_SIZE, depth: int | None = None) -> np.ndarray:
    """(L, size) float32: for darkness d = j / (size - 1), the r coordinate of each level's volume.

    Level l has T_l + 1 slices (paper first) of the atlas's D (``depth``, default T_l + 1), slice centres
    at (k + 0.5) / D.  r is piecewise linear through (0, centre of paper) and (tone_i, centre of slice
    i + 1), and clamps at the level's darkest slice: r hits every slice centre exactly at its tone (Webb
    2002's border-interpolation correction).
    """
    d = np.linspace(0.0, 1.0, size)
    rows = []
    for tones in level_tones:
        knots = pack.tone_knots(tones)
        rows.append(np.interp(d, knots, (np.arange(len(knots)) + 0.5) / (depth or len(knots))))
    return np.asarray(rows, dtype=np.float32)


def volume_tones(vp: Any) -> list[np.ndarray]:
    """The darkness each slice really has in the packed data: what the tone LUT maps through."""
    return [slice_darkness(stack) for stack in vp.levels]


def threshold_arrays(tp: Any) -> list[np.ndarray]:
    """Per level float32 (4, s + 2, s + 2, 4): the four RGBA threshold textures as array layers."""
    out = []
    for lv in tp.levels:
        padded = wrap_pad(_flip_rows(lv, 1), 1, 2)
        out.append(np.ascontiguousarray(padded, dtype=np.float32) / np.float32(255.0))
    return out


def six_arrays(sp: Any) -> list[np.ndarray]:
    """Per level float32 (2, s + 2, s + 2, 4): tones 0-2 and 3-5 in RGB, alpha 1."""
    out = []
    for lv in sp.levels:
        rgba = np.concatenate([lv, np.full((*lv.shape[:-1], 1), 255, np.uint8)], axis=-1)
        out.append(np.ascontiguousarray(wrap_pad(_flip_rows(rgba, 1), 1, 2), dtype=np.float32) / 255.0)
    return out


@dataclass
class TamTextures:
    """GPU-side TAM of one scheme: what a hatch shader binds."""

    scheme: str
    sizes: tuple[int, ...]
    atlas: Any  # every level (atlas_origins): 3D (tone on the third axis) or a 2D array (layers)
    is_color: bool = False
    lut: Any = None  # VOLUME: (LUT_SIZE x L) R32F darkness -> r
    edge_tones: np.ndarray | None = None  # VOLUME, THRESHOLD: (levels, EDGE_SAMPLES) lookup tones close up
    six_tones: np.ndarray | None = None  # BLEND6
    gpu_bytes: int = 0
    extra: dict[str, Any] = field(default_factory=dict)

    def bind(self, shader: Any) -> None:
        shader.uniform_sampler("tam_atlas", self.atlas)
        if self.lut is not None:
            shader.uniform_sampler("tone_lut", self.lut)


def _texture(arr: np.ndarray, fmt: str, kind: str) -> Any:
    """Upload float32 data: kind "2D" (h, w[, c]), "3D" (d, h, w[, c]) or "ARRAY" (layers, h, w[, c])."""
    import gpu

    buf = gpu.types.Buffer("FLOAT", arr.size, arr.ravel())
    if kind == "2D":
        h, w = arr.shape[:2]
        return gpu.types.GPUTexture((w, h), format=fmt, data=buf)
    n, h, w = arr.shape[:3]
    if kind == "ARRAY":
        return gpu.types.GPUTexture((w, h), layers=n, format=fmt, data=buf)
    return gpu.types.GPUTexture((w, h, n), format=fmt, data=buf)


def _limit_levels(tam: Tam) -> None:
    if len(tam.sizes) > MAX_LEVELS:
        raise ValueError(f"TAM has {len(tam.sizes)} levels; the shaders take at most {MAX_LEVELS}")


def _pack_folder() -> Path | None:
    """Where packed threshold and six-tone textures are cached: beside the built-in TAMs (so
    TAM_HATCHING_CACHE moves both), in a subfolder; None (no cache) where that cannot be had.
    """
    try:
        return cache_dir() / "packed"
    except OSError:
        return None


def build_textures(tam: Tam, scheme: str, layout: str = "full", seed: int = 0) -> TamTextures:
    """Pack and upload (no cache)."""
    _limit_levels(tam)
    if scheme == "VOLUME":
        vp = pack.volume(tam, layout)
        arrays = volume_arrays(vp)
        color = vp.levels[0].shape[-1] == 3
        # Levels of fewer slices (the paper layout) repeat their darkest: the tone LUT stops at it.
        depth = max(a.shape[0] for a in arrays)
        arrays = [np.concatenate([a, np.repeat(a[-1:], depth - len(a), axis=0)]) for a in arrays]
        vol = atlas(arrays, 1, 2, fill=1.0)
        del arrays
        if color:
            vol = np.concatenate([vol, np.ones((*vol.shape[:-1], 1), np.float32)], axis=-1)
            tex = _texture(vol, "RGBA8", "3D")
        else:
            vol = vol[..., 0]
            tex = _texture(vol, "R8", "3D")
        nbytes = vol.size
        lut = tone_lut(volume_tones(vp), depth=depth)
        # Colour TAMs are not cut close up (lib_edge.glsl).
        edge = None if color else pack_cache.volume_edge_tones(tam, vp, folder=_pack_folder())
        return TamTextures(
            "VOLUME",
            tuple(tam.sizes),
            tex,
            is_color=color,
            lut=_texture(lut, "R32F", "2D"),
            edge_tones=edge,
            gpu_bytes=nbytes + lut.size * 4,
        )
    if scheme == "THRESHOLD":
        tp = pack_cache.thresholds(tam, seed=seed, folder=_pack_folder())
        arr = atlas(threshold_arrays(tp), 1, 2)
        return TamTextures(
            "THRESHOLD",
            tuple(tam.sizes),
            _texture(arr, "RGBA8", "ARRAY"),
            edge_tones=np.asarray(tp.edge_tones, np.float32),
            gpu_bytes=arr.size,
        )
    if scheme == "BLEND6":
        sp = pack_cache.six_tone(tam, folder=_pack_folder())
        arr = atlas(six_arrays(sp), 1, 2, fill=1.0)
        # Weights blend toward the darkness the six images really have (finest level).
        grey = np.concatenate([np.moveaxis(sp.levels[0][0], -1, 0), np.moveaxis(sp.levels[0][1], -1, 0)])
        tones = slice_darkness(grey[..., None])
        tones = np.maximum.accumulate(np.maximum(tones, 1e-4)) + np.arange(6) * 1e-6
        return TamTextures(
            "BLEND6", tuple(tam.sizes), _texture(arr, "RGBA8", "ARRAY"), six_tones=tones, gpu_bytes=arr.size
        )
    raise ValueError(f"unknown scheme {scheme!r}")


_CACHE: OrderedDict[tuple, TamTextures] = OrderedDict()


def get_textures(tam: Tam, scheme: str, layout: str = "full", seed: int = 0) -> TamTextures:
    """Cached ``build_textures``: keyed by TAM content, scheme and packing options."""
    key = (
        pack_cache.tam_content_key(tam),
        scheme,
        layout if scheme == "VOLUME" else "",
        seed if scheme == "THRESHOLD" else 0,
    )
    hit = _CACHE.get(key)
    if hit is not None:
        _CACHE.move_to_end(key)
        return hit
    tex = build_textures(tam, scheme, layout, seed)
    _CACHE[key] = tex
    while len(_CACHE) > CACHE_LIMIT:
        _CACHE.popitem(last=False)
    return tex


def modulation_pyramid(lum: np.ndarray) -> np.ndarray:
    """(H, W) linear luminance (row 0 at the bottom, as Blender stores pixels) -> float32 texture of its
    mip pyramid, since Python-made textures have no mips: level 0 at the left, levels 1, 2, ... (sizes
    ``max(W >> k, 1) x max(H >> k, 1)``, box-filtered: the mean luminance of the texels a pixel covers)
    stacked from the bottom in a column to its right.  Every level has a one-texel wrapped border, so the
    bilinear lookup repeats the image as Blender's image textures do.  lib_tone.glsl reads this layout.
    """
    from PIL import Image

    lum = np.asarray(lum, np.float32)
    if lum.ndim != 2 or min(lum.shape) < 1:
        raise ValueError(f"modulation luminance must be a non-empty 2D array, got shape {lum.shape}")
    h0, w0 = lum.shape
    levels = [lum]
    k = 1
    while max(levels[-1].shape) > 1:
        w, h = max(w0 >> k, 1), max(h0 >> k, 1)
        smaller = Image.fromarray(levels[-1]).resize((w, h), Image.Resampling.BOX)
        levels.append(np.asarray(smaller, np.float32))
        k += 1
    return atlas([np.pad(lv, 1, mode="wrap") for lv in levels], 0, 1)


def modulation_levels(width: int, height: int) -> int:
    """Index of the last level of ``modulation_pyramid`` for a width x height image."""
    return max(int(width), int(height), 1).bit_length() - 1


@dataclass
class ModulationTexture:
    texture: Any  # R16F pyramid (modulation_pyramid)
    size: tuple[int, int]  # level 0, texels (width, height)
    last_level: int


_MODULATION: OrderedDict[Any, ModulationTexture] = OrderedDict()


def get_modulation(key: Any, luminance: Any) -> ModulationTexture:
    """The modulation pyramid cached under ``key`` (None: not cached); ``luminance()`` gives the (H, W)
    image when it must be built.
    """
    hit = _MODULATION.get(key) if key is not None else None
    if hit is not None:
        _MODULATION.move_to_end(key)
        return hit
    lum = np.asarray(luminance(), np.float32)
    tex = ModulationTexture(
        _texture(modulation_pyramid(lum), "R16F", "2D"),
        (lum.shape[1], lum.shape[0]),
        modulation_levels(lum.shape[1], lum.shape[0]),
    )
    if key is not None:
        _MODULATION[key] = tex
        while len(_MODULATION) > CACHE_LIMIT:
            _MODULATION.popitem(last=False)
    return tex


_WHITE: list[Any] = []


def white_texture() -> Any:
    """1x1 white 2D texture: the stand-in for an unused modulation image or shadow map."""
    if not _WHITE:
        _WHITE.append(_texture(np.ones((1, 1, 4), np.float32), "RGBA8", "2D"))
    return _WHITE[0]


def clear_cache() -> None:
    _CACHE.clear()
    _MODULATION.clear()


_LUMA_LUTS: dict[int, tuple[Any, Any]] = {}


def luma_lut_texture(lut: Any) -> Any:
    """The (N, N, N) colour correction of the display luma as an R32F 3D texture (a 1 x 1 x 1 zero
    without one); cached per array.
    """
    if lut is None:
        lut = _ZERO_LUT
    hit = _LUMA_LUTS.get(id(lut))
    if hit is not None and hit[0] is lut:
        return hit[1]
    tex = _texture(np.ascontiguousarray(lut, np.float32), "R32F", "3D")
    if len(_LUMA_LUTS) > 8:
        _LUMA_LUTS.clear()
    _LUMA_LUTS[id(lut)] = (lut, tex)
    return tex


_ZERO_LUT = np.zeros((1, 1, 1), np.float32)

_CURVES: dict[int, tuple[Any, Any]] = {}


def display_curve_texture(curve: Any) -> Any:
    """(CURVE_SIZE x 2) R32F texture of a core.display_curve.DisplayCurve: row 0 the forward curve (even in
    log2 of scene-linear), row 1 log2 of the inverse (even in display value).  Cached per curve.
    """
    hit = _CURVES.get(id(curve))
    if hit is not None and hit[0] is curve:
        return hit[1]
    n = CURVE_SIZE
    inv = np.log2(np.maximum(curve.inverse_table(n), 2.0**-30))
    arr = np.stack([curve.log_table(n), inv]).astype(np.float32)
    tex = _texture(arr, "R32F", "2D")
    if len(_CURVES) > 8:
        _CURVES.clear()
    _CURVES[id(curve)] = (curve, tex)
    return tex
