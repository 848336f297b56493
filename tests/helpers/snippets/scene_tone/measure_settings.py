"""Blender snippet of tests/render/test_scene_tone.py (MEASURE_SETTINGS)."""

from typing import TYPE_CHECKING

import tam_hatching

if TYPE_CHECKING:
    from ..child import bpy, emit

tam_hatching.register()
from tam_hatching.render import color_management  # noqa: E402  (after register, as it ran)

scene = bpy.context.scene
ims = scene.render.image_settings
scene.view_settings.view_transform = "AgX"
names = ("media_type", "file_format", "color_mode", "color_depth", "color_management")
rows = []
for k, fmt in enumerate(("FFMPEG", "OPEN_EXR", "JPEG")):
    if hasattr(ims, "media_type"):
        ims.media_type = "VIDEO" if fmt == "FFMPEG" else "IMAGE"
    ims.file_format = fmt
    scene.view_settings.exposure = 0.5 * (k + 1)  # a new view setting: measured again
    before = [getattr(ims, n, None) for n in names] + [scene.render.dither_intensity]
    white = color_management.curve_for(scene).white()
    rows.append([before, [getattr(ims, n, None) for n in names] + [scene.render.dither_intensity], white])
emit(rows)
