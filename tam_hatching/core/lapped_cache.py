"""Lapped patches made on render, cached on disk by the mesh's content, so that the processes of a farm
(one frame each) and later sessions do not make them again.

A file holds one mesh's per-corner values (slots, corners, 3) float32. Its key hashes everything that
changes them: the base mesh's positions and faces, the patches' parameters, the source of the modules that
make them and numpy's version. An unreadable or mismatched file is made again and replaced; a folder that
cannot be written only costs the time. No bpy: the caller reads the mesh and names the folder.
"""

from __future__ import annotations

import hashlib
import os
import tempfile
import zipfile
from functools import lru_cache
from pathlib import Path

import numpy as np

_MODULES = ("mesh_geometry", "direction_field", "lapped")  # the code whose output is cached
FORMAT = 1  # bumped when the files' layout changes
KEEP_FILES = 256  # meshes kept per folder (the oldest go): each edit of a mesh leaves a file


@lru_cache(maxsize=1)
def code_fingerprint() -> str:
    """Hash of the patch-making code's source and numpy's version."""
    h = hashlib.blake2b(f"{np.__version__} {FORMAT}".encode(), digest_size=8)
    here = Path(__file__).parent
    for name in _MODULES:
        h.update((here / f"{name}.py").read_bytes())
    return h.hexdigest()


def mesh_key(arrays: tuple[np.ndarray, ...], params: tuple[object, ...]) -> str:
    """The cache key of a mesh's patches: its arrays (positions, face corners' vertices, faces' first
    corners: what the patches are made from), the parameters (repr'd) and the code's fingerprint.
    """
    h = hashlib.blake2b(digest_size=16)
    h.update(repr((params, code_fingerprint())).encode())
    for a in arrays:
        a = np.ascontiguousarray(a)
        h.update(f"{a.dtype.str}{a.shape}".encode())
        h.update(a.tobytes())
    return h.hexdigest()


def load(folder: Path, key: str, shape: tuple[int, ...]) -> np.ndarray | None:
    """The cached values of key, or None (no file, unreadable, or not finite float32 of shape)."""
    try:
        with np.load(folder / f"{key}.npz", allow_pickle=False) as z:
            values = z["corners"]
    except (OSError, ValueError, KeyError, EOFError, zipfile.BadZipFile):
        return None
    if values.dtype != np.float32 or values.shape != shape or not np.isfinite(values).all():
        return None
    out: np.ndarray = values
    return out


def save(folder: Path, key: str, values: np.ndarray) -> Path | None:
    """Write atomically (a reader never sees half a file); the path, or None where it cannot be written."""
    path = folder / f"{key}.npz"
    try:
        folder.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=folder, suffix=".tmp")
        try:
            with os.fdopen(fd, "wb") as f:
                np.savez(f, corners=np.asarray(values, np.float32))
            os.replace(tmp, path)
        finally:
            if os.path.exists(tmp):
                os.unlink(tmp)
        files = sorted(folder.glob("*.npz"), key=lambda p: p.stat().st_mtime)
        for old in files[:-KEEP_FILES]:
            old.unlink(missing_ok=True)
    except OSError:
        return None
    return path
