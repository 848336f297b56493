"""Blender snippet of tests/render/test_lapped_evaluated.py (RIGGED_MIRROR), run after tori_prelude (two
tori, one the Mirror's copy of the other), moved 0.15 m left and bound to a bone by an Armature after the
Mirror: drawn at rest and with the bone moved 0.3 m along x, first through lapped patches (made on the
mirrored base mesh), then with Lapped Patches on Render off (the box projection, the control).
"""

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from ..child import emit
    from ..scene_prelude import add_bone_rig, render_png, scene
    from .tori_prelude import out, torus

torus.location.x = -0.15
pose = add_bone_rig(torus)
r = {}
for on in (True, False):
    scene.tam_hatching.lapped_on_render = on
    method = "lapped" if on else "box"
    for x in (0.0, 0.3):
        pose.location = (x, 0, 0)  # the bone's local x is the world x here (it points up +Z)
        print(f"-- {method} {x}", flush=True)
        r[f"{method} {x}"] = render_png(f"{out}/{method}_{x}.png")
emit(r)
