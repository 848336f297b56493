"""Blender snippet of tests/render/test_crispness.py (CLOSE_UP), run after scene_prelude."""

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from ..child import emit
    from ..scene_prelude import (
        add_camera,
        add_plane,
        add_sun,
        load_tam,
        math,
        render_png,
        scene,
        setup_render,
        sys,
    )

out, tam, schemes = sys.argv[1], load_tam(sys.argv[2]), sys.argv[3].split(",")
setup_render(res=256)
# The levels alone: otherwise the finest level is not drawn magnified but at a finer octave of the TAM
# (tests/render/test_octaves.py), and nothing is cut; the cut still applies wherever a level is magnified
# (World stroke size, a level bias, Relative stroke size on a large render).
scene.tam_hatching.stroke_size = "WORLD"
add_camera(ortho=2.0)
add_sun(theta=math.acos(0.5))  # darkness 0.5
plane = add_plane(size=2.0, tam=tam)
res = {}
# The plane's UVs span 1 / stroke_scale tiles of 128 texels over 256 pixels: 1, 2 and 4 pixels per texel.
for scale, mag in ((2.0, 1), (1.0, 2), (0.5, 4)):
    plane.tam_hatching.stroke_scale = scale
    for scheme in schemes:
        plane.tam_hatching.scheme = scheme
        res[f"{scheme} {mag}"] = render_png(f"{out}/{scheme}_{mag}.png")
emit(res)
