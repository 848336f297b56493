"""Blender snippet of tests/render/test_repetition.py (REPETITION), run after scene_prelude."""

from typing import TYPE_CHECKING

from tam_hatching.render import mesh_batches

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

tam_path, out, res, tiles = sys.argv[1], sys.argv[2], int(sys.argv[3]), float(sys.argv[4])
setup_render(res=res)
tam = load_tam(tam_path)
# A 2 x 2 plane filling an orthographic view: UVs 0..1 across it, object coordinates -1..1.
plane = add_plane(size=2.0, tam=tam, scheme="THRESHOLD", scale=tiles)
add_camera(location=(0, 0, 4), ortho=2.0)
add_sun(theta=math.acos(0.5))  # darkness 0.5

paths = {"island": mesh_batches.object_arrays(plane).islands[0].tolist()}
for mapping in ("uv", "box"):
    if mapping == "box":
        plane.data.uv_layers.remove(plane.data.uv_layers[0])
        scene.tam_hatching.lapped_on_render = False  # the box projection, not patches made on render
        plane.tam_hatching.stroke_scale = tiles / 2.0  # tiles per object unit
    for on in (False, True):
        plane.tam_hatching.tile_variation = on
        paths[f"{mapping} {'on' if on else 'off'}"] = render_png(f"{out}/{mapping}_{int(on)}.png")
emit(paths)
