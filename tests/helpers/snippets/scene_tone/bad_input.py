"""Blender snippet of tests/render/test_scene_tone.py (BAD_INPUT), run after scene_prelude,
scene_tone/eevee_prelude.
"""

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from ..child import bpy, emit
    from ..scene_prelude import (
        compat,
        render_png,
        scene,
    )
    from .eevee_prelude import (
        diffuse,
        light,
        new_scene,
        out,
        render_objects,
        sphere_on_floor,
    )

new_scene("AgX")
w = bpy.data.worlds.new("sky world")
scene.world = w
compat.use_node_tree(w)
sky = w.node_tree.nodes.new("ShaderNodeTexSky")
w.node_tree.links.new(sky.outputs[0], w.node_tree.nodes["Background"].inputs[0])
w.node_tree.nodes["Background"].inputs["Strength"].default_value = float("inf")  # no light to evaluate
w.color = (0.3, 0.3, 0.3)
m, b = diffuse("missing", (1, 1, 1))
tex = m.node_tree.nodes.new("ShaderNodeTexImage")
tex.image = bpy.data.images.new("missing", 8, 8)
tex.image.source = "FILE"
tex.image.filepath = "/nonexistent/texture.png"  # a file that is gone
m.node_tree.links.new(tex.outputs["Color"], b.inputs[0])
m.diffuse_color = (0.5, 0.5, 0.5, 1.0)
sphere, floor = sphere_on_floor(floor_mat=m)
light("POINT", location=(1, -1, 3), energy=-500.0)
light("SPOT", location=(-1, -1, 3), direction=(0, 0, -1), energy=float("nan"))
light("POINT", location=(0, 0, 1), energy=1000.0, use_shadow=False)  # inside the sphere, no shadow map
light("SUN", direction=(0.3, 0.5, -0.8), energy=3.0)
scene.render.film_transparent = False
first = render_png(f"{out}/bad_input.png")
objects = render_objects("bad_input")
scene.view_settings.view_transform = "False Color"
emit([[first, render_png(f"{out}/false_color.png")], objects])
