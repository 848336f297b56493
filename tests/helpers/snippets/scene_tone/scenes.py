"""Blender snippet of tests/render/test_scene_tone.py (SCENES), run after scene_prelude,
scene_tone/eevee_prelude.
"""

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from ..child import bpy, emit
    from ..scene_prelude import (
        compat,
        math,
        np,
        scene,
        sys,
    )
    from .eevee_prelude import (
        diffuse,
        hatch_finely,
        light,
        new_scene,
        render_objects,
        render_pair,
        sphere_on_floor,
    )


def sun_scene(view, degrees):
    new_scene(view)
    sphere_on_floor()
    a = math.radians(degrees)
    light("SUN", direction=(0.3, math.sin(a), -math.cos(a)), energy=3.0)


# Point, spot and area lights here cast no shadow (in both engines): these scenes check their units.
def point_scene():
    new_scene("AgX", world=(0.05, 0.05, 0.05))
    sphere_on_floor()
    light("POINT", location=(2.0, -2.0, 3.5), energy=1000.0, use_shadow=False)


def spot_scene():
    new_scene("AgX", world=(0.02, 0.02, 0.02))
    sphere_on_floor()
    light(
        "SPOT",
        location=(0.0, -3.0, 5.0),
        direction=(0.0, 0.5, -1.0),
        energy=2000.0,
        spot_size=math.radians(50),
        spot_blend=0.3,
        use_shadow=False,
    )


def area_scene():
    new_scene("AgX", world=(0.02, 0.02, 0.02))
    sphere_on_floor()
    light(
        "AREA",
        location=(-1.5, -2.0, 3.0),
        direction=(0.4, 0.6, -0.8),
        energy=800.0,
        size=2.0,
        use_shadow=False,
    )


def world_scene():
    new_scene("AgX", world=(0.6, 0.6, 0.6))
    sphere_on_floor()


def environment_scene(turn=0.0):
    """An equirectangular world: bright toward +X and the zenith, dark elsewhere; ``turn``: a Mapping
    node's rotation about Z before the lookup.
    """
    new_scene("AgX")
    w = bpy.data.worlds.new("env")
    scene.world = w
    compat.use_node_tree(w)
    h, wd = 32, 64
    v, u = np.mgrid[0:h, 0:wd]
    lon = (0.5 - (u + 0.5) / wd) * 2 * math.pi
    lat = ((v + 0.5) / h - 0.5) * math.pi
    glow = np.clip(np.cos(lat) * np.cos(lon), 0, 1) ** 4 * 3.0 + np.clip(np.sin(lat), 0, 1) * 0.4
    px = np.ones((h, wd, 4), np.float32)
    px[..., :3] = (glow + 0.02)[..., None]
    img = bpy.data.images.new("env", wd, h, float_buffer=True)
    img.pixels.foreach_set(px.ravel())
    tex = w.node_tree.nodes.new("ShaderNodeTexEnvironment")
    tex.image = img
    w.node_tree.links.new(tex.outputs["Color"], w.node_tree.nodes["Background"].inputs[0])
    if turn:
        coords = w.node_tree.nodes.new("ShaderNodeTexCoord")
        mapping = w.node_tree.nodes.new("ShaderNodeMapping")
        mapping.inputs["Rotation"].default_value = (0.0, 0.0, turn)
        w.node_tree.links.new(coords.outputs["Generated"], mapping.inputs["Vector"])
        w.node_tree.links.new(mapping.outputs["Vector"], tex.inputs["Vector"])
    sphere_on_floor()


def coloured_scene():
    new_scene("Standard", world=(0.1, 0.1, 0.1))
    red, _ = diffuse("red", (0.8, 0.05, 0.05), principled=True)
    blue, _ = diffuse("blue", (0.1, 0.2, 0.6))
    sphere_on_floor(red, blue)
    light("SUN", direction=(0.4, 0.6, -0.7), energy=4.0, color=(1.0, 0.9, 0.7))


def textured_scene():
    new_scene("Standard", world=(0.1, 0.1, 0.1))
    img = bpy.data.images.new("checker", 64, 64)
    img.generated_type = "COLOR_GRID"
    m, b = diffuse("textured", (1, 1, 1))
    tex = m.node_tree.nodes.new("ShaderNodeTexImage")
    tex.image = img
    m.node_tree.links.new(tex.outputs["Color"], b.inputs[0])
    sphere_on_floor(floor_mat=m)
    light("SUN", direction=(0.3, 0.5, -0.8), energy=4.0)


def procedural_scene():
    """Checker Textures as tutorials use them: the floor's at its default (generated) coordinates, the
    sphere's at UV through a Mapping node, mixed into a colour.
    """
    new_scene("AgX", world=(0.1, 0.1, 0.1))
    fm, fb = diffuse("floor", (1, 1, 1), principled=True)
    chk = fm.node_tree.nodes.new("ShaderNodeTexChecker")
    chk.inputs["Scale"].default_value = 3.0
    chk.inputs["Color1"].default_value = (0.8, 0.8, 0.8, 1.0)
    chk.inputs["Color2"].default_value = (0.05, 0.05, 0.05, 1.0)
    fm.node_tree.links.new(chk.outputs["Color"], fb.inputs["Base Color"])
    sm, sb = diffuse("sphere", (1, 1, 1))
    nt = sm.node_tree
    coords, mapping = nt.nodes.new("ShaderNodeTexCoord"), nt.nodes.new("ShaderNodeMapping")
    mapping.inputs["Scale"].default_value = (2.0, 1.0, 1.0)
    mapping.inputs["Location"].default_value = (0.25, 0.0, 0.0)
    sc = nt.nodes.new("ShaderNodeTexChecker")
    sc.inputs["Scale"].default_value = 3.0
    mix = nt.nodes.new("ShaderNodeMix")
    mix.data_type, mix.blend_type = "RGBA", "MULTIPLY"
    sockets = {i.identifier: i for i in mix.inputs}
    sockets["Factor_Float"].default_value = 1.0
    sockets["B_Color"].default_value = (0.9, 0.5, 0.2, 1.0)
    nt.links.new(coords.outputs["UV"], mapping.inputs["Vector"])
    nt.links.new(mapping.outputs["Vector"], sc.inputs["Vector"])
    nt.links.new(sc.outputs["Fac"], sockets["A_Color"])
    nt.links.new(next(o for o in mix.outputs if o.identifier == "Result_Color"), sb.inputs["Color"])
    sphere_on_floor(sm, fm)
    light("SUN", direction=(0.3, 0.5, -0.8), energy=4.0)


def emissive_scene():
    """Light given off: a Principled BSDF's Emission on the sphere, an Emission shader on a panel."""
    new_scene("AgX", world=(0.1, 0.1, 0.1))
    sm, sb = diffuse("glow", (0.2, 0.2, 0.2), principled=True)
    sb.inputs["Emission Color"].default_value = (1.0, 0.6, 0.3, 1.0)
    sb.inputs["Emission Strength"].default_value = 0.6
    _sphere, _ = sphere_on_floor(sm)
    pm = bpy.data.materials.new("panel")
    compat.use_node_tree(pm)
    nt = pm.node_tree
    nt.nodes.clear()
    em = nt.nodes.new("ShaderNodeEmission")
    em.inputs["Color"].default_value = (0.2, 0.4, 0.8, 1.0)
    em.inputs["Strength"].default_value = 1.5
    nt.links.new(em.outputs[0], nt.nodes.new("ShaderNodeOutputMaterial").inputs["Surface"])
    bpy.ops.mesh.primitive_plane_add(size=1.6, location=(-2.2, 0.5, 1.2), rotation=(math.radians(80), 0, 0))
    panel = bpy.context.object
    panel.data.materials.append(pm)
    hatch_finely(panel)
    light("SUN", direction=(0.3, 0.5, -0.8), energy=2.0)


def principled_scene(**inputs):
    """A Principled BSDF sphere under a sun and a grey world: EEVEE shows its metal and glass as the world
    they reflect or let through, not as the sun's diffuse light.
    """
    new_scene("AgX", world=(0.3, 0.3, 0.3))
    m, b = diffuse("principled", (0.8, 0.8, 0.8), principled=True)
    for k, v in inputs.items():
        b.inputs[k].default_value = v
    sphere_on_floor(sphere_mat=m)
    light("SUN", direction=(0.3, 0.5, -0.8), energy=3.0)


def saturated_scene():
    """Saturated colours under AgX, which mixes the channels: a bright red shows lighter, a green darker,
    than the grey curve per channel says (the colour lookup of the display luma).
    """
    new_scene("AgX", world=(0.1, 0.1, 0.1))
    red, _ = diffuse("red", (0.8, 0.02, 0.02), principled=True)
    green, _ = diffuse("green", (0.05, 0.7, 0.05))
    sphere_on_floor(red, green)
    light("SUN", direction=(0.3, 0.5, -0.8), energy=5.0)


def backface_scene():
    """Planes seen from behind (one mirrored by a negative scale), lit from the camera's side."""
    new_scene("Standard", world=(0.05, 0.05, 0.05))
    for x, sx in ((-1.6, 1.0), (1.6, -1.0)):
        bpy.ops.mesh.primitive_plane_add(size=2.5, location=(x, 0.0, 1.2), rotation=(math.radians(-80), 0, 0))
        p = bpy.context.object
        p.scale.x = sx
        hatch_finely(p)
    light("SUN", direction=(0.2, 1.0, -0.5), energy=3.0)


def linked_scene():
    """Light and shadow linking: the sun lights the sphere and the floor, not the cube (its receiver
    collection), and the sphere casts none of its shadow (its blocker collection leaves it out); a point
    light lights the cube alone.
    """
    new_scene("AgX", world=(0.05, 0.05, 0.05))
    s, f = sphere_on_floor()
    s.location.x = -1.3
    bpy.ops.mesh.primitive_cube_add(size=1.4, location=(1.5, 0.6, 0.7))
    cube = bpy.context.object
    hatch_finely(cube)
    sun = light("SUN", direction=(0.6, 0.5, -0.6), energy=4.0)
    receivers = bpy.data.collections.new("sun receivers")  # included (the default state)
    receivers.objects.link(s)
    receivers.objects.link(f)
    sun.light_linking.receiver_collection = receivers
    blockers = bpy.data.collections.new("sun blockers")
    blockers.objects.link(s)
    blockers.collection_objects[0].light_linking.link_state = "EXCLUDE"
    sun.light_linking.blocker_collection = blockers
    point = light("POINT", location=(3.0, -2.5, 2.5), energy=800.0, use_shadow=False)
    only = bpy.data.collections.new("point receivers")
    only.objects.link(cube)
    point.light_linking.receiver_collection = only


def exposure_scene(ev):
    new_scene("AgX", exposure=ev, world=(0.05, 0.05, 0.05))
    sphere_on_floor()
    light("SUN", direction=(0.4, 0.6, -0.7), energy=3.0)


BUILDERS = {
    "sun_standard_0": lambda: sun_scene("Standard", 0),
    "sun_standard_40": lambda: sun_scene("Standard", 40),
    "sun_standard_70": lambda: sun_scene("Standard", 70),
    "sun_agx_0": lambda: sun_scene("AgX", 0),
    "sun_agx_40": lambda: sun_scene("AgX", 40),
    "sun_agx_70": lambda: sun_scene("AgX", 70),
    "point": point_scene,
    "spot": spot_scene,
    "area": area_scene,
    "world": world_scene,
    "environment": environment_scene,
    "environment_turned": lambda: environment_scene(math.radians(120)),
    "coloured": coloured_scene,
    "textured": textured_scene,
    "procedural": procedural_scene,
    "emissive": emissive_scene,
    "metal": lambda: principled_scene(Metallic=1.0),
    "glass": lambda: principled_scene(**{"Transmission Weight": 1.0}),
    "saturated": saturated_scene,
    "backface": backface_scene,
    "linked": linked_scene,
    "exposure_plus1": lambda: exposure_scene(1.0),
    "exposure_minus1": lambda: exposure_scene(-1.0),
}
rows = []
for name in sys.argv[3].split(","):
    BUILDERS[name]()
    rows.append([*render_pair(name), render_objects(name)])
emit(rows)
