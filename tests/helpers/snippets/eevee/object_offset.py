"""Blender snippet of tests/nodes/test_eevee.py (OBJECT_OFFSET), run after scene_prelude,
eevee/eevee_prelude.
"""

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from ..child import emit
    from ..scene_prelude import (
        add_camera,
        add_plane,
        add_sun,
        load_tam,
        pipeline,
        render_png,
        scene,
        sys,
    )
    from .eevee_prelude import (
        eevee_group,
        hatch,
        setup_eevee,
        white_material,
    )

tam_path, out = sys.argv[1], sys.argv[2]
setup_eevee(res=256)
scene.render.resolution_y = 128
tam = load_tam(tam_path)
# Two planes with the same UVs and one material, side by side: 128 px each, tiles of 64 px.
planes = [add_plane(size=2.0, location=(x, 0, 0), tam=tam, scale=2.0) for x in (-1.0, 1.0)]
m = white_material(planes[0])
planes[1].data.materials.append(m)
add_camera(location=(0, 0, 4), ortho=4.0)
add_sun(energy=1.41)  # display 0.7 under Standard: darkness 0.3
hatch(planes)
expected = [[*list(pipeline.tile_vary(p.name, True, 0)[1:3]), 0.0] for p in planes]
res = {"on": render_png(f"{out}/on.png"), "stored_on": [list(p[eevee_group.TILE_PROP]) for p in planes]}
res["expected"] = expected
for p in planes:
    p.tam_hatching.tile_variation = False  # the depsgraph handler stores the offset again: zero
res["off"] = render_png(f"{out}/off.png")
res["stored_off"] = [list(p[eevee_group.TILE_PROP]) for p in planes]
emit(res)
