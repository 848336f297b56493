"""Blender snippet of tests/nodes/test_eevee.py (SPACING), run after scene_prelude, eevee/eevee_prelude."""

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from ..child import emit
    from ..scene_prelude import (
        add_camera,
        add_plane,
        add_sun,
        load_tam,
        render_png,
        sys,
    )
    from .eevee_prelude import (
        hatch,
        setup_eevee,
        white_material,
    )

tam_path, out = sys.argv[1], sys.argv[2]
setup_eevee(res=256)
tam = load_tam(tam_path)
# Two tiles of the 128-texel finest level across the view at distance 1: one texel per pixel.
plane = add_plane(size=40.0, tam=tam, scale=40.0 / (0.5 * 36.0 / 50.0))
m = white_material(plane, color=(1.0, 1.0, 1.0, 1.0))
m.node_tree.nodes["Principled BSDF"].inputs["Specular IOR Level"].default_value = 0.0
cam = add_camera()
add_sun(energy=1.41)  # display 0.7 under Standard: darkness 0.3
hatch([plane])
res = []
for dist in (0.25, 1.0, 4.0):
    cam.location = (0.0, 0.0, dist)
    res.append(render_png(f"{out}/distance_{dist}.png"))
emit(res)
