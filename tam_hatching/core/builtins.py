"""The built-in TAMs (hatch, crosshatch, stipple, arcs, chalk, colour stipple): their table, level sizes,
and a file cache keyed by everything that shapes them. No bpy: the Blender side only says which folder
(assets/datablocks.py ``cache_dir``), so a built-in can be made in a worker thread.
"""

from __future__ import annotations

import hashlib
import json
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from . import tamfile
from .generate import DEFAULT_CANDIDATES, generate, generator_fingerprint
from .styles import style_params
from .tam import MAX_SIZE, MIN_SIZE, Tam


@dataclass(frozen=True)
class Builtin:
    label: str
    style: str
    description: str
    palette: tuple[str, ...] | None = None


# A warm path light to dark (straw, ochre, brick, aubergine), after the paper's colour stipple gargoyle.
COLOR_STIPPLE_PALETTE = ("#f2d38a", "#d98b4a", "#8c3b2e", "#3a1f3d")

BUILTINS: dict[str, Builtin] = {
    "hatch": Builtin("Hatch", "hatch", "Parallel pen strokes in one direction"),
    "crosshatch": Builtin("Crosshatch", "crosshatch", "Hatching crossed by a second direction in the darks"),
    "stipple": Builtin("Stipple", "stipple", "Dots of ink"),
    "arcs": Builtin("Arcs", "arcs", "Short arcs in random orientations (no advancing front)"),
    "chalk": Builtin("Chalk", "chalk", "Broad grainy chalk and charcoal strokes; overlaps do not darken"),
    "color_stipple": Builtin(
        "Colour Stipple",
        "stipple",
        "Coloured dots along a warm path from straw to aubergine",
        COLOR_STIPPLE_PALETTE,
    ),
}


def builtin_sizes(resolution: int, levels: int) -> tuple[int, ...]:
    """Level sizes from a finest resolution (rounded down to a power of two) and a level count."""
    size = 1 << max(int(resolution).bit_length() - 1, 0)
    size = int(np.clip(size, MIN_SIZE, MAX_SIZE))
    return tuple(size >> i for i in range(max(int(levels), 1)) if size >> i >= MIN_SIZE)


def builtin_key(name: str, tones: int, sizes: tuple[int, ...], seed: int, candidates: int) -> str:
    spec = BUILTINS[name]
    # Everything that changes the bytes is in the key: the style's full parameters, the palette, the
    # generator's code (a new version regenerates) and the file format.
    payload = json.dumps(
        {
            "style": spec.style,
            "params": style_params(spec.style).to_json(),
            "palette": spec.palette,
            "tones": tones,
            "sizes": sizes,
            "seed": seed,
            "candidates": candidates,
            "format": tamfile.VERSION,
            "generator": generator_fingerprint(),
        },
        sort_keys=True,
    )
    digest = hashlib.blake2b(payload.encode(), digest_size=16).hexdigest()
    return f"{name}-t{tones}-s{'_'.join(map(str, sizes))}-{digest[:12]}"


def builtin_path(
    name: str,
    tones: int,
    sizes: tuple[int, ...],
    seed: int = 1,
    candidates: int = DEFAULT_CANDIDATES,
    *,
    folder: Path,
) -> Path:
    return folder / f"{builtin_key(name, tones, sizes, seed, candidates)}.tam"


def cached_builtin(
    name: str,
    tones: int,
    sizes: tuple[int, ...],
    seed: int = 1,
    candidates: int = DEFAULT_CANDIDATES,
    *,
    folder: Path,
) -> Tam | None:
    path = builtin_path(name, tones, sizes, seed, candidates, folder=folder)
    if not path.is_file():
        return None
    try:
        return tamfile.load(path)
    except ValueError:
        return None  # a damaged cache file is regenerated


def builtin_tam(
    name: str,
    tones: int = 64,
    sizes: tuple[int, ...] = (256, 128, 64, 32),
    seed: int = 1,
    candidates: int = DEFAULT_CANDIDATES,
    progress: Callable[[float], bool | None] | None = None,
    *,
    folder: Path,
) -> Tam:
    """A built-in TAM: from the cache `folder` (assets/datablocks.py ``cache_dir()``, which asks Blender),
    else generated (can take a minute) and cached there.
    """
    if name not in BUILTINS:
        raise ValueError(f"unknown built-in TAM {name!r} (choose from {', '.join(BUILTINS)})")
    tam = cached_builtin(name, tones, sizes, seed, candidates, folder=folder)
    if tam is not None:
        return tam
    spec = BUILTINS[name]
    t0 = time.perf_counter()
    tam = generate(
        spec.style,
        tones=tones,
        sizes=sizes,
        seed=seed,
        candidates=candidates,
        palette=list(spec.palette) if spec.palette else None,
        progress=progress,
    )
    tam.name = spec.label
    path = builtin_path(name, tones, sizes, seed, candidates, folder=folder)
    try:
        tamfile.save(tam, path)
        where = f"cached in {path}"
    except OSError as exc:  # a read-only cache: the TAM is still good for this process
        where = f"not cached ({exc})"
    levels = "/".join(map(str, sizes))
    print(
        f"TAM Hatching: generated built-in TAM {name!r} ({tones} tones, levels {levels}) "
        f"in {time.perf_counter() - t0:.1f} s, {where}",
        flush=True,
    )
    return tam
