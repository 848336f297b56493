"""Render the built-in demo scene to out/demo/: PNG frames, an MP4, the three schemes side by side, and
one still of EEVEE with the TAM Hatching node group.

scripts/demo [--frames N] [--size WxH] [--out DIR]
"""

from __future__ import annotations

import argparse
import shutil
import sys
import time
from pathlib import Path

import numpy as np
from _blender import REPO, enable_addon, fail

SCHEMES = (("VOLUME", "volume"), ("THRESHOLD", "thresholds"), ("BLEND6", "six-tone blend (Praun 2001)"))


def _size(text: str) -> tuple[int, int]:
    try:
        w, h = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected WxH, got {text!r}") from None
    if not (1 <= w <= 8192 and 1 <= h <= 8192):
        raise argparse.ArgumentTypeError(f"size out of range: {text}")
    return w, h


def encode_mp4(frames: list[Path], out: Path, size: tuple[int, int], fps: int) -> None:
    """H.264 through Blender's own FFmpeg: the frames as an image strip in a sequencer scene."""
    import bpy

    sc = bpy.data.scenes.new("Encode")
    sc.render.resolution_x, sc.render.resolution_y = size
    sc.render.resolution_percentage = 100
    sc.render.fps = fps
    sc.view_settings.view_transform = "Standard"
    se = sc.sequence_editor_create()
    strips = se.strips if hasattr(se, "strips") else se.sequences
    strip = strips.new_image("frames", str(frames[0]), 1, 1)
    for f in frames[1:]:
        strip.elements.append(f.name)
    sc.frame_start, sc.frame_end = 1, len(frames)
    ims = sc.render.image_settings
    if hasattr(ims, "media_type"):
        ims.media_type = "VIDEO"
    ims.file_format = "FFMPEG"
    sc.render.ffmpeg.format = "MPEG4"
    sc.render.ffmpeg.codec = "H264"
    sc.render.ffmpeg.constant_rate_factor = "HIGH"
    sc.render.use_file_extension = False
    sc.render.filepath = str(out)
    with bpy.context.temp_override(scene=sc):
        bpy.ops.render.render(animation=True, scene=sc.name)
    bpy.data.scenes.remove(sc)


def side_by_side(images: list[np.ndarray], labels: list[str]) -> np.ndarray:
    from PIL import Image, ImageDraw, ImageFont

    h, w = images[0].shape[:2]
    bar = 28
    sheet = Image.new("RGB", (w * len(images), h + bar), (255, 255, 255))
    draw = ImageDraw.Draw(sheet)
    font = ImageFont.load_default()
    for i, (img, label) in enumerate(zip(images, labels, strict=True)):
        sheet.paste(Image.fromarray(img[..., :3]), (i * w, bar))
        draw.text((i * w + 8, 8), label, fill=(0, 0, 0), font=font)
        if i:
            draw.line([(i * w, 0), (i * w, h + bar)], fill=(160, 160, 160))
    return np.asarray(sheet)


def eevee_still(scene, out: Path) -> Path:
    """The current frame rendered by EEVEE with the TAM Hatching node group in every material, on paper
    (EEVEE's transparent film over white: the demo has no world of its own).
    """
    import bpy
    from PIL import Image

    from tam_hatching.nodes import eevee_group, eevee_materials

    meshes = [o for o in scene.objects if o.type == "MESH"]
    eevee_materials.hatch_objects(meshes, scene)
    engine, transparent = scene.render.engine, scene.render.film_transparent
    scene.render.engine = eevee_group.EEVEE_ENGINE
    scene.render.film_transparent = True
    scene.render.image_settings.color_mode = "RGBA"
    scene.eevee.taa_render_samples = 16
    path = out / "eevee_nodes.png"
    scene.render.filepath = str(path)
    bpy.ops.render.render(write_still=True)
    img = Image.open(path)
    Image.alpha_composite(Image.new("RGBA", img.size, (255, 255, 255, 255)), img).convert("RGB").save(path)
    eevee_materials.unhatch_objects(meshes)
    scene.render.engine, scene.render.film_transparent = engine, transparent
    scene.render.image_settings.color_mode = "RGB"
    return path


def main(argv: list[str]) -> int:
    p = argparse.ArgumentParser(prog="scripts/demo", description=__doc__.split("\n\n")[0])
    p.add_argument("--frames", type=int, default=48)
    p.add_argument("--size", type=_size, default=(640, 480), help="resolution WxH (default 640x480)")
    p.add_argument("--out", default=str(REPO / "out" / "demo"))
    a = p.parse_args(argv)
    if a.frames < 1:
        fail("--frames must be at least 1")

    import bpy
    from PIL import Image

    enable_addon()
    from tam_hatching import demo_scene

    out = Path(a.out)
    frames_dir = out / "frames"
    shutil.rmtree(frames_dir, ignore_errors=True)
    frames_dir.mkdir(parents=True)
    t0 = time.perf_counter()
    scene = demo_scene.build(frames=a.frames, resolution=a.size)
    scene.render.image_settings.file_format = "PNG"
    scene.render.image_settings.color_mode = "RGB"
    bpy.ops.wm.save_as_mainfile(filepath=str((out / "demo.blend").resolve()), compress=True)
    print(f"scene built and saved to {out / 'demo.blend'} ({time.perf_counter() - t0:.1f} s)", flush=True)

    written = []
    for i, f in enumerate(range(scene.frame_start, scene.frame_end + 1), 1):
        t = time.perf_counter()
        scene.frame_set(f)
        scene.render.filepath = str(frames_dir / f"frame_{f:04d}.png")
        bpy.ops.render.render(write_still=True)
        written.append(frames_dir / f"frame_{f:04d}.png")
        print(f"frame {i}/{a.frames} ({time.perf_counter() - t:.2f} s)", flush=True)

    mp4 = out / "demo.mp4"
    encode_mp4(written, mp4, a.size, scene.render.fps)
    print(f"video: {mp4}", flush=True)

    mid = scene.frame_start + (a.frames - 1) // 2
    scene.frame_set(mid)
    # Twice the size, closer to the paper's Figure 4, which compares the schemes close up: with Relative
    # stroke size the same drawing as the frames, its strokes two pixels per texel, where the schemes part
    # (the thresholds cut strokes solid, the six-tone blend shows them grey).
    scene.render.resolution_percentage = 200
    shots = []
    for scheme, _label in SCHEMES:
        for obj in scene.objects:
            if obj.type == "MESH":
                obj.tam_hatching.scheme = scheme
        path = out / f"scheme_{scheme.lower()}.png"
        scene.render.filepath = str(path)
        bpy.ops.render.render(write_still=True)
        shots.append(np.asarray(Image.open(path).convert("RGB")))
        path.unlink()
    scene.render.resolution_percentage = 100
    # Crop to the models, as the paper's Figure 4 shows them close up.
    ink = np.any(np.stack(shots) < 250, axis=(0, 3))
    rows, cols = np.nonzero(ink.any(axis=1))[0], np.nonzero(ink.any(axis=0))[0]
    if len(rows) and len(cols):
        y0, y1 = max(rows[0] - 12, 0), min(rows[-1] + 13, ink.shape[0])
        x0, x1 = max(cols[0] - 12, 0), min(cols[-1] + 13, ink.shape[1])
        shots = [img[y0:y1, x0:x1] for img in shots]
    still = out / "schemes.png"
    Image.fromarray(side_by_side(shots, [label for _s, label in SCHEMES])).save(still)
    print(f"schemes side by side (frame {mid}): {still}")
    print(f"EEVEE with the TAM Hatching node group (frame {mid}): {eevee_still(scene, out)}")
    print(f"done in {time.perf_counter() - t0:.1f} s: {len(written)} frames in {frames_dir}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
