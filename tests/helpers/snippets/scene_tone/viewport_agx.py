"""Blender snippet of tests/render/test_scene_tone.py (VIEWPORT_AGX), run after scene_prelude,
scene_tone/eevee_prelude.
"""

from typing import TYPE_CHECKING

import gpu

from tam_hatching.render import rendered_viewport as viewport

if TYPE_CHECKING:
    from ..child import bpy, emit
    from ..scene_prelude import (
        np,
        pipeline,
        render_png,
        scene,
    )
    from .eevee_prelude import (
        RES,
        light,
        new_scene,
        out,
        sphere_on_floor,
    )

new_scene("AgX", world=(0.2, 0.2, 0.2))
scene.view_settings.look = "AgX - Punchy"
scene.render.film_transparent = False
sphere_on_floor()
light("SUN", direction=(0.4, 0.6, -0.7), energy=3.0)
f12 = render_png(f"{out}/f12.png")  # measures the view transform and gives a GPU context
dg = bpy.context.evaluated_depsgraph_get()
state = viewport.ViewState()
viewport.update_state(state, dg, first=True)
off = viewport.draw_view(state, dg, pipeline.camera_view(dg, scene.camera, RES, RES), RES, RES)
with off.bind():
    buf = gpu.state.active_framebuffer_get().read_color(0, 0, RES, RES, 4, 0, "FLOAT")
buf.dimensions = RES * RES * 4
lin = np.asarray(buf, np.float32).reshape(RES, RES, 4)
state.free()
# What the viewport shows: its scene-linear pixels through Blender's own colour management.
img = bpy.data.images.new("viewport", RES, RES, float_buffer=True)
img.pixels.foreach_set(lin.ravel())
img.save_render(f"{out}/viewport.png", scene=scene)
emit([f12, f"{out}/viewport.png"])
