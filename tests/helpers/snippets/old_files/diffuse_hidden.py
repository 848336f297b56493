"""Blender snippet of tests/render/test_old_files.py (DIFFUSE_HIDDEN), run after scene_prelude,
old_files/top_view.
"""

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from ..child import emit
    from ..scene_prelude import (
        add_sun,
        math,
        render_png,
        scene,
    )
    from .top_view import EEVEE, low_poly_sphere, out, render_both, white_material

white = white_material()
for x in (-1.35, 1.35):
    low_poly_sphere(x, white)
top = next(o for o in scene.objects if o.type == "LIGHT")  # the sun straight above
top.visible_diffuse = False
add_sun(theta=math.radians(55.0), phi=math.radians(90.0), energy=2.0)  # from the side, seen
ee, tam = render_both("diffuse_hidden")
# The control: the sun above giving diffuse light, what the tone took before.
top.visible_diffuse = True
scene.render.engine = EEVEE
emit([ee, tam, render_png(f"{out}/diffuse_shown_eevee.png")])
