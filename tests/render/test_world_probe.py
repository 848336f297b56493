"""The world as Blender's renderer evaluates it (render/world_probe.py): cached by the world's content in
memory and on disk, evaluated again when a value changes; a sky's sun taken out as EEVEE does.  And the
render panel's notes on missing images (scene_shading.missing_images, what the panel draws).
"""

from __future__ import annotations

import math

import pytest

pytestmark = pytest.mark.blender

PROBE = r"""
import math
import numpy as np
import tam_hatching
from tam_hatching import compat
from tam_hatching.render import scene_shading, world_probe

tam_hatching.register()
renders = []
bpy.app.handlers.render_pre.append(lambda scene, *a: renders.append(scene.name))
w = bpy.data.worlds.new("sky")
compat.use_node_tree(w)
sky = w.node_tree.nodes.new("ShaderNodeTexSky")
sky.sky_type = "MULTIPLE_SCATTERING"
sky.sun_elevation, sky.sun_rotation = math.radians(40.0), math.radians(30.0)
w.node_tree.links.new(sky.outputs[0], w.node_tree.nodes["Background"].inputs[0])
first = scene_shading.world_light(w, evaluate=True)
n_first = len(renders)
again = scene_shading.world_light(w, evaluate=True)
n_again = len(renders)
world_probe._CACHE.clear()  # a new session: from the disk
disk = scene_shading.world_light(w, evaluate=True)
n_disk = len(renders)
sky.sun_elevation = math.radians(20.0)
lower = scene_shading.world_light(w, evaluate=True)
n_lower = len(renders)
no_disc = w.copy()
no_disc.node_tree.nodes[sky.name].sun_disc = False
without = scene_shading.world_light(no_disc, evaluate=True)

# A missing environment image: Cycles, as EEVEE, shows magenta.
env = bpy.data.worlds.new("env")
compat.use_node_tree(env)
tex = env.node_tree.nodes.new("ShaderNodeTexEnvironment")
tex.image = bpy.data.images.new("sky.hdr", 8, 8)
tex.image.source = "FILE"
tex.image.filepath = "/nonexistent/sky.hdr"
env.node_tree.links.new(tex.outputs[0], env.node_tree.nodes["Background"].inputs[0])
magenta = scene_shading.world_light(env, evaluate=True)

# The camera sees black, every other ray white (a common Light Path set-up): EEVEE lights with the white.
lp = bpy.data.worlds.new("light path")
compat.use_node_tree(lp)
nt = lp.node_tree
path, mix = nt.nodes.new("ShaderNodeLightPath"), nt.nodes.new("ShaderNodeMixRGB")
mix.inputs["Color1"].default_value = (1.0, 1.0, 1.0, 1.0)
mix.inputs["Color2"].default_value = (0.0, 0.0, 0.0, 1.0)
nt.links.new(path.outputs["Is Camera Ray"], mix.inputs["Fac"])
nt.links.new(mix.outputs[0], nt.nodes["Background"].inputs[0])
light_path = scene_shading.world_light(lp, evaluate=True)


def sun(wl):
    s = wl.sun
    return None if s is None else [list(s.direction), s.strength * math.pi, list(s.color)]


emit({
    "renders": [n_first, n_again, n_disk, n_lower],
    "suns": [sun(first), sun(disk), sun(lower), sun(without)],
    "ambient": [float(wl.coeffs[0].mean()) for wl in (first, lower, without)],
    "magenta": list(magenta.coeffs[0]),
    "light_path": list(light_path.coeffs[0] * 0.282095),  # band 0 as what a surface shows
    "notes": [first.note, magenta.note],
})
"""


@pytest.mark.slow  # six Cycles renders: 8 s here
def test_world_evaluated_once_per_content(bpy_run):
    r = bpy_run(PROBE).result
    print(r)
    n_first, n_again, n_disk, n_lower = r["renders"]
    assert n_first == 2  # the panorama and the sun's view
    assert n_again == n_first and n_disk == n_first  # from memory, then from the disk
    assert n_lower == n_first + 2  # a changed elevation: evaluated again
    first, disk, lower, without = r["suns"]
    assert first == disk
    # The sun lies where the Sky Texture puts it (elevation 40, rotation 30: toward +Y turned to +X).
    e, a = math.radians(40.0), math.radians(30.0)
    toward = [math.cos(e) * math.sin(a), math.cos(e) * math.cos(a), math.sin(e)]
    assert sum(-d * t for d, t in zip(first[0], toward, strict=True)) > math.cos(math.radians(1.0))
    assert lower[1] < first[1]  # lower, through more air: weaker
    # Without its disc only the glow about the sun passes the threshold of 10: 6 against 143.
    assert without is not None and without[1] < 0.1 * lower[1]
    assert not any(r["notes"])
    red, green, blue = r["magenta"]
    assert red > 0.5 and blue > 0.5 and green < 0.01 * red
    # Light Path as a diffuse ray: white light 1 (read as the camera sees it, it was black).
    assert r["light_path"] == pytest.approx([1.0, 1.0, 1.0], abs=0.01)


MISSING = r"""
import tam_hatching
from tam_hatching import compat
from tam_hatching.render import scene_shading

tam_hatching.register()
bpy.ops.wm.read_homefile(use_empty=True)
scene = bpy.context.scene
bpy.ops.mesh.primitive_cube_add()
cube = bpy.context.object
m = bpy.data.materials.new("brick")
compat.use_node_tree(m)
tex = m.node_tree.nodes.new("ShaderNodeTexImage")
tex.image = bpy.data.images.new("bricks.png", 8, 8)
m.node_tree.links.new(tex.outputs["Color"], m.node_tree.nodes["Principled BSDF"].inputs["Base Color"])
cube.data.materials.append(m)
rows = [scene_shading.missing_images(scene, bpy.context.view_layer.objects)]  # the image has pixels
tex.image.source = "FILE"
tex.image.filepath = "/nonexistent/bricks.png"
rows.append(scene_shading.missing_images(scene, bpy.context.view_layer.objects))
emit(rows)
"""


def test_missing_image_noted_for_the_panel(bpy_run):
    present, missing = bpy_run(MISSING).result
    print(present, missing)
    assert present == []  # control: the same material with its image
    assert len(missing) == 1 and "'brick'" in missing[0] and "'bricks.png'" in missing[0]
