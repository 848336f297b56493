"""Blender snippet of tests/render/test_lapped_on_render.py (STRETCHED), run after scene_prelude,
lapped_on_render/torus_head, form/torus_view_prelude and form/principal_directions_prelude.
"""

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from ..child import emit
    from ..form.principal_directions_prelude import principal_directions
    from ..form.torus_view_prelude import add_torus
    from ..scene_prelude import add_sun, math, render_png
    from .torus_head import out, step

add_sun(theta=math.radians(50), phi=math.radians(30))
torus = add_torus(keep_uvs=True)
for d in torus.data.uv_layers[0].data:  # squashed 100 to 1 (a map collapsed outright is taken as none)
    d.uv.y *= 0.01
r = {"directions": principal_directions(torus, step).tolist()}
r["stretched"] = render_png(f"{out}/stretched.png")
torus.tam_hatching.uv_map = torus.data.uv_layers[0].name  # the control: the map named, so drawn
r["named"] = render_png(f"{out}/named.png")
torus.tam_hatching.uv_map = ""
torus.data.uv_layers.remove(torus.data.uv_layers[0])
r["no map"] = render_png(f"{out}/no_map.png")
emit(r)
