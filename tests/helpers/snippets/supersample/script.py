"""Blender snippet of tests/render/test_supersample.py (SCRIPT), run after scene_prelude."""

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

tam_path, out = sys.argv[1], sys.argv[2]
setup_render(res=128)
tam = load_tam(tam_path)
add_plane(size=2.0, tam=tam, scheme="THRESHOLD", scale=2.0)  # 2 tiles across 128 px: level 64, 1:1
add_camera(location=(0, 0, 4), ortho=2.0)
add_sun(theta=math.radians(60))  # darkness 1 - cos 60 = 0.5
files = {}
for ss in (1, 2, 4):
    scene.tam_hatching.supersample = ss
    files[ss] = render_png(f"{out}/ss{ss}.png")
emit(files)
