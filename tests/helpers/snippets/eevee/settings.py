"""Blender snippet of tests/nodes/test_eevee.py (SETTINGS), run after scene_prelude, eevee/eevee_prelude."""

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from ..child import emit
    from ..scene_prelude import (
        add_camera,
        add_plane,
        add_sun,
        load_tam,
        render_png,
        scene,
        sys,
    )
    from .eevee_prelude import (
        eevee_group,
        group_nodes,
        hatch,
        setup_eevee,
        white_material,
    )

tam_path, out = sys.argv[1], sys.argv[2]
setup_eevee(res=128)
tam = load_tam(tam_path)
plane = add_plane(size=2.0, tam=tam, scale=2.0)
plane.tam_hatching.tile_variation = False  # the same tiling as the engine's (no islands or patches there)
white_material(plane, color=(1.0, 1.0, 1.0, 1.0))
add_camera(location=(0, 0, 4), ortho=2.0)
add_sun(energy=1.41)  # display 0.7 under Standard: darkness 0.3
s = plane.tam_hatching
SET = {"stroke_rotation": 1.1, "tone_gamma": 0.6, "tone_contrast": 1.4, "tone_offset": 0.1, "lod_bias": -1.0}
for name, value in SET.items():
    setattr(s, name, value)
hatch([plane])
node = group_nodes(plane.active_material)[0]
res = {
    "inputs": {
        k: node.inputs[k].default_value
        for k in ("Rotation", "Tone Gamma", "Tone Contrast", "Tone Offset", "Level Bias")
    }
}
res["set"] = render_png(f"{out}/set.png")
scene.render.engine = "TAM_HATCHING"
res["engine"] = render_png(f"{out}/engine.png")
scene.render.engine = eevee_group.EEVEE_ENGINE
for name in SET:
    s.property_unset(name)
hatch([plane])  # brings the group node up to the object's settings again
res["defaults"] = render_png(f"{out}/defaults.png")
emit(res)
