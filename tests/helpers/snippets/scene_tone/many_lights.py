"""Blender snippet of tests/render/test_scene_tone.py (MANY_LIGHTS), run after scene_prelude,
scene_tone/eevee_prelude.
"""

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from ..child import bpy, emit
    from ..scene_prelude import (
        math,
        pipeline,
        render_png,
        scene,
    )
    from .eevee_prelude import (
        hatch_finely,
        light,
        new_scene,
        out,
        render_objects,
        render_pair,
        sphere_on_floor,
    )

rows = []


def windows():
    """A row of 13 area lights, as at windows along a hall, over a floor, a back wall and three spheres."""
    new_scene("AgX", world=(0.02, 0.02, 0.02))
    scene.camera.location, scene.camera.rotation_euler = (0.0, -11.0, 3.2), (math.radians(80), 0, 0)
    scene.camera.data.lens = 30.0
    bpy.ops.mesh.primitive_plane_add(size=1.0, location=(0, 1, 0))
    floor = bpy.context.object
    floor.scale = (16.0, 8.0, 1.0)
    bpy.ops.mesh.primitive_plane_add(size=1.0, location=(0, 3.0, 2.0), rotation=(math.radians(90), 0, 0))
    wall = bpy.context.object
    wall.scale = (16.0, 4.0, 1.0)
    for ob in (floor, wall):
        hatch_finely(ob)
    for x in (-4.5, 0.0, 4.5):
        bpy.ops.mesh.primitive_uv_sphere_add(segments=48, ring_count=24, radius=0.9, location=(x, 1.0, 0.9))
        bpy.ops.object.shade_smooth()
        hatch_finely(bpy.context.object)
    for k in range(13):
        light(
            "AREA",
            location=(-6.0 + k, 0.0, 3.0),
            direction=(0.0, 0.4, -1.0),
            energy=80.0,
            size=0.6,
            use_shadow=False,
        )


def grid():
    """24 point lights in a 6 x 4 grid under a ceiling, over a sphere on a floor: 8 beyond the shader's 16."""
    new_scene("AgX", world=(0.02, 0.02, 0.02))
    sphere_on_floor()
    for i in range(6):
        for j in range(4):
            light("POINT", location=(-2.5 + i, -1.5 + j, 3.2), energy=60.0, use_shadow=False)


def render_with_first(name, n):
    """The engine with only the first ``n`` lights: what a shader taking ``n`` lights, the rest dropped,
    drew (the order the depsgraph gives them, creation order here).
    """
    lights = [ob for ob in scene.objects if ob.type == "LIGHT"]
    for k, ob in enumerate(lights):
        ob.hide_render = k >= n
    path = render_png(f"{out}/{name}_first{n}.png")
    for ob in lights:
        ob.hide_render = False
    return path


for name, build in (("windows", windows), ("grid", grid)):
    build()
    row = render_pair(name)
    notes = [n for n in pipeline.render_frame(bpy.context.evaluated_depsgraph_get()).notes if "lights" in n]
    row += [render_with_first(name, 8), render_with_first(name, 16), render_objects(name), notes]
    rows.append(row)
emit(rows)
