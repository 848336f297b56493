"""Display transforms: display-referred values to the render result's scene-linear ones (the Standard
view's sRGB, or the inverse of the scene's measured curve), and images to the luminance the modulation uses.
"""

from __future__ import annotations

from functools import lru_cache
from typing import Any

import numpy as np
import numpy.typing as npt

from ..core.display_curve import standard_curve
from ..core.raster import LUMA
from . import color_management, gpu_textures


def _srgb_decode(c: np.ndarray) -> np.ndarray:
    c = np.clip(c, 0.0, 1.0).astype(np.float32, copy=False)
    out = np.power((c + np.float32(0.055)) * np.float32(1.0 / 1.055), np.float32(2.4))
    np.copyto(out, c * np.float32(1.0 / 12.92), where=c <= np.float32(0.04045))
    return out


@lru_cache(maxsize=1)
def _half_lut() -> np.ndarray:
    """SRGB decode of every float16 bit pattern (offscreen values are halfs: a table lookup is exact)."""
    halfs = np.arange(65536, dtype=np.uint32).astype(np.uint16).view(np.float16).astype(np.float32)
    return _srgb_decode(np.nan_to_num(halfs, nan=0.0, posinf=1.0, neginf=0.0))


def display_to_linear(rgba: npt.ArrayLike, halfs: bool = False, curve: Any = None) -> np.ndarray:
    """Display RGB -> render-result values (alpha kept): the inverse of the scene's display transform
    ``curve`` (a core.display_curve.DisplayCurve), or of the 'Standard' view when None.

    ``halfs``: the values are exactly float16 (read from the RGBA16F offscreen): use a lookup table.
    """
    if curve is not None:
        return color_management.display_to_scene_linear(rgba, curve, halfs)
    out = np.array(rgba, dtype=np.float32, copy=True)
    if halfs:
        out[..., :3] = _half_lut()[out[..., :3].astype(np.float16).view(np.uint16)]
    else:
        out[..., :3] = _srgb_decode(out[..., :3])
    return out


def image_luminance(image: Any) -> np.ndarray:
    """(H, W) scene-linear Rec. 709 luminance of an image, bottom row first (what the modulation uses).

    ``Image.pixels`` of a byte image holds its stored, display-encoded values: decoded here as Blender's
    own sRGB texture of it would be; float images and non-colour data are used as they are.
    """
    n = len(image.pixels)  # loads the image when it is not yet
    w, h = image.size
    if n == 0 or w * h * image.channels != n:
        raise ValueError(f"image {image.name!r} has no pixels")
    px = np.empty(n, np.float32)
    image.pixels.foreach_get(px)
    px = px.reshape(h, w, image.channels)
    rgb = px[..., :3] if image.channels >= 3 else np.repeat(px[..., :1], 3, axis=-1)
    if not image.is_float and not image.colorspace_settings.is_data:
        rgb = _srgb_decode(rgb)
    return rgb @ LUMA.astype(np.float32)


def modulation_texture(image: Any) -> gpu_textures.ModulationTexture | None:
    """An image's modulation pyramid, cached on what identifies its pixels (rebuilt while it has unsaved
    edits); None when it cannot be read (drawn unmodulated).
    """
    try:
        key = (
            None
            if image.is_dirty
            else (
                image.name_full,
                image.as_pointer(),
                tuple(image.size),
                image.filepath_raw,
                image.source,
                image.packed_file is not None,
                image.colorspace_settings.name,
                image.is_float,
            )
        )
        return gpu_textures.get_modulation(key, lambda: image_luminance(image))
    except (ValueError, RuntimeError, ReferenceError):
        return None


@lru_cache(maxsize=1)
def cached_standard_curve() -> Any:
    return standard_curve()
