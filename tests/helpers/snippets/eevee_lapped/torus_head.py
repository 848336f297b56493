"""Blender snippet of tests/nodes/test_eevee_lapped.py (TORUS and MADE_ON_RENDER, their start), run after
scene_prelude; before form/torus_view_prelude, form/principal_directions_prelude and eevee_lapped/torus or
eevee_lapped/made_on_render.
"""

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from ..scene_prelude import load_tam, scene, setup_render, sys

tam_path, out, res, step = sys.argv[1], sys.argv[2], int(sys.argv[3]), int(sys.argv[4])
setup_render(res=res, tone_from="SCENE")
scene.render.film_transparent = True
tam = load_tam(tam_path)
