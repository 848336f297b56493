"""Blender snippet of tests/render/test_world_probe.py (PROBE)."""

import math
from typing import TYPE_CHECKING

import tam_hatching
from tam_hatching import compat
from tam_hatching.render import scene_shading, world_probe

if TYPE_CHECKING:
    from ..child import bpy, emit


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


emit(
    {
        "renders": [n_first, n_again, n_disk, n_lower],
        "suns": [sun(first), sun(disk), sun(lower), sun(without)],
        "ambient": [float(wl.coeffs[0].mean()) for wl in (first, lower, without)],
        "magenta": list(magenta.coeffs[0]),
        "light_path": list(light_path.coeffs[0] * 0.282095),  # band 0 as what a surface shows
        "notes": [first.note, magenta.note],
    }
)
