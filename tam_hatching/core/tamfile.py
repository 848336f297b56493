"""The .tam file: a zip of .npy arrays and one JSON header. Round-trips bit-exactly.

Layout: `tam.json` (format name and version, sizes, style and its parameters, seed, palette, name),
`tones.npy`, `images/L<size>.npy` per level, and the stroke list under `strokes/`. Entries carry a fixed
timestamp so the same TAM always gives the same bytes.

Version 2 stores each level's tone stack as differences from the tone before (modulo 256): a tone is the
one before plus a few strokes, so the differences are mostly zero, which deflate packs tightly; version 1
stored the images themselves, and deflate's 32 KiB window cannot see the previous tone of a 256 px
level (64 KiB), so a 64-tone 256 px TAM took 3.7 MB instead of 1.1 MB. Both versions are read.
"""

from __future__ import annotations

import io
import json
import os
import zipfile
import zlib
from pathlib import Path

import numpy as np

from .strokes import StrokeArrays
from .tam import Tam

FORMAT = "tam_hatching.tam"
VERSION = 2
_STAMP = (1980, 1, 1, 0, 0, 0)
_STROKE_FIELDS = ("offsets", "points", "widths", "opacity", "colors")


def _npy(arr: np.ndarray) -> bytes:
    buf = io.BytesIO()
    np.save(buf, np.ascontiguousarray(arr), allow_pickle=False)
    return buf.getvalue()


def _tone_deltas(stack: np.ndarray) -> np.ndarray:
    out = np.array(stack, dtype=np.uint8, copy=True)
    np.subtract(stack[1:], stack[:-1], out=out[1:])  # uint8: wraps modulo 256, exactly invertible
    return out


def _tone_stack(deltas: np.ndarray) -> np.ndarray:
    if deltas.dtype != np.uint8:
        raise TypeError(f"tone differences must be uint8, got {deltas.dtype}")
    out = deltas.copy()
    for k in range(1, len(out)):  # tone by tone: contiguous slices, several times faster than cumsum here
        np.add(out[k - 1], deltas[k], out=out[k])
    return out


def to_bytes(tam: Tam) -> bytes:
    header = {
        "format": FORMAT,
        "format_version": VERSION,
        "sizes": list(tam.sizes),
        "tone_count": len(tam.tones),
        "color": tam.is_color,
        "style": tam.style,
        "params": tam.params,
        "seed": tam.seed,
        "palette": tam.palette,
        "name": tam.name,
        "has_strokes": tam.strokes is not None and tam.stroke_columns is not None,
    }
    entries = {
        "tam.json": json.dumps(header, indent=1, sort_keys=True).encode(),
        "tones.npy": _npy(tam.tones),
    }
    for size, img in zip(tam.sizes, tam.images, strict=True):
        entries[f"images/L{size}.npy"] = _npy(_tone_deltas(img))
    if tam.strokes is not None and tam.stroke_columns is not None:  # header["has_strokes"]
        for name in _STROKE_FIELDS:
            entries[f"strokes/{name}.npy"] = _npy(getattr(tam.strokes, name))
        entries["strokes/columns.npy"] = _npy(tam.stroke_columns)
        if tam.strokes.extends is not None:
            entries["strokes/extends.npy"] = _npy(tam.strokes.extends)
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", zipfile.ZIP_DEFLATED) as zf:
        for name, data in entries.items():
            info = zipfile.ZipInfo(name, _STAMP)
            info.compress_type = zipfile.ZIP_DEFLATED
            info.external_attr = 0o644 << 16
            zf.writestr(info, data)
    return buf.getvalue()


def from_bytes(data: bytes, source: str = "data") -> Tam:
    try:
        zf = zipfile.ZipFile(io.BytesIO(data))
    except zipfile.BadZipFile as exc:
        raise ValueError(f"{source} is not a TAM file (not a zip archive, or truncated)") from exc
    try:
        with zf:
            names = set(zf.namelist())
            if "tam.json" not in names:
                raise ValueError(f"{source} is not a TAM file (no tam.json)")
            header = json.loads(zf.read("tam.json"))
            if not isinstance(header, dict) or header.get("format") != FORMAT:
                raise ValueError(f"{source} is not a TAM file (format is {header.get('format')!r})")
            version = header.get("format_version")
            if not isinstance(version, int) or version > VERSION:
                raise ValueError(
                    f"{source} was written in TAM format version {version}; this tam_hatching reads up to "
                    f"version {VERSION}: update the add-on"
                )

            def arr(name: str) -> np.ndarray:
                if name not in names:
                    raise ValueError(f"{source} is damaged: {name} is missing")
                return np.load(io.BytesIO(zf.read(name)), allow_pickle=False)

            sizes = tuple(int(s) for s in header["sizes"])
            image = (lambda a: a) if version < 2 else _tone_stack
            strokes = columns = None
            if header.get("has_strokes"):
                strokes = StrokeArrays(
                    **{n: arr(f"strokes/{n}.npy") for n in _STROKE_FIELDS},
                    extends=arr("strokes/extends.npy") if "strokes/extends.npy" in names else None,
                )
                columns = arr("strokes/columns.npy")
            return Tam(
                sizes=sizes,
                tones=arr("tones.npy"),
                images=[image(arr(f"images/L{s}.npy")) for s in sizes],
                style=str(header.get("style", "custom")),
                params=dict(header.get("params") or {}),
                seed=int(header.get("seed", 0)),
                palette=header.get("palette"),
                strokes=strokes,
                stroke_columns=columns,
                name=str(header.get("name", "")),
            )
    except (
        zipfile.BadZipFile,
        zlib.error,
        EOFError,
        OSError,
        KeyError,
        TypeError,
        json.JSONDecodeError,
    ) as exc:
        raise ValueError(f"{source} is a damaged TAM file ({exc})") from exc


def save(tam: Tam, path: str | Path) -> Path:
    """Write atomically: a failed write never leaves a half file where a good one was."""
    path = Path(path)
    data = to_bytes(tam)
    tmp = path.with_name(f"{path.name}.{os.getpid()}.part")  # per process: two writers never share one
    try:
        tmp.write_bytes(data)
        tmp.replace(path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    return path


def load(path: str | Path) -> Tam:
    path = Path(path)
    if not path.is_file():
        raise ValueError(f"{path}: no such file")
    return from_bytes(path.read_bytes(), source=str(path))
