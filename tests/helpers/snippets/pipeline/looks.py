"""Blender snippet of tests/render/test_pipeline.py (LOOKS), run after scene_prelude."""

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from ..child import bpy, emit
    from ..scene_prelude import (
        add_camera,
        add_plane,
        add_sun,
        aim_sun,
        load_tam,
        math,
        np,
        render_png,
        scene,
        setup_render,
        sys,
    )

tam_path, color_tam_path, out = sys.argv[1], sys.argv[2], sys.argv[3]
setup_render(res=96)
res = {}
add_camera(location=(0, 0, 3), ortho=2.0)
sun = add_sun(theta=math.acos(0.5))  # darkness 0.5
plane = add_plane(size=2.0, tam=load_tam(color_tam_path, "colour"), scale=2.0)
res["colour"] = render_png(f"{out}/colour.png")

# Paper colour and a transparent film.
plane.tam_hatching.tam = load_tam(tam_path)
scene.tam_hatching.paper_color = (1.0, 0.8, 0.6)
plane.scale = (0.5, 0.5, 1.0)
res["paper"] = render_png(f"{out}/paper.png")
scene.render.film_transparent = True
res["transparent"] = render_png(f"{out}/transparent.png")
scene.render.film_transparent = False
scene.tam_hatching.paper_color = (1.0, 1.0, 1.0)
plane.scale = (1.0, 1.0, 1.0)

# Threshold scheme with a modulation image: left half black, right half white.
img = bpy.data.images.new("mod", 8, 8)
px = np.ones((8, 8, 4), np.float32)
px[:, :4, :3] = 0.0
img.pixels.foreach_set(px.ravel())
plane.tam_hatching.scheme = "THRESHOLD"
sun.rotation_euler = (math.acos(0.75), 0.0, 0.0)  # darkness 0.25
res["unmodulated"] = render_png(f"{out}/unmodulated.png")
plane.tam_hatching.modulation_image = img
plane.tam_hatching.modulation_strength = 0.5
res["modulated"] = render_png(f"{out}/modulated.png")

# Shadows: a small plane hovering over the lit one; the sun casts its shadow 0.25 units toward +x.
plane.tam_hatching.modulation_image = None
plane.tam_hatching.scheme = "VOLUME"
aim_sun(sun, (0.5, 0.0, -1.0))
add_plane(size=0.6, location=(0.0, 0.0, 0.5)).tam_hatching.ambient = 1.0
scene.tam_hatching.use_shadows = True
res["shadow"] = render_png(f"{out}/shadow.png")
scene.tam_hatching.use_shadows = False
res["no_shadow"] = render_png(f"{out}/no_shadow.png")
emit(res)
