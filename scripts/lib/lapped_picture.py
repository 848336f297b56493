"""Render docs/lapped-before-after.png: Suzanne and a torus hatched by the TAM Hatching engine after
Smart UV Project (before) and after the lapped Unwrap for Hatching (after), one labelled row each.

.venv/bin/python scripts/lib/lapped_picture.py [--out docs/lapped-before-after.png] [--width 900]
"""

from __future__ import annotations

import argparse
import math
import sys
import tempfile
from pathlib import Path

import numpy as np
from _blender import REPO, enable_addon

STROKE_SCALE = 2.0  # tiles per object unit, the default's
LOD_BIAS = 0.5  # strokes 1.4 x their usual size, so their direction reads at this size


def _uv_scale(obj, tiles_per_unit: float) -> float:
    """The stroke scale that gives a UV map (packed into the unit square) as many tiles per object unit."""
    mesh = obj.data
    mesh.calc_loop_triangles()
    uv = np.empty(len(mesh.loops) * 2, np.float32)
    mesh.uv_layers.active.uv.foreach_get("vector", uv)
    uv = uv.reshape(-1, 2)
    area = uv_area = 0.0
    for tri in mesh.loop_triangles:
        a, b, c = (uv[i] for i in tri.loops)
        uv_area += 0.5 * abs((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]))
        area += tri.area
    return tiles_per_unit * math.sqrt(area / uv_area)


def build_scene(width: int, height: int):
    import bpy

    bpy.ops.wm.read_homefile(use_empty=True)
    scene = bpy.context.scene
    scene.render.engine = "TAM_HATCHING"
    scene.render.resolution_x, scene.render.resolution_y = width, height
    scene.render.resolution_percentage = 100
    scene.render.image_settings.file_format = "PNG"
    scene.view_settings.view_transform = "Standard"
    scene.tam_hatching.use_lines = True
    cam_data = bpy.data.cameras.new("camera")
    cam_data.type = "ORTHO"
    cam_data.ortho_scale = 6.0
    cam = bpy.data.objects.new("camera", cam_data)
    cam.location, cam.rotation_euler = (0.0, -8.0, 1.85), (math.radians(76), 0.0, 0.0)
    scene.collection.objects.link(cam)
    scene.camera = cam
    for name, energy, rotation in (("key", 3.0, (50, 0, 35)), ("fill", 0.6, (70, 0, -120))):
        light = bpy.data.objects.new(name, bpy.data.lights.new(name, "SUN"))
        light.data.energy = energy
        light.rotation_euler = tuple(math.radians(a) for a in rotation)
        scene.collection.objects.link(light)
    bpy.ops.mesh.primitive_monkey_add(
        location=(-1.45, 0.0, 0.0), rotation=(math.radians(10), 0.0, math.radians(-25))
    )
    monkey = bpy.context.object
    monkey.modifiers.new("subsurf", "SUBSURF").render_levels = 2
    bpy.ops.mesh.primitive_torus_add(
        major_segments=96, minor_segments=32, location=(1.45, 0.0, 0.0), rotation=(math.radians(30), 0.0, 0.0)
    )
    torus = bpy.context.object
    objects = [monkey, torus]
    for obj in objects:
        obj.data.shade_smooth()
        obj.data.uv_layers.remove(obj.data.uv_layers[0])
        obj.tam_hatching.lod_bias = LOD_BIAS
        obj.select_set(True)
    bpy.context.view_layer.objects.active = monkey
    return scene, objects


def render(scene, path: Path) -> np.ndarray:
    import bpy
    from PIL import Image

    scene.render.filepath = str(path)
    bpy.ops.render.render(write_still=True)
    return np.asarray(Image.open(path).convert("RGB"))


def labelled(rows: list[tuple[str, np.ndarray]]) -> np.ndarray:
    from PIL import Image, ImageDraw, ImageFont

    h, w = rows[0][1].shape[:2]
    bar = 26
    sheet = Image.new("RGB", (w, len(rows) * (h + bar)), (255, 255, 255))
    draw = ImageDraw.Draw(sheet)
    font = ImageFont.load_default(size=15)
    for i, (label, img) in enumerate(rows):
        y = i * (h + bar)
        if i:
            draw.line([(0, y), (w, y)], fill=(160, 160, 160))
        draw.text((10, y + 6), label, fill=(0, 0, 0), font=font)
        sheet.paste(Image.fromarray(img), (0, y + bar))
    return np.asarray(sheet)


def main(argv: list[str]) -> int:
    p = argparse.ArgumentParser(prog="scripts/lib/lapped_picture.py", description=__doc__.split("\n\n")[0])
    p.add_argument("--out", default=str(REPO / "docs" / "lapped-before-after.png"))
    p.add_argument("--width", type=int, default=900)
    a = p.parse_args(argv)

    import bpy
    from PIL import Image

    enable_addon()
    scene, objects = build_scene(a.width, a.width * 21 // 50)
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        bpy.ops.tam.unwrap_for_hatching(method="SMART_UV")
        for obj in objects:
            obj.tam_hatching.stroke_scale = _uv_scale(obj, STROKE_SCALE)
        rows.append(
            ("Before: Smart UV Project (strokes follow the UV islands)", render(scene, Path(tmp) / "a.png"))
        )
        bpy.ops.tam.unwrap_for_hatching(method="LAPPED")
        for obj in objects:
            obj.tam_hatching.stroke_scale = STROKE_SCALE
        rows.append(
            (
                "After: Unwrap for Hatching, lapped patches (strokes follow the form)",
                render(scene, Path(tmp) / "b.png"),
            )
        )
    # Grey (paper, ink and the labels are): under half the size of the RGB file.
    Image.fromarray(labelled(rows)).convert("L").save(a.out, optimize=True)
    print(a.out)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
