"""Blender snippet of tests/render/test_pipeline.py (CAMERAS), run after scene_prelude."""

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from ..child import emit
    from ..scene_prelude import (
        add_camera,
        add_plane,
        add_sun,
        render_png,
        scene,
        setup_render,
        sys,
    )

out = sys.argv[1]
setup_render(res=120, res_y=80, tones=16, size=64, levels=2)
# A dark square (tone offset 1) at the origin, seen from above.
sq = add_plane(size=0.5)
sq.tam_hatching.tone_offset = 1.0
cam = add_camera(location=(0, 0, 5), ortho=4.0)
add_sun()
res = {}
res["ortho"] = render_png(f"{out}/ortho.png")
cam.data.shift_x = 0.25
res["ortho_shift"] = render_png(f"{out}/ortho_shift.png")
cam.data.type = "PERSP"
cam.data.shift_x = 0.0
res["persp"] = render_png(f"{out}/persp.png")
cam.data.shift_y = -0.2
res["persp_shift"] = render_png(f"{out}/persp_shift.png")
scene.render.resolution_percentage = 50
res["half"] = render_png(f"{out}/half.png")
emit(res)
