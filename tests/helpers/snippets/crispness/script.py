"""Blender snippet of tests/render/test_crispness.py (SCRIPT)."""

import sys
from typing import TYPE_CHECKING

import numpy as np
from PIL import Image

import tam_hatching
from tam_hatching import demo_scene
from tam_hatching.assets import datablocks as assets
from tam_hatching.core import measure, pack
from tam_hatching.core.generate import generate
from tam_hatching.render import mesh_batches, pipeline

if TYPE_CHECKING:
    from ..child import bpy, emit


out = sys.argv[1]
tam_hatching.register()
scene = demo_scene.build(frames=48, resolution=(320, 240), ground=False)  # the models on white paper
scene.render.image_settings.file_format = "PNG"
scene.frame_set(scene.frame_start + 23)  # the demo's schemes still
# The demo's geometry under the lighting these figures were first measured with (Simple N.L, sun 1, fill
# 0.3): the share depends on the tones shown (strokes in mid tones have more edge than solid dark areas),
# so it is measured on fixed tones.
scene.tam_hatching.tone_from = "SIMPLE"
bpy.data.objects["Key"].data.energy = 1.0
bpy.data.objects["Fill"].data.energy = 0.3
# And Suzanne through the box projection they were measured with, not the demo's lapped patches: where two
# patches overlap their patterns multiply, so both patterns' anti-aliased edges show (the wide strokes'
# threshold share 0.377 to 0.396 over the patch layouts tried, against 0.378 with the box projection).
suzanne = bpy.data.objects["Suzanne"].data
for name in mesh_batches.LAPPED_ATTRIBUTES:
    suzanne.attributes.remove(suzanne.attributes[name])
meshes = [obj for obj in scene.objects if obj.type == "MESH"]


def own_share(tam):
    # The TAM's own share: its finest level, one texel per pixel, over the tones the still shows.
    grey = pack.grey_stack(tam, 0)
    shown = [j for j, t in enumerate(tam.tones) if 0.1 <= t <= 0.9]
    return float(np.median([measure.mid_grey_share(grey[j]) for j in shown]))


res = {"tam": own_share(pipeline.resolve_tam(meshes[0], scene))}
wide = generate("hatch", tones=64, seed=1, width=2.4, sizes=(256, 128, 64, 32))  # as first measured
for strokes in ("default", "wide"):
    if strokes == "wide":
        block = assets.store_tam(wide, "Wide")
        for obj in meshes:
            obj.tam_hatching.tam = block
            obj.tam_hatching.stroke_scale *= 2  # half the default's size: the same texels per unit
        res["wide tam"] = own_share(wide)
    for scheme in ("VOLUME", "THRESHOLD", "BLEND6"):
        for obj in meshes:
            obj.tam_hatching.scheme = scheme
        scene.render.filepath = f"{out}/{strokes}_{scheme}.png"
        bpy.ops.render.render(write_still=True)
        light = np.asarray(Image.open(scene.render.filepath).convert("L"))
        res[f"{strokes} {scheme}"] = {
            "mid_grey": measure.mid_grey_share(light),
            "ink": float((light < 128).mean()),
        }
emit(res)
