"""Blender snippet of tests/render/test_lapped.py (FORM, its start), run after scene_prelude; before
form/torus_view_prelude, form/principal_directions_prelude and lapped/form.
"""

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from ..scene_prelude import load_tam, setup_render, sys

tam_path, out, res = sys.argv[1], sys.argv[2], int(sys.argv[3])
setup_render(res=res)
tam = load_tam(tam_path)
