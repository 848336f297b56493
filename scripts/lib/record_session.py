"""A recorded artist's session, headless: draw on a TAM canvas, bake, assign to Suzanne, render a turn.

    .venv/bin/python scripts/record_session.py --out out/session      (or scripts/record_session)

Writes into --out: session.blend, drawn.tam, sheet.png (tones across, levels down), tiles.png (three tones
repeated 3 x 3, to judge the seams), report.txt (the tone table), frames/frame_0001.png ... (the turn),
and session.log (what each step reported and how long it took).
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[2]


def _args() -> argparse.Namespace:
    p = argparse.ArgumentParser(description="Record a headless TAM Hatching session.")
    p.add_argument("--out", default="out/session", help="output folder (default out/session)")
    p.add_argument("--frames", type=int, default=8, help="frames of the turn (default 8)")
    p.add_argument("--resolution", type=int, default=320, help="frame size in pixels (default 320)")
    p.add_argument("--tones", type=int, default=32, help="tones of the baked TAM (default 32)")
    return p.parse_args()


def _artist_strokes(rng: np.random.Generator) -> list[dict]:
    """What a pen-and-ink artist draws on a tile to go from paper to near black: long, slightly bowed
    diagonal hatching for the light tones, shorter and denser strokes next, cross-hatching in the darks,
    pressure swelling in the middle of each stroke and lifting off at the ends.
    """
    plan = [
        (700, 35.0, (0.22, 0.42), 0.0030),
        (600, 35.0, (0.15, 0.3), 0.0034),
        (500, -55.0, (0.15, 0.32), 0.0034),
        (400, 80.0, (0.1, 0.22), 0.0036),
    ]
    strokes = []
    for count, angle, length, radius in plan:
        for _ in range(count):
            c = rng.random(2)
            a = np.radians(angle + rng.normal(0, 5))
            d = np.array([np.cos(a), np.sin(a)])
            nrm = np.array([-d[1], d[0]])
            L = rng.uniform(*length)
            t = np.linspace(-0.5, 0.5, 12)
            bow = rng.uniform(-0.04, 0.04) * L * (1 - 4 * t * t)
            uv = c + t[:, None] * L * d + bow[:, None] * nrm
            pressure = rng.uniform(0.6, 1.0) * (0.35 + 0.65 * np.sin(np.pi * (t + 0.5)) ** 0.7)
            strokes.append(
                {"uv": uv, "radius": radius * pressure, "opacity": np.full(len(t), rng.uniform(0.75, 1.0))}
            )
    return strokes


def _draw(obj, strokes: list[dict]) -> None:
    drawing = obj.data.layers["Strokes"].frames[0].drawing
    drawing.add_strokes([len(s["uv"]) for s in strokes])
    uv = np.concatenate([s["uv"] for s in strokes])
    pos = np.zeros((len(uv), 3), np.float32)
    pos[:, 0], pos[:, 2] = uv[:, 0], uv[:, 1]
    drawing.attributes["position"].data.foreach_set("vector", pos.ravel())
    for name in ("radius", "opacity"):
        drawing.attributes.new(name, "FLOAT", "POINT")
        values = np.concatenate([s[name] for s in strokes]).astype(np.float32)
        drawing.attributes[name].data.foreach_set("value", values)


def main() -> int:
    args = _args()
    out = Path(args.out).resolve()
    (out / "frames").mkdir(parents=True, exist_ok=True)
    user = tempfile.mkdtemp(prefix="tam-session-")
    for var in (
        "BLENDER_USER_RESOURCES",
        "BLENDER_USER_CONFIG",
        "BLENDER_USER_SCRIPTS",
        "BLENDER_USER_EXTENSIONS",
        "BLENDER_USER_DATAFILES",
    ):
        os.environ[var] = os.path.join(user, var.lower())
    sys.path.insert(0, str(REPO))
    import importlib

    import bpy

    addon_utils = importlib.import_module("addon_utils")  # importable only once bpy is

    addon_utils.enable("tam_hatching", default_set=False)
    from tam_hatching import jobs
    from tam_hatching.assets import datablocks as tam_assets
    from tam_hatching.core import images, measure

    log = []

    def step(what: str, fn):
        t0 = time.perf_counter()
        n = len(jobs.REPORTS)
        result = fn()
        line = f"{what}: {time.perf_counter() - t0:.2f} s"
        log.append(line)
        log.extend(f"    {level}: {msg}" for level, msg in jobs.REPORTS[n:])
        print(line, flush=True)
        return result

    bpy.ops.wm.read_homefile(use_empty=True)
    scene = bpy.context.scene
    step("new canvas", lambda: bpy.ops.tam.new_canvas())
    canvas = bpy.context.view_layer.objects.active
    strokes = _artist_strokes(np.random.default_rng(7))
    step(f"draw {len(strokes)} strokes", lambda: _draw(canvas, strokes))

    bpy.ops.mesh.primitive_monkey_add(location=(0, 0, 0), rotation=(0, 0, 0))
    suzanne = bpy.context.active_object
    mod = suzanne.modifiers.new("Subdivision", "SUBSURF")
    mod.levels = mod.render_levels = 2
    bpy.ops.object.shade_smooth()
    # Box projection from object coordinates: one stroke direction over the head, where Suzanne's UV
    # islands would each stretch and turn the strokes their own way.
    while suzanne.data.uv_layers:
        suzanne.data.uv_layers.remove(suzanne.data.uv_layers[0])
    for o in bpy.context.view_layer.objects:
        o.select_set(False)
    suzanne.select_set(True)
    canvas.select_set(True)
    bpy.context.view_layer.objects.active = canvas
    step(
        "bake",
        lambda: bpy.ops.tam.bake_grease_pencil(
            tones=args.tones, resolution=256, levels=4, unreached="REACHED"
        ),
    )
    ng = canvas.tam_hatching.tam
    tam = tam_assets.tam_from_block(ng)
    settings = suzanne.tam_hatching
    # Three tiles per object unit: strokes a fraction of the head long, as a pen would draw at this size.
    settings.stroke_scale, settings.ambient = 3.0, 0.08
    step("export .tam", lambda: bpy.ops.tam.export(filepath=str(out / "drawn.tam")))
    images.save_sheet(tam, out / "sheet.png")
    _tiles(tam, out / "tiles.png")
    (out / "report.txt").write_text(measure.report(tam) + "\n")

    cam = bpy.data.objects.new("Camera", bpy.data.cameras.new("Camera"))
    scene.collection.objects.link(cam)
    cam.location, cam.rotation_euler = (0.0, -5.2, 0.45), (np.radians(85), 0.0, 0.0)
    cam.data.lens = 55
    scene.camera = cam
    sun = bpy.data.objects.new("Sun", bpy.data.lights.new("Sun", "SUN"))
    scene.collection.objects.link(sun)
    sun.rotation_euler = (np.radians(55), np.radians(0), np.radians(-40))  # key light from upper left
    sun.data.energy = 1.0
    canvas.hide_render = True
    suzanne.rotation_euler = (0.0, 0.0, np.radians(-35))
    suzanne.keyframe_insert("rotation_euler", index=2, frame=1)
    suzanne.rotation_euler = (0.0, 0.0, np.radians(35))
    suzanne.keyframe_insert("rotation_euler", index=2, frame=args.frames)
    r = scene.render
    r.engine = "TAM_HATCHING"
    r.resolution_x = r.resolution_y = args.resolution
    r.resolution_percentage = 100
    r.image_settings.file_format = "PNG"
    r.filepath = str(out / "frames" / "frame_")
    scene.view_settings.view_transform = "Standard"
    scene.frame_start, scene.frame_end = 1, args.frames
    bpy.ops.wm.save_as_mainfile(filepath=str(out / "session.blend"))
    step(f"render {args.frames} frames", lambda: bpy.ops.render.render(animation=True))
    (out / "session.log").write_text("\n".join(log) + "\n")
    print(f"wrote {out}")
    return 0


def _tiles(tam, path: Path) -> None:
    """Three tones of the finest level, each repeated 3 x 3 side by side: seams show as lines or gaps."""
    from PIL import Image

    stack = tam.images[0]
    picks = np.rint(np.linspace(0, len(stack) - 1, 5)[1:4]).astype(int)
    panels = []
    for t in picks:
        img = stack[t]
        tile = np.tile(img, (3, 3) + ((1,) if img.ndim == 3 else ()))
        panels.append(tile if tile.ndim == 3 else np.repeat(tile[..., None], 3, axis=2))
        panels.append(np.full((tile.shape[0], 8, 3), 200, np.uint8))
    Image.fromarray(np.concatenate(panels[:-1], axis=1)).save(path)


if __name__ == "__main__":
    sys.exit(main())
