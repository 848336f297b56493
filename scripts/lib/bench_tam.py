"""TAM generation time and GPU memory per packing (figures printed, nothing asserted)."""

from __future__ import annotations

import os
import platform
import time

from tam_hatching.core import measure, pack
from tam_hatching.core.generate import generate

SIZES = (256, 128, 64, 32)


def main() -> None:
    print(f"machine: {platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}")
    print("target: 255 tones in under 30 s on 2 cores (aim: under 15 s); 1024 px in 15 s\n")
    print("spacing: std of darkness under a 4-texel blur, tones 0.1-0.9 (lower = more even); solid: share of")
    print("inked texels at tone 0.12 that are solid ink\n")
    head = f"{'style':12s}{'tones':>6s}{'seconds':>9s}{'strokes':>9s}{'max |tone error|':>18s}  reached"
    print(f"{head}{'spacing':>9s}{'solid':>7s}")
    tams = {}
    for style in ("hatch", "crosshatch"):
        for tones in (64, 255):
            t0 = time.perf_counter()
            tam = generate(style, tones=tones, sizes=SIZES, seed=1)
            dt = time.perf_counter() - t0
            err = abs(tam.achieved - tam.tones).max()
            n = tam.stroke_count
            print(
                f"{style:12s}{tones:6d}{dt:9.2f}{n:9d}{err:18.4f}  {tam.reached.mean():6.0%}"
                f"{measure.spacing_unevenness(tam):9.4f}{measure.solid_share(tam):7.2f}"
            )
            tams[(style, tones)] = tam
    one = generate("hatch", tones=64, sizes=SIZES, seed=1, candidates=1)
    print(f"control, hatch with one candidate per stroke: spacing {measure.spacing_unevenness(one):.4f}")
    for finest in (512, 1024):
        sizes = tuple(finest >> i for i in range(4))
        t0 = time.perf_counter()
        tam = generate("hatch", tones=64, sizes=sizes, seed=1)
        print(f"hatch, 64 tones, {'/'.join(map(str, sizes))}: {time.perf_counter() - t0:.1f} s")
    print("\nGPU memory at 256..32 (one texture per level, no mip chains), against the paper's figures:")
    paper = measure.PAPER_BYTES
    for tones in (64, 255):
        tam = tams[("hatch", tones)]
        print(f"  {tones} tones:")
        for name, n in pack.memory_table(tam):
            print(f"    {name:22s}{n / 1e6:8.2f} MB")
    print(
        f"  paper: six-tone {paper['six-tone'] / 1e6:.2f} MB, volume {paper['volume'] / 1e6:.2f} MB "
        f"({paper['volume with alpha'] / 1e6:.2f} MB with alpha), "
        f"thresholds {paper['thresholds'] / 1e6:.2f} MB"
    )
    print("  targets: grey full volume < 6 MB at 64 tones; thresholds <= 1.8 MB")
    t127 = generate("hatch", tones=127, sizes=SIZES, seed=1)
    v = pack.volume(t127, "paper")
    print(f"  paper layout from 127 tones (64/32/16/8 slices): {v.gpu_bytes / 1e6:.2f} MB")


if __name__ == "__main__":
    main()
