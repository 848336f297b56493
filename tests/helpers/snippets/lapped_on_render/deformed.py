"""Blender snippet of tests/render/test_lapped_on_render.py (DEFORMED), run after scene_prelude and
form/rigged_tube_prelude.
"""

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from ..child import emit
    from ..form.rigged_tube_prelude import key, out, pose
    from ..scene_prelude import render_png, scene

result = {}
for on in (False, True):
    scene.tam_hatching.lapped_on_render = on
    result[f"{on} rest"] = render_png(f"{out}/{on}_rest.png")
    key.value = 1.0
    result[f"{on} shape key"] = render_png(f"{out}/{on}_key.png")
    key.value = 0.0
    pose.location = (0.3, 0, 0)
    result[f"{on} bone"] = render_png(f"{out}/{on}_bone.png")
    pose.location = (0, 0, 0)
emit(result)
