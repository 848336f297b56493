"""`scripts/tam`: generate, export, inspect TAM files from the command line (no Blender needed)."""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Sequence
from pathlib import Path

from . import images, measure, tamfile
from .generate import DEFAULT_CANDIDATES, DEFAULT_SIZES, generate
from .styles import SHADOW_FROM, STYLES


def _ints(text: str) -> list[int]:
    try:
        return [int(v) for v in text.split(",") if v.strip()]
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected comma-separated integers, got {text!r}") from None


def _floats(text: str) -> list[float]:
    try:
        return [float(v) for v in text.split(",") if v.strip()]
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected comma-separated numbers, got {text!r}") from None


def _tones(text: str) -> int | list[float]:
    if "," in text or "." in text:
        return _floats(text)
    try:
        return int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"expected a tone count or a list of darkness values, got {text!r}"
        ) from None


def _range(text: str) -> tuple[float, float]:
    vals = _floats(text)
    if len(vals) == 1:
        vals = vals * 2
    if len(vals) != 2:
        raise argparse.ArgumentTypeError(f"expected MIN,MAX, got {text!r}")
    return (vals[0], vals[1])


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="tam", description="Tonal art maps for hatching (Webb et al. 2002).")
    sub = p.add_subparsers(dest="command", required=True)

    g = sub.add_parser("generate", help="generate a TAM in a stroke style")
    g.add_argument("--style", default="hatch", help=f"one of {', '.join(STYLES)} (default hatch)")
    g.add_argument(
        "--tones", type=_tones, default=64, help="tone count (1-255) or darkness list (default 64)"
    )
    g.add_argument("--sizes", type=_ints, default=list(DEFAULT_SIZES), help="level sizes, finest first")
    g.add_argument("--seed", type=int, default=1)
    g.add_argument("--candidates", type=int, default=DEFAULT_CANDIDATES, help="candidates per stroke")
    g.add_argument("--palette", help="colour TAM: comma-separated #rrggbb colours from light to dark tones")
    g.add_argument("--length", type=_range, help="stroke length range in tile units, MIN,MAX")
    g.add_argument("--width", type=float, help="stroke width in texels")
    g.add_argument("--angle", type=float, help="stroke direction in degrees")
    g.add_argument("--angle-jitter", type=float, help="direction jitter in degrees")
    g.add_argument("--taper", type=float, help="end width as a fraction of the full width (0-1)")
    g.add_argument("--taper-length", type=float, help="fraction of the stroke over which each end thins")
    g.add_argument(
        "--pressure", type=_floats, help="width factors along the stroke, start to end, e.g. 0.8,1,0.6"
    )
    g.add_argument("--curvature", type=float, help="sideways bend at the middle, fraction of the length")
    g.add_argument("--wobble", type=float, help="sideways tremor, fraction of the length")
    g.add_argument(
        "--shadow-width",
        type=float,
        help=f"width factor of the strokes at black (they widen from darkness {SHADOW_FROM:g})",
    )
    g.add_argument("--stroke-image", help="grey PNG of one mark, stretched along every stroke")
    g.add_argument("--name", default="", help="name stored in the file")
    g.add_argument("-o", "--output", required=True, help="the .tam file to write")

    e = sub.add_parser("export", help="write every level and tone as PNG, with tam.json")
    e.add_argument("tam")
    e.add_argument("--png", required=True, metavar="DIR")

    s = sub.add_parser("sheet", help="contact sheet: tones across, levels down")
    s.add_argument("tam")
    s.add_argument("-o", "--output", required=True)
    s.add_argument("--columns", type=int, default=8)

    st = sub.add_parser("stats", help="tone table, nesting, threshold error, memory")
    st.add_argument("tam")
    return p


def _generate(a: argparse.Namespace) -> int:
    out = Path(a.output)
    if not out.parent.is_dir():
        raise ValueError(f"folder {out.parent} does not exist")
    t0 = time.perf_counter()
    tam = generate(
        a.style,
        tones=a.tones,
        sizes=a.sizes,
        seed=a.seed,
        candidates=a.candidates,
        palette=a.palette,
        length=a.length,
        width=a.width,
        angle=a.angle,
        angle_jitter=a.angle_jitter,
        taper=a.taper,
        taper_length=a.taper_length,
        pressure=None if a.pressure is None else tuple(a.pressure),
        curvature=a.curvature,
        wobble=a.wobble,
        shadow_width=a.shadow_width,
        image=None if a.stroke_image is None else str(Path(a.stroke_image).resolve()),
    )
    tam.name = a.name or out.stem
    tamfile.save(tam, out)
    print(
        f"wrote {out}: {len(tam.tones)} tones x {len(tam.sizes)} levels, {tam.stroke_count} strokes, "
        f"{time.perf_counter() - t0:.1f} s"
    )
    if not tam.reached.all():
        print("note: the style does not reach every tone; see `tam stats`", file=sys.stderr)
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    a = _parser().parse_args(argv)
    try:
        if a.command == "generate":
            return _generate(a)
        tam = tamfile.load(a.tam)
        if a.command == "export":
            written = images.export_png(tam, a.png)
            print(f"wrote {len(written)} PNG files and tam.json to {a.png}")
        elif a.command == "sheet":
            if a.columns < 1:
                raise ValueError("--columns must be at least 1")
            print(f"wrote {images.save_sheet(tam, a.output, a.columns)}")
        elif a.command == "stats":
            print(measure.report(tam))
        return 0
    except ValueError as exc:
        print(f"tam {a.command}: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    try:
        sys.exit(main())
    except BrokenPipeError:  # output piped into `head` and the like: not an error
        sys.stderr.close()
        sys.exit(0)
