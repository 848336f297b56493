"""Blender snippet of tests/render/test_scene_tone.py (PAPER), run after scene_prelude,
scene_tone/eevee_prelude.
"""

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from ..child import bpy, emit
    from ..scene_prelude import (
        math,
        render_png,
        scene,
    )
    from .eevee_prelude import (
        diffuse,
        hatch_finely,
        light,
        new_scene,
        out,
        render_pair,
    )

"""A white plane under a strong sun and a black sphere, seen against the background: EEVEE's white must
be bare paper, its black full ink, and the background paper exactly, whatever the view transform."""
res = []
for view, look, ev in (
    ("AgX", "None", 0.0),
    ("Filmic", "None", 0.0),
    ("AgX", "AgX - Punchy", 0.5),
    ("Standard", "None", -1.0),
):
    new_scene(view, exposure=ev, world=(0.05, 0.05, 0.05))
    scene.view_settings.look = look
    white, _ = diffuse("white", (1.0, 1.0, 1.0))
    black, _ = diffuse("black", (0.0, 0.0, 0.0))
    bpy.ops.mesh.primitive_plane_add(size=3.0, location=(-1.3, 0, 1.0), rotation=(math.radians(72), 0, 0))
    plane = bpy.context.object
    plane.data.materials.append(white)
    bpy.ops.mesh.primitive_uv_sphere_add(radius=0.8, location=(1.3, 0, 1.0))
    sphere = bpy.context.object
    sphere.data.materials.append(black)
    for ob in (plane, sphere):
        hatch_finely(ob)
    light("SUN", direction=(0.0, 1.0, -0.35), energy=150.0)
    name = f"{view}_{look}_{ev}".replace(" ", "")
    row = render_pair(name)
    scene.render.film_transparent = False  # the background is paper
    row.append(render_png(f"{out}/{name}_paper.png"))
    scene.render.dither_intensity = 1.0  # the factory setting: noise of about one level
    row.append(render_png(f"{out}/{name}_dither.png"))
    res.append(row)
emit(res)
