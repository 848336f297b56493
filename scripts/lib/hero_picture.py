"""Render docs/hatched-beside-eevee.png, the README's picture: the demo scene's frame 24 by the TAM
Hatching engine (lines on) beside EEVEE's render of the same scene, each labelled.

.venv/bin/python scripts/lib/hero_picture.py [--out docs/hatched-beside-eevee.png] [--width 576]
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from pathlib import Path

import numpy as np
from _blender import REPO, enable_addon

FRAME = 24
EEVEE_SAMPLES = 16


def _render(scene, path: Path) -> np.ndarray:
    import bpy
    from PIL import Image

    scene.render.filepath = str(path)
    bpy.ops.render.render(write_still=True)
    return np.asarray(Image.open(path).convert("RGB"))


def side_by_side(panels: list[tuple[str, np.ndarray]], gap: int = 8) -> np.ndarray:
    from PIL import Image, ImageDraw, ImageFont

    h, w = panels[0][1].shape[:2]
    bar = 24
    sheet = Image.new("RGB", (len(panels) * w + (len(panels) - 1) * gap, h + bar), (255, 255, 255))
    draw = ImageDraw.Draw(sheet)
    font = ImageFont.load_default(size=13)
    for i, (label, img) in enumerate(panels):
        x = i * (w + gap)
        draw.text((x + 4, 5), label, fill=(0, 0, 0), font=font)
        sheet.paste(Image.fromarray(img), (x, bar))
    return np.asarray(sheet)


def main(argv: list[str]) -> int:
    p = argparse.ArgumentParser(prog="scripts/lib/hero_picture.py", description=__doc__.split("\n\n")[0])
    p.add_argument("--out", default=str(REPO / "docs" / "hatched-beside-eevee.png"))
    p.add_argument("--width", type=int, default=576)
    a = p.parse_args(argv)

    import bpy
    from PIL import Image

    enable_addon()
    from tam_hatching import compat, demo_scene

    scene = demo_scene.build(frames=48, resolution=(a.width, a.width * 3 // 4))
    scene.frame_set(FRAME)
    scene.tam_hatching.use_lines = True
    with tempfile.TemporaryDirectory() as tmp:
        tam = _render(scene, Path(tmp) / "tam.png")
        # The globe's continents as its material's colour, so that EEVEE shows them too (the engine reads
        # them as the globe's modulation image).
        globe = bpy.data.objects["Globe"]
        mat = bpy.data.materials.new("Globe")
        compat.use_node_tree(mat)
        nt = mat.node_tree
        tex = nt.nodes.new("ShaderNodeTexImage")
        tex.image = globe.tam_hatching.modulation_image
        nt.links.new(tex.outputs["Color"], nt.nodes["Principled BSDF"].inputs["Base Color"])
        globe.data.materials.append(mat)
        scene.render.engine = compat.EEVEE_ENGINE
        scene.eevee.taa_render_samples = EEVEE_SAMPLES
        eevee = _render(scene, Path(tmp) / "eevee.png")
    sheet = side_by_side([("TAM Hatching (F12, lines on)", tam), ("EEVEE, the same scene", eevee)])
    Image.fromarray(sheet).save(a.out, optimize=True)
    print(a.out)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
