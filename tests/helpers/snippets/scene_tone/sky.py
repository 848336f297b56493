"""Blender snippet of tests/render/test_scene_tone.py (SKY), run after scene_prelude,
scene_tone/eevee_prelude.
"""

from typing import TYPE_CHECKING

from tam_hatching.render import world_probe

if TYPE_CHECKING:
    from ..child import bpy, emit
    from ..scene_prelude import (
        compat,
        math,
        pipeline,
        render_png,
        scene,
        sys,
    )
    from .eevee_prelude import (
        hatch_finely,
        new_scene,
        out,
        render_objects,
        render_pair,
        sphere_on_floor,
    )

rows = []


def sky_world(kind, elevation=35.0, rotation=30.0, strength=0.25):
    w = bpy.data.worlds.new(f"sky {kind}")
    scene.world = w
    compat.use_node_tree(w)
    nt = w.node_tree
    sky = nt.nodes.new("ShaderNodeTexSky")
    sky.sky_type = kind
    sky.sun_elevation, sky.sun_rotation = math.radians(elevation), math.radians(rotation)
    if kind in ("PREETHAM", "HOSEK_WILKIE"):
        sky.sun_direction = (
            math.cos(math.radians(elevation)) * math.sin(math.radians(rotation)),
            math.cos(math.radians(elevation)) * math.cos(math.radians(rotation)),
            math.sin(math.radians(elevation)),
        )
    bg = nt.nodes["Background"]
    nt.links.new(sky.outputs[0], bg.inputs["Color"])
    bg.inputs["Strength"].default_value = strength
    w.color = (0.05, 0.05, 0.05)  # the viewport colour: what lit the scene before it was evaluated
    return w


def gradient_world():
    """A Gradient Texture from below to the zenith through a Color Ramp, mixed with a constant."""
    w = bpy.data.worlds.new("gradient")
    scene.world = w
    compat.use_node_tree(w)
    nt = w.node_tree
    tc = nt.nodes.new("ShaderNodeTexCoord")
    grad = nt.nodes.new("ShaderNodeTexGradient")
    grad.gradient_type = "LINEAR"
    mapping = nt.nodes.new("ShaderNodeMapping")
    mapping.inputs["Rotation"].default_value = (0.0, -math.pi / 2, 0.0)  # x becomes z: below 0, zenith 1
    ramp = nt.nodes.new("ShaderNodeValToRGB")
    ramp.color_ramp.elements[0].color = (0.02, 0.015, 0.01, 1.0)
    ramp.color_ramp.elements[1].color = (0.5, 0.7, 1.2, 1.0)
    mix = nt.nodes.new("ShaderNodeMix")
    mix.data_type = "RGBA"
    sockets = {i.identifier: i for i in mix.inputs}
    sockets["Factor_Float"].default_value = 0.3
    sockets["B_Color"].default_value = (0.9, 0.6, 0.3, 1.0)
    nt.links.new(tc.outputs["Generated"], mapping.inputs["Vector"])
    nt.links.new(mapping.outputs["Vector"], grad.inputs["Vector"])
    nt.links.new(grad.outputs["Fac"], ramp.inputs["Fac"])
    nt.links.new(ramp.outputs["Color"], sockets["A_Color"])
    result = next(o for o in mix.outputs if o.identifier == "Result_Color")
    nt.links.new(result, nt.nodes["Background"].inputs[0])
    w.color = (0.05, 0.05, 0.05)
    return w


def objects():
    _s, _f = sphere_on_floor()
    bpy.ops.mesh.primitive_cube_add(size=1.2, location=(-2.0, 1.0, 0.6), rotation=(0, 0, 0.5))
    hatch_finely(bpy.context.object)
    bpy.ops.mesh.primitive_cylinder_add(radius=0.5, depth=1.6, location=(2.0, 1.2, 0.8))
    bpy.ops.object.shade_smooth()
    hatch_finely(bpy.context.object)


def room():
    """A room 6 m wide with a window in its back wall and a sphere inside, seen through its open front."""
    walls = [
        ((0, 0, 0), (6, 6, 0.2)),
        ((0, 0, 4), (6, 6, 0.2)),
        ((-3, 0, 2), (0.2, 6, 4)),
        ((3, 0, 2), (0.2, 6, 4)),
    ]
    # The back wall at y = 3 with a window 2 m x 1.6 m: four pieces round the hole.
    walls += [
        ((0, 3, 0.7), (6, 0.2, 1.4)),
        ((0, 3, 3.2), (6, 0.2, 1.6)),
        ((-2, 3, 2.2), (2, 0.2, 1.6)),
        ((2, 3, 2.2), (2, 0.2, 1.6)),
    ]
    pieces = []
    for loc, size in walls:
        bpy.ops.mesh.primitive_cube_add(size=1.0, location=loc)
        ob = bpy.context.object
        ob.scale = size
        hatch_finely(ob)
        pieces.append(ob)
    # One object for the back wall (render_objects tells seven objects apart).
    bpy.ops.object.select_all(action="DESELECT")
    for ob in pieces[4:]:
        ob.select_set(True)
    bpy.context.view_layer.objects.active = pieces[4]
    bpy.ops.object.join()
    bpy.ops.mesh.primitive_uv_sphere_add(segments=48, ring_count=24, radius=0.8, location=(0.5, 0.5, 0.9))
    bpy.ops.object.shade_smooth()
    hatch_finely(bpy.context.object)


SCENES = {
    "multiple": lambda: (sky_world("MULTIPLE_SCATTERING"), objects()),
    "single": lambda: (sky_world("SINGLE_SCATTERING", elevation=20.0, rotation=-40.0), objects()),
    "preetham": lambda: (sky_world("PREETHAM", strength=0.6), objects()),
    "hosek": lambda: (sky_world("HOSEK_WILKIE", strength=1.5), objects()),
    "gradient": lambda: (gradient_world(), objects()),
    "room": lambda: (sky_world("MULTIPLE_SCATTERING", elevation=25.0, rotation=-10.0), room()),
}
for name in sys.argv[3].split(","):
    new_scene("AgX")
    SCENES[name]()
    if name == "room":
        scene.camera.location, scene.camera.rotation_euler = (0.0, -7.5, 2.0), (math.radians(90), 0, 0)
    row = render_pair(name)
    notes = [n for n in pipeline.render_frame(bpy.context.evaluated_depsgraph_get()).notes if "world" in n]
    # Control: today's behaviour, the world unevaluated (its viewport colour lights the scene).
    world_probe._CACHE.clear()
    kept = world_probe.ensure
    world_probe.ensure = lambda world: None
    world_probe._disk_path = lambda key: None
    row.append(render_png(f"{out}/{name}_unevaluated.png"))
    world_probe.ensure = kept
    row += [render_objects(name), notes]
    rows.append(row)
emit(rows)
