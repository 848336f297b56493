"""Blender snippet of tests/render/test_scene_tone.py (MATERIAL_SWITCH), run after scene_prelude,
scene_tone/eevee_prelude.
"""

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from ..child import emit
    from ..scene_prelude import (
        render_png,
        scene,
    )
    from .eevee_prelude import (
        diffuse,
        light,
        new_scene,
        out,
        sphere_on_floor,
    )

new_scene("Standard", world=(0.1, 0.1, 0.1))
scene.render.film_transparent = False
red, _ = diffuse("red", (0.8, 0.02, 0.02))
sphere, floor = sphere_on_floor(red, red)
light("SUN", direction=(0.3, 0.5, -0.8), energy=3.0)
on = render_png(f"{out}/material_on.png")
sphere.tam_hatching.use_material_tone = False
floor.tam_hatching.use_material_tone = False
emit([on, render_png(f"{out}/material_off.png")])
