"""Blender snippet of tests/render/test_lapped_viewport.py (VIEWPORTS, its start), run after scene_prelude;
before form/torus_view_prelude, form/principal_directions_prelude and lapped_viewport/viewports.
"""

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from ..scene_prelude import load_tam, setup_render, sys

tam_path, out, res, step = sys.argv[1], sys.argv[2], int(sys.argv[3]), int(sys.argv[4])
setup_render(res=res)
tam = load_tam(tam_path)
