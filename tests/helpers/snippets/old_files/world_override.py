"""Blender snippet of tests/render/test_old_files.py (WORLD_OVERRIDE), run after scene_prelude,
old_files/top_view.
"""

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from ..child import bpy, emit
    from ..scene_prelude import (
        compat,
        math,
        render_png,
        scene,
    )
    from .top_view import EEVEE, low_poly_sphere, out, render_both, white_material


def plain_world(name, grey):
    w = bpy.data.worlds.new(name)
    w.color = (grey, grey, grey)
    compat.use_node_tree(w)
    w.node_tree.nodes["Background"].inputs[0].default_value = (grey, grey, grey, 1.0)
    return w


white = white_material()
for x in (-1.35, 1.35):
    low_poly_sphere(x, white)
sun = next(o for o in scene.objects if o.type == "LIGHT")
sun.rotation_euler = (math.radians(70.0), 0.0, 0.0)  # low: much of each sphere has the world alone
sun.data.energy = 1.5
scene.world = plain_world("dark", 0.0)
bpy.context.view_layer.world_override = plain_world("grey", 0.35)
ee, tam = render_both("world_override")
# The control: the scene's own (black) world, what the tone read before.
bpy.context.view_layer.world_override = None
scene.render.engine = EEVEE
emit([ee, tam, render_png(f"{out}/world_own_eevee.png")])
