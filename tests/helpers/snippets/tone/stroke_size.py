"""Blender snippet of tests/render/test_tone.py (STROKE_SIZE), run after scene_prelude."""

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
        setup_render,
        sys,
    )

tam_path, out = sys.argv[1], sys.argv[2]
setup_render(res=256)
tam = load_tam(tam_path)
# Two tiles of the 128-texel finest level across the view at distance 1: one texel per pixel.
add_plane(size=40.0, tam=tam, scale=40.0 / (0.5 * 36.0 / 50.0))
cam = add_camera()
add_sun(theta=math.acos(1.0 - 0.3))
res = []
for dist in (0.25, 1.0, 4.0):
    cam.location = (0.0, 0.0, dist)
    res.append(render_png(f"{out}/distance_{dist}.png"))
emit(res)
