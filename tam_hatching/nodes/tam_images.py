"""A TAM's volume-scheme atlases as packed images in the .blend (what the EEVEE node group samples).

One image per level (``pack.volume_atlas``): all tone slices of the level in a grid, each with a one-texel
wrapped border, 8 bits per channel, Non-Color (reflectance relative to paper, no colour transform), packed
as PNG so the file travels and the bytes survive save, reload and append exactly. Each image remembers the
TAM content it was made from (``HASH_KEY``), so an updated TAM rebuilds only what changed.
"""

from __future__ import annotations

from typing import Any

import bpy
import numpy as np

from ..core import pack
from ..core.tam import Tam

HASH_KEY = "tam_hatching_atlas_of"  # on an image: content hash of the TAM and level it holds


def image_name(tam_name: str, size: int) -> str:
    return f"TAM {tam_name} L{size}"


def _rgba(atlas: pack.AtlasLevel) -> np.ndarray:
    img = atlas.image
    rgb = np.repeat(img, 3, axis=2) if img.shape[2] == 1 else img
    rgba = np.concatenate([rgb, np.full((*rgb.shape[:2], 1), 255, np.uint8)], axis=2)
    return rgba.astype(np.float32) / np.float32(255.0)


def write_image(name: str, atlas: pack.AtlasLevel, key: str, image: Any = None) -> Any:
    """Create (or refill, when `image` is given) a packed 8-bit image holding `atlas`."""
    h, w = atlas.image.shape[:2]
    if image is not None and tuple(image.size) != (w, h):
        image.scale(w, h)
    if image is None:
        image = bpy.data.images.new(name, w, h, alpha=True, float_buffer=False)
    image.colorspace_settings.name = "Non-Color"
    image.alpha_mode = "NONE"
    image.pixels.foreach_set(_rgba(atlas).ravel())
    image.pack()
    image[HASH_KEY] = key
    return image


def level_images(
    tam: Tam,
    tam_name: str,
    tam_key: str,
    atlases: list[pack.AtlasLevel] | None = None,
    existing: list[Any] | None = None,
) -> list[Any]:
    """One image per level of `tam`; existing images whose stored key matches are kept as they are."""
    atlases = atlases if atlases is not None else pack.volume_atlas(tam)
    out = []
    for lv, atlas in enumerate(atlases):
        key = f"{tam_key}:{lv}"
        old = existing[lv] if existing and lv < len(existing) else None
        if old is not None and old.get(HASH_KEY) == key and old.library is None:
            out.append(old)
            continue
        usable = old if old is not None and old.library is None else None
        out.append(write_image(image_name(tam_name, atlas.size), atlas, key, usable))
    return out


def image_pixels(image: Any) -> np.ndarray:
    """The image's 8-bit pixels, (h, w, 4) uint8, row 0 at the bottom (for comparisons)."""
    w, h = image.size
    px = np.empty(w * h * 4, np.float32)
    image.pixels.foreach_get(px)
    return np.rint(px.reshape(h, w, 4) * 255.0).astype(np.uint8)


LUT_OFFSET = 0.125  # the colour lookup's values are stored as value + LUT_OFFSET (8 bits: 1/255 steps)


def lut_image(lut: np.ndarray, image: Any = None) -> Any:
    """A packed 8-bit image of a colour lookup (N, N, N) indexed [b, g, r] (color_management's
    luma_correction): N rows (g), N x N columns (r within the slice of b), each value + LUT_OFFSET.
    Refilled when ``image`` is given; the group reads it with eevee_group's lookup.
    """
    n = lut.shape[0]
    flat = np.transpose(lut, (1, 0, 2)).reshape(n, n * n)  # [g, b * n + r]
    v = np.clip(flat + LUT_OFFSET, 0.0, 1.0).astype(np.float32)
    rgba = np.stack([v, v, v, np.ones_like(v)], axis=-1)
    if image is not None and tuple(image.size) != (n * n, n):
        image.scale(n * n, n)
    if image is None:
        image = bpy.data.images.new("TAM luma lookup", n * n, n, alpha=True, float_buffer=False)
    image.colorspace_settings.name = "Non-Color"
    image.alpha_mode = "NONE"
    image.pixels.foreach_set(rgba.ravel())
    image.pack()
    return image
