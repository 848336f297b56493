"""Blender snippet of tests/render/test_pipeline.py (MIP_STRIPES), run after scene_prelude."""

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from ..child import bpy, emit
    from ..scene_prelude import (
        add_camera,
        add_plane,
        add_sun,
        load_tam,
        np,
        render_png,
        setup_render,
        sys,
    )

out = sys.argv[1]
setup_render(res=128)
plane = add_plane(size=2.0, tam=load_tam(sys.argv[2]), scale=4.0)
add_camera(location=(0.0, 0.0, 4.0), ortho=2.0)
add_sun()
u = (np.arange(1024) + 0.5) / 1024
stripes = np.where(np.sin(2 * np.pi * 130 * u) > 0, 1.0, 0.0)
res = {}
for name, lum in (("stripes", stripes), ("flat", np.full(1024, stripes.mean()))):
    img = bpy.data.images.new(name, 1024, 16)
    img.colorspace_settings.name = "Non-Color"  # pixel values are the luminance
    px = np.ones((16, 1024, 4), np.float32)
    px[..., :3] = lum[None, :, None]
    img.pixels.foreach_set(px.ravel())
    plane.tam_hatching.modulation_image = img
    res[name] = render_png(f"{out}/mod_{name}.png")
emit(res)
