"""EEVEE averages a pixel's render samples in scene-linear light: under AgX, where white paper is
scene-linear 16.6, a pixel partly paper averages to nearly white, so the hatching group's strokes fade at
many samples (measured on a factory-like scene: a 12 m plane under a sphere, sun 4).  Hatch Materials
warns when the scene renders that way; at one sample the group keeps EEVEE's tone.
"""

from __future__ import annotations

import numpy as np
import pytest

from helpers.blender import run_bpy
from helpers.render_scene import read_png

pytestmark = pytest.mark.blender

SCENE = r"""
import sys
import tam_hatching
from tam_hatching import compat
from tam_hatching.nodes import eevee_materials

tam_hatching.register()  # the factory startup scene: its camera and light

out = sys.argv[1]
scene = bpy.context.scene
for ob in list(bpy.data.objects):
    if ob.type == "MESH":
        bpy.data.objects.remove(ob)
bpy.ops.mesh.primitive_plane_add(size=12.0)
plane = bpy.context.object
bpy.ops.mesh.primitive_uv_sphere_add(radius=1.0, location=(0, 0, 1))
bpy.ops.object.shade_smooth()
sphere = bpy.context.object
for ob in (plane, sphere):
    m = bpy.data.materials.new(ob.name)
    compat.use_node_tree(m)
    ob.data.materials.append(m)
light = next(o for o in scene.objects if o.type == "LIGHT")
light.data.type = "SUN"
light.data.energy = 4.0
scene.view_settings.view_transform = "AgX"
r = scene.render
r.resolution_x, r.resolution_y, r.resolution_percentage = 240, 136, 100
r.film_transparent = True
r.dither_intensity = 0.0
r.engine = compat.EEVEE_ENGINE


def render(name, samples):
    scene.eevee.taa_render_samples = samples
    r.filepath = f"{out}/{name}.png"
    bpy.ops.render.render(write_still=True)
    return r.filepath


res = {"plain 8": render("plain8", 8), "plain 1": render("plain1", 1)}
scene.eevee.taa_render_samples = 8
bpy.ops.object.select_all(action="DESELECT")
for ob in (plane, sphere):
    ob.select_set(True)
bpy.context.view_layer.objects.active = plane
res["hatch"] = sorted(bpy.ops.tam.hatch_materials())
res["note AgX 8"] = eevee_materials.samples_note(scene)
res["hatched 8"] = render("hatched8", 8)
res["hatched 1"] = render("hatched1", 1)
res["note AgX 1"] = eevee_materials.samples_note(scene)
scene.eevee.taa_render_samples = 8
scene.view_settings.view_transform = "Standard"
res["note Standard 8"] = eevee_materials.samples_note(scene)
emit(res)
"""


def _mean_luminance(path: str, mask: np.ndarray) -> float:
    a = read_png(path).astype(np.float64) / 255.0
    return float((a[..., :3] @ np.array([0.2126, 0.7152, 0.0722]))[mask].mean())


@pytest.mark.slow
def test_many_samples_under_agx_fade_the_strokes_and_the_operator_says_so(tmp_path, blender_user_dirs):
    run = run_bpy(SCENE, args=[str(tmp_path)], user_dirs=blender_user_dirs)
    r = run.result
    assert r["hatch"] == ["FINISHED"]
    mask = read_png(r["plain 8"])[..., 3] == 255
    assert mask.mean() > 0.5
    plain8, plain1 = _mean_luminance(r["plain 8"], mask), _mean_luminance(r["plain 1"], mask)
    hatched8, hatched1 = _mean_luminance(r["hatched 8"], mask), _mean_luminance(r["hatched 1"], mask)
    print(f"EEVEE {plain8:.3f} (8 samples) {plain1:.3f} (1); hatched {hatched8:.3f} (8) {hatched1:.3f} (1)")
    # One sample: the group's tone is EEVEE's (no scene-linear averaging of paper and ink).
    assert abs(hatched1 - plain1) <= 0.03
    # Eight: paper at 16.6 outweighs the ink it is averaged with; the unhatched frame barely changes.
    assert abs(plain8 - plain1) <= 0.01
    assert hatched8 - plain8 >= 0.06
    assert r["note AgX 8"] and "8 render samples" in r["note AgX 8"]
    assert r["note AgX 1"] is None and r["note Standard 8"] is None
