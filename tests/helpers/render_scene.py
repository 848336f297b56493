"""Shared helpers of the render tests (tests/render).

Render tests run real headless renders of the TAM_HATCHING engine in a child Blender process
(helpers/blender.py run_bpy) and read back the PNGs Blender saved.  SCENE_PRELUDE is prepended to their
snippets (files under helpers/snippets/, read by snippet(name)): it enables the add-on from the checkout and
defines helpers to build small scenes.
Test TAMs are generated once per pytest process (plain numpy) and handed to children as .tam files.
"""

from __future__ import annotations

from functools import cache
from pathlib import Path

import numpy as np

TEST_TONES = 63  # darkest tone 63/64: within 0.02 of darkness 1
TEST_SIZES = (128, 64, 32)

SCENE_PRELUDE = "\n" + (Path(__file__).parent / "snippets" / "scene_prelude.py").read_text(encoding="utf-8")


@cache
def _tam_path(
    directory: str, style: str, tones: int, sizes: tuple[int, ...], seed: int, palette: str
) -> Path:
    from tam_hatching.core import tamfile
    from tam_hatching.core.generate import generate

    tam = generate(style, tones=tones, sizes=sizes, seed=seed, palette=palette or None)
    name = f"{style}-{tones}-{'x'.join(map(str, sizes))}-{seed}{palette.replace('#', '')}.tam"
    return tamfile.save(tam, Path(directory) / name)


_TAM_DIR: list[Path] = []


def tam_file(
    tmp_path_factory,
    style: str = "hatch",
    tones: int = TEST_TONES,
    sizes: tuple[int, ...] = TEST_SIZES,
    seed: int = 1,
    palette: str = "",
) -> Path:
    """A generated TAM saved as a .tam file, made once per pytest process and parameter set."""
    if not _TAM_DIR:
        _TAM_DIR.append(tmp_path_factory.mktemp("tams"))
    return _tam_path(str(_TAM_DIR[0]), style, tones, tuple(sizes), seed, palette)


def read_png(path: str | Path) -> np.ndarray:
    from PIL import Image

    return np.asarray(Image.open(path))


def darkness(path: str | Path) -> np.ndarray:
    """Per-pixel darkness 1 - value / 255 of a saved render (mean of RGB)."""
    img = read_png(path)[..., :3].astype(np.float64) / 255.0
    return 1.0 - img.mean(axis=2)


def stroke_width(d: np.ndarray) -> float:
    """Median stroke width on screen, pixels, over the 32 px blocks with strokes (measure.stroke_widths)."""
    from tam_hatching.core import measure

    return float(np.median(measure.stroke_widths(d).widths))


def enlarged(d: np.ndarray) -> np.ndarray:
    """The middle half of an image enlarged 2x (nearest pixel): what a level of detail one level too coarse
    draws, a control for the stroke-size measures.
    """
    h, w = d.shape
    return np.kron(d[h // 4 : h // 4 + h // 2, w // 4 : w // 4 + w // 2], np.ones((2, 2)))


def stroke_spacing(d: np.ndarray) -> float:
    """Dominant stroke spacing in pixels: image size over the power-weighted mean radial frequency."""
    n = d.shape[0]
    w = np.hanning(n)
    spec = np.abs(np.fft.fftshift(np.fft.fft2((d - d.mean()) * w[:, None] * w))) ** 2
    y, x = np.indices(spec.shape) - n // 2
    r = np.hypot(x, y)
    band = (r >= 3) & (r <= n // 2)
    return n / ((r[band] * spec[band]).sum() / spec[band].sum())


def blur(a: np.ndarray, sigma: float) -> np.ndarray:
    """Separable Gaussian blur, edges extended."""
    r = int(np.ceil(3.0 * sigma))
    k = np.exp(-0.5 * (np.arange(-r, r + 1) / sigma) ** 2)
    k /= k.sum()
    for axis in (0, 1):
        pad = [(r, r) if i == axis else (0, 0) for i in range(2)]
        p = np.pad(a, pad, mode="edge")
        a = np.apply_along_axis(lambda v: np.convolve(v, k, mode="valid"), axis, p)
    return a


def compare(eevee_png: str, tam_png: str) -> tuple[float, np.ndarray, np.ndarray, np.ndarray]:
    """(mean |blurred tone difference| over EEVEE's surface, EEVEE luminance, TAM luminance, mask)."""
    ee = read_png(eevee_png).astype(np.float64) / 255.0
    tam = read_png(tam_png).astype(np.float64) / 255.0
    mask = ee[..., 3] > 0.99
    lum_ee = ee[..., :3] @ np.array([0.2126, 0.7152, 0.0722])
    b_ee, b_tam = blurred_pair(lum_ee, tam[..., :3].mean(axis=2), mask)
    return float(np.abs(b_ee - b_tam)[mask].mean()), b_ee, b_tam, mask


def blurred_pair(lum_ee: np.ndarray, lum_tam: np.ndarray, mask: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """EEVEE's and the TAM's luminance blurred within the mask (a normalized convolution)."""
    sigma = 0.015 * lum_ee.shape[1]
    # Normalized convolution: the blur only mixes pixels of the mask.
    m = mask.astype(np.float64)
    wsum = np.maximum(blur(m, sigma), 1e-6)
    return blur(lum_ee * m, sigma) / wsum, blur(lum_tam * m, sigma) / wsum
