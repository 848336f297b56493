"""Packed threshold and six-tone textures cached on disk, so a render process does not pack them again.

Threshold packing takes most of a second for the default TAM (64 tones, 256..32), which a farm that
renders one frame per process would pay on every frame.  A cached pack is keyed by everything that
changes its bytes: the TAM's content (tones and images), the packing parameters, the source of the
modules that pack (pack.py and what it calls) and numpy's version (its random generator draws the
threshold positions).  An unreadable or mismatched file is packed again and replaced; a folder that
cannot be written only costs the time.  No bpy: the caller names the folder.
"""

from __future__ import annotations

import hashlib
import os
import tempfile
import zipfile
from functools import lru_cache
from pathlib import Path

import numpy as np

from . import pack
from .tam import Tam

_PACK_MODULES = ("pack", "tam", "raster")  # the code whose output is cached
FORMAT = 1  # bumped when this file's layout changes
KEEP_FILES = 64  # packs kept per folder (the oldest go): a TAM edited many times leaves one per version


@lru_cache(maxsize=1)
def pack_fingerprint() -> str:
    """Hash of the packing code's source and numpy's version."""
    h = hashlib.blake2b(f"{np.__version__} {FORMAT}".encode(), digest_size=8)
    here = Path(__file__).parent
    for name in _PACK_MODULES:
        h.update((here / f"{name}.py").read_bytes())
    return h.hexdigest()


def tam_content_key(tam: Tam) -> str:
    """Hash of a TAM's tones and images (what packing and the GPU textures read), memoized on the TAM.
    Images are uint8 (Tam checks), so their shapes and bytes say all. The EEVEE groups keep it in saved
    files: its formula stays.
    """
    cached = getattr(tam, "_tam_hatching_hash", None)
    if cached is not None:
        return str(cached)
    h = hashlib.blake2b(digest_size=16)
    h.update(np.asarray(tam.tones, np.float64).tobytes())
    for img in tam.images:
        h.update(str(img.shape).encode())
        h.update(np.ascontiguousarray(img).tobytes())
    key = h.hexdigest()
    try:
        object.__setattr__(tam, "_tam_hatching_hash", key)  # memo: images are not edited in place
    except AttributeError:
        pass
    return key


def _key(kind: str, tam: Tam, params: tuple) -> str:
    payload = repr((kind, tam_content_key(tam), params, pack_fingerprint())).encode()
    return hashlib.blake2b(payload, digest_size=16).hexdigest()


def _load(path: Path) -> dict[str, np.ndarray] | None:
    try:
        with np.load(path, allow_pickle=False) as z:
            return {name: z[name] for name in z.files}
    except (OSError, ValueError, EOFError, zipfile.BadZipFile):
        return None


def _save(path: Path, arrays: dict[str, np.ndarray]) -> None:
    """Write atomically (a reader never sees half a file); a folder that cannot be written is skipped."""
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=path.parent, suffix=".tmp")
        try:
            with os.fdopen(fd, "wb") as f:
                np.savez(f, **arrays)
            os.replace(tmp, path)
        finally:
            if os.path.exists(tmp):
                os.unlink(tmp)
        packs = sorted(path.parent.glob("*.npz"), key=lambda p: p.stat().st_mtime)
        for old in packs[:-KEEP_FILES]:
            old.unlink(missing_ok=True)
    except OSError:
        pass


def _levels_fit(arrays: dict[str, np.ndarray], tam: Tam, shape: tuple[int, ...]) -> bool:
    """The file holds one uint8 array per level of the TAM's sizes, shaped (shape[0], s, s, shape[1])."""
    for i, s in enumerate(tam.sizes):
        a = arrays.get(f"level{i}")
        if a is None or a.dtype != np.uint8 or a.shape != (shape[0], s, s, shape[1]):
            return False
    return True


def thresholds(
    tam: Tam,
    seed: int = 0,
    folder: Path | None = None,
    bins: int = pack.MAX_BINS,
    power: float = pack.BIN_POWER,
) -> pack.ThresholdPack:
    """``pack.thresholds`` through the cache in ``folder`` (None: no cache)."""
    if folder is None:
        return pack.thresholds(tam, seed=seed, bins=bins, power=power)
    path = Path(folder) / f"thresholds-{_key('thresholds', tam, (int(seed), int(bins), float(power)))}.npz"
    arrays = _load(path) if path.exists() else None
    if (
        arrays is not None
        and _levels_fit(arrays, tam, (4, 4))
        and {"bin_edges", "edge_tones"} <= set(arrays)
        and arrays["edge_tones"].shape == (len(tam.sizes), pack.EDGE_SAMPLES)  # one row per level
    ):
        levels = [arrays[f"level{i}"] for i in range(len(tam.sizes))]
        return pack.ThresholdPack(levels, arrays["bin_edges"], arrays["edge_tones"])
    tp = pack.thresholds(tam, seed=seed, bins=bins, power=power)
    stored = {f"level{i}": a for i, a in enumerate(tp.levels)}
    _save(path, {**stored, "bin_edges": tp.bin_edges, "edge_tones": tp.edge_tones})
    return tp


def six_tone(tam: Tam, folder: Path | None = None) -> pack.SixPack:
    """``pack.six_tone`` through the cache in ``folder`` (None: no cache)."""
    if folder is None:
        return pack.six_tone(tam)
    path = Path(folder) / f"six-{_key('six', tam, ())}.npz"
    arrays = _load(path) if path.exists() else None
    if arrays is not None and _levels_fit(arrays, tam, (2, 3)) and {"tones", "columns"} <= set(arrays):
        levels = [arrays[f"level{i}"] for i in range(len(tam.sizes))]
        return pack.SixPack(levels, arrays["tones"], arrays["columns"])
    sp = pack.six_tone(tam)
    stored = {f"level{i}": a for i, a in enumerate(sp.levels)}
    _save(path, {**stored, "tones": sp.tones, "columns": sp.columns})
    return sp


def volume_edge_tones(tam: Tam, vp: pack.VolumePack, folder: Path | None = None) -> np.ndarray:
    """(levels, EDGE_SAMPLES) ``pack.volume_edge_tones`` of a grey volume pack of `tam`, through the cache in
    ``folder`` (None: no cache): measuring them reads every slice (a third of a second at 512 px).
    """
    if folder is None:
        return np.stack([pack.volume_edge_tones(lv[..., 0]) for lv in vp.levels])
    path = Path(folder) / f"volume-edges-{_key('volume_edges', tam, (vp.layout,))}.npz"
    arrays = _load(path) if path.exists() else None
    shape = (len(tam.sizes), pack.EDGE_SAMPLES)
    if arrays is not None and "edge_tones" in arrays and arrays["edge_tones"].shape == shape:
        return arrays["edge_tones"]
    edge = np.stack([pack.volume_edge_tones(lv[..., 0]) for lv in vp.levels])
    _save(path, {"edge_tones": edge})
    return edge
