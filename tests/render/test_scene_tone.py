"""Scene Lighting tone against EEVEE: scenes built here, each rendered by EEVEE (1 sample) and by the
engine in the same Blender process, compared as display luminance (luma of the display values) blurred
with a Gaussian of sigma 1.5 % of the width, over the pixels where EEVEE's alpha shows a surface.

Also: white paper stays 255 under AgX and Filmic (the engine inverts the view transform), EEVEE's white
is bare paper and its black full ink, and bad input (odd light energies, a missing image, an unreadable
world) still renders, with a note in the log.
"""

from __future__ import annotations

import numpy as np
import pytest

from helpers.blender import run_bpy
from helpers.render_scene import SCENE_PRELUDE, blur, blurred_pair, compare, darkness, read_png

pytestmark = pytest.mark.blender

RES = 160
LOD_BIAS = -2.0
MAX_ERROR = 0.04

EEVEE_PRELUDE = (
    SCENE_PRELUDE
    + r'''
import os
out = sys.argv[1]
RES = int(sys.argv[2])
LOD_BIAS = float(sys.argv[4])
EEVEE = [e.identifier for e in bpy.types.RenderSettings.bl_rna.properties["engine"].enum_items
         if e.identifier.startswith("BLENDER_EEVEE")][0]


def new_scene(view="Standard", exposure=0.0, world=None):
    """An empty scene set up for both engines: camera, Standard/AgX view, film transparent."""
    global scene
    bpy.ops.wm.read_homefile(use_empty=True)
    scene = bpy.context.scene
    setup_render(res=RES, tone_from="SCENE")
    scene.tam_hatching.use_shadows = True
    scene.view_settings.view_transform = view
    scene.view_settings.exposure = exposure
    scene.render.film_transparent = True
    scene.eevee.taa_render_samples = 1
    if world is not None:
        w = bpy.data.worlds.new("world")
        w.color = world[:3]
        scene.world = w
        compat.use_node_tree(w)
        bg = w.node_tree.nodes["Background"]
        bg.inputs[0].default_value = (*world[:3], 1.0)
        bg.inputs[1].default_value = world[3] if len(world) > 3 else 1.0
    add_camera(location=(0.0, -6.0, 2.6), rotation=(math.radians(72), 0.0, 0.0))
    return scene


def diffuse(name, color, principled=False):
    m = bpy.data.materials.new(name)
    compat.use_node_tree(m)
    nt = m.node_tree
    nt.nodes.clear()
    out_node = nt.nodes.new("ShaderNodeOutputMaterial")
    if principled:
        b = nt.nodes.new("ShaderNodeBsdfPrincipled")
    else:
        b = nt.nodes.new("ShaderNodeBsdfDiffuse")
    b.inputs[0].default_value = (*color, 1.0)
    nt.links.new(b.outputs[0], out_node.inputs["Surface"])
    m.diffuse_color = (*color, 1.0)
    return m, b


def hatch_finely(ob):
    """Strokes finer than the blur, so that the comparison sees tone rather than single strokes."""
    ob.tam_hatching.stroke_scale = 8.0
    ob.tam_hatching.lod_bias = LOD_BIAS


def sphere_on_floor(sphere_mat=None, floor_mat=None):
    bpy.ops.mesh.primitive_uv_sphere_add(segments=48, ring_count=24, radius=1.0, location=(0, 0, 1))
    bpy.ops.object.shade_smooth()
    s = bpy.context.object
    bpy.ops.mesh.primitive_plane_add(size=8.0)
    f = bpy.context.object
    for ob, m in ((s, sphere_mat), (f, floor_mat)):
        if m is not None:
            ob.data.materials.append(m)
        hatch_finely(ob)
    return s, f


def light(kind, location=(0, 0, 0), direction=None, **kw):
    data = bpy.data.lights.new(kind.lower(), kind)
    for k, v in kw.items():
        setattr(data, k, v)
    ob = bpy.data.objects.new(kind.lower(), data)
    ob.location = location
    scene.collection.objects.link(ob)
    if direction is not None:
        aim_sun(ob, direction)
    return ob


def render_pair(name):
    scene.render.engine = EEVEE
    ee = render_png(f"{out}/{name}_eevee.png")
    scene.render.engine = "TAM_HATCHING"
    tam = render_png(f"{out}/{name}_tam.png")
    return [name, ee, tam]


def render_objects(name):
    """Which object each pixel shows: Workbench's flat object colours, object k (from 1) as the bits of k
    in red, green and blue, without anti-aliasing; the scene's settings come back as they were."""
    d, v = scene.display, scene.view_settings
    kept = (scene.render.engine, d.render_aa, d.shading.light, d.shading.color_type, v.view_transform, v.look,
            v.exposure)
    meshes = [ob for ob in scene.objects if ob.type == "MESH"]
    colours = [ob.color[:] for ob in meshes]
    for k, ob in enumerate(meshes, start=1):
        ob.color = (k & 1, (k >> 1) & 1, (k >> 2) & 1, 1.0)
    scene.render.engine = "BLENDER_WORKBENCH"
    d.render_aa, d.shading.light, d.shading.color_type = "OFF", "FLAT", "OBJECT"
    v.view_transform, v.look, v.exposure = "Standard", "None", 0.0
    path = render_png(f"{out}/{name}_objects.png")
    (scene.render.engine, d.render_aa, d.shading.light, d.shading.color_type, v.view_transform, v.look,
     v.exposure) = kept
    for ob, c in zip(meshes, colours):
        ob.color = c
    return path
'''
)

SCENES = r'''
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
    light("SPOT", location=(0.0, -3.0, 5.0), direction=(0.0, 0.5, -1.0), energy=2000.0,
          spot_size=math.radians(50), spot_blend=0.3, use_shadow=False)


def area_scene():
    new_scene("AgX", world=(0.02, 0.02, 0.02))
    sphere_on_floor()
    light("AREA", location=(-1.5, -2.0, 3.0), direction=(0.4, 0.6, -0.8), energy=800.0, size=2.0,
          use_shadow=False)


def world_scene():
    new_scene("AgX", world=(0.6, 0.6, 0.6))
    sphere_on_floor()


def environment_scene(turn=0.0):
    """An equirectangular world: bright toward +X and the zenith, dark elsewhere; ``turn``: a Mapping
    node's rotation about Z before the lookup."""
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
    sphere's at UV through a Mapping node, mixed into a colour."""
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
    sphere, _ = sphere_on_floor(sm)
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
    they reflect or let through, not as the sun's diffuse light."""
    new_scene("AgX", world=(0.3, 0.3, 0.3))
    m, b = diffuse("principled", (0.8, 0.8, 0.8), principled=True)
    for k, v in inputs.items():
        b.inputs[k].default_value = v
    sphere_on_floor(sphere_mat=m)
    light("SUN", direction=(0.3, 0.5, -0.8), energy=3.0)


def saturated_scene():
    """Saturated colours under AgX, which mixes the channels: a bright red shows lighter, a green darker,
    than the grey curve per channel says (the colour lookup of the display luma)."""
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
    light lights the cube alone."""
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
'''


MAX_OBJECT_ERROR = 0.075  # the worst object: 0.060 (the sphere under the area light), then 0.045
MIN_STROKES = 0.07  # std of the engine's luminance less its 1 px blur, on every object: 0.143 or more
MIN_OBJECT_PIXELS = 200


def object_ids(objects_png: str) -> np.ndarray:
    """Per pixel, the object (from 1) that render_objects coloured there; 0 for the background."""
    a = read_png(objects_png).astype(np.int64)
    ids = (a[..., 0] > 127) * 1 + (a[..., 1] > 127) * 2 + (a[..., 2] > 127) * 4
    return np.where(a[..., 3] > 127, ids, 0)


def object_failures(eevee_png: str, lum_tam: np.ndarray, ids: np.ndarray) -> dict[int, str]:
    """Objects whose tone, blurred within the object, is off EEVEE's by more than MAX_OBJECT_ERROR on
    average, or that hold no strokes (a grey with EEVEE's tone is not hatching): object id -> why.
    """
    ee = read_png(eevee_png).astype(np.float64) / 255.0
    surface = ee[..., 3] > 0.99
    lum_ee = ee[..., :3] @ np.array([0.2126, 0.7152, 0.0722])
    strokes = lum_tam - blur(lum_tam, 1.0)
    bad = {}
    for k in np.unique(ids[surface]):
        m = surface & (ids == k)
        if m.sum() < MIN_OBJECT_PIXELS:
            continue
        b_ee, b_tam = blurred_pair(lum_ee, lum_tam, m)
        err, std = float(np.abs(b_ee - b_tam)[m].mean()), float(strokes[m].std())
        if err > MAX_OBJECT_ERROR or std < MIN_STROKES:
            bad[int(k)] = f"tone error {err:.4f}, strokes {std:.3f}"
    return bad


GROUPS = {
    "suns": "sun_standard_0,sun_standard_40,sun_standard_70,sun_agx_0,sun_agx_40,sun_agx_70",
    "lights": "point,spot,area,world,environment,environment_turned",
    "materials": (
        "coloured,textured,procedural,emissive,metal,glass,saturated,backface,exposure_plus1,exposure_minus1"
    ),
}


@pytest.mark.slow
@pytest.mark.parametrize("group", list(GROUPS))
def test_tone_matches_eevee(group, tmp_path, blender_user_dirs):
    run = run_bpy(
        EEVEE_PRELUDE + SCENES,
        args=[str(tmp_path), str(RES), GROUPS[group], str(LOD_BIAS)],
        user_dirs=blender_user_dirs,
    )
    errors, flat_passes = {}, []
    for name, ee, tam, objects in run.result:
        err, b_ee, _, mask = compare(ee, tam)
        errors[name] = err
        ids = object_ids(objects)
        assert len(np.unique(ids[mask])) >= 2, name  # the object pass sees the scene's objects
        lum_tam = read_png(tam)[..., :3].astype(np.float64).mean(axis=2) / 255.0
        worst = object_failures(ee, lum_tam, ids)
        print(f"{name}: mean blurred tone error {err:.4f}; failing objects {worst}")
        assert not worst, (name, worst)
        # Control: a flat grey at EEVEE's mean tone fails every scene: by an object's tone in 14 of the 19
        # (not where EEVEE's objects share one tone: world, back faces; nor emissive, environment turned:
        # 0.053, 0.042), by the missing strokes in all. The frame's mean error alone let 5 through.
        flat = np.full(mask.shape, b_ee[mask].mean())
        if not object_failures(ee, flat, ids):
            flat_passes.append(name)
    bad = {k: round(v, 4) for k, v in errors.items() if v > MAX_ERROR}
    assert not bad, bad
    assert not flat_passes, flat_passes


PAPER = (
    EEVEE_PRELUDE
    + r'''
"""A white plane under a strong sun and a black sphere, seen against the background: EEVEE's white must
be bare paper, its black full ink, and the background paper exactly, whatever the view transform."""
res = []
for view, look, ev in (("AgX", "None", 0.0), ("Filmic", "None", 0.0), ("AgX", "AgX - Punchy", 0.5),
                       ("Standard", "None", -1.0)):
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
'''
)


@pytest.mark.slow
def test_paper_is_paper_and_eevee_extremes(tmp_path, blender_user_dirs):
    run = run_bpy(PAPER, args=[str(tmp_path), str(RES), "", str(LOD_BIAS)], user_dirs=blender_user_dirs)
    for name, ee_png, tam_png, paper_png, dither_png in run.result:
        ee = read_png(ee_png).astype(np.float64) / 255.0
        surface = ee[..., 3] > 0.99
        lum = ee[..., :3] @ np.array([0.2126, 0.7152, 0.0722])
        _, b_ee, b_tam, _ = compare(ee_png, tam_png)
        white = surface & (b_ee >= 0.99)
        black = surface & (b_ee <= 0.01)
        paper = read_png(paper_png)[..., :3]
        background = ~surface
        print(
            f"{name}: EEVEE white px {white.sum()}, black px {black.sum()}, darkness on white "
            f"{1 - b_tam[white].mean():.4f}, on black {1 - b_tam[black].mean():.4f}, background min "
            f"{paper[background].min()}"
        )
        assert white.sum() > 200 and black.sum() > 200, name  # the scene has both extremes
        assert 1.0 - b_tam[white].mean() <= 0.01, name  # bare paper where EEVEE shows white
        # Full ink where EEVEE shows black: the TAM's darkest tone (63/64 for the test TAMs).
        assert 1.0 - b_tam[black].mean() >= 63 / 64 - 0.01, name
        assert paper[background].min() == 255, name  # exact without dither
        dithered = read_png(dither_png)[..., :3]
        print(f"{name}: with dither 1, background min {dithered[background].min()}")
        assert dithered[background].min() >= 254, name
        assert lum[black].max() < 0.05


BAD_INPUT = (
    EEVEE_PRELUDE
    + r"""
new_scene("AgX")
w = bpy.data.worlds.new("sky world")
scene.world = w
compat.use_node_tree(w)
sky = w.node_tree.nodes.new("ShaderNodeTexSky")
w.node_tree.links.new(sky.outputs[0], w.node_tree.nodes["Background"].inputs[0])
w.node_tree.nodes["Background"].inputs["Strength"].default_value = float("inf")  # no light to evaluate
w.color = (0.3, 0.3, 0.3)
m, b = diffuse("missing", (1, 1, 1))
tex = m.node_tree.nodes.new("ShaderNodeTexImage")
tex.image = bpy.data.images.new("missing", 8, 8)
tex.image.source = "FILE"
tex.image.filepath = "/nonexistent/texture.png"  # a file that is gone
m.node_tree.links.new(tex.outputs["Color"], b.inputs[0])
m.diffuse_color = (0.5, 0.5, 0.5, 1.0)
sphere, floor = sphere_on_floor(floor_mat=m)
light("POINT", location=(1, -1, 3), energy=-500.0)
light("SPOT", location=(-1, -1, 3), direction=(0, 0, -1), energy=float("nan"))
light("POINT", location=(0, 0, 1), energy=1000.0, use_shadow=False)  # inside the sphere, no shadow map
light("SUN", direction=(0.3, 0.5, -0.8), energy=3.0)
scene.render.film_transparent = False
first = render_png(f"{out}/bad_input.png")
objects = render_objects("bad_input")
scene.view_settings.view_transform = "False Color"
emit([[first, render_png(f"{out}/false_color.png")], objects])
"""
)


@pytest.mark.slow
@pytest.mark.smoke
def test_bad_scene_input_renders_with_notes(tmp_path, blender_user_dirs):
    run = run_bpy(BAD_INPUT, args=[str(tmp_path), str(RES), "", str(LOD_BIAS)], user_dirs=blender_user_dirs)
    log = run.stdout + run.stderr
    notes = [line for line in log.splitlines() if "TAM Hatching:" in line]
    print("\n".join(notes))
    pngs, objects = run.result
    ids = object_ids(objects)
    for png in pngs:
        d = darkness(png)
        strokes = d - blur(d, 1.0)
        # Each surface (sphere, floor) is hatched: neither solid black nor blank paper, nor a flat grey.
        # The frame's mean alone (0.05-0.95) passed a solid black sphere and floor, 0.66 with the paper.
        per_object = [
            (round(float(d[ids == k].mean()), 3), round(float(strokes[ids == k].std()), 3)) for k in (1, 2)
        ]
        print(png, "mean darkness", round(d.mean(), 3), "sphere, floor: (mean, strokes)", per_object)
        for mean, std in per_object:
            assert 0.05 < mean < 0.95 and std > MIN_STROKES
    expected_notes = (
        "energy -500",
        "energy nan",
        "has no pixels",
        "world 'sky world': Cycles could not evaluate it",
        "inside a mesh",
        "'False Color' cannot be inverted",
    )
    for expected in expected_notes:
        assert any(expected in n for n in notes), expected


VIEWPORT_AGX = (
    EEVEE_PRELUDE
    + r"""
import gpu
from tam_hatching.render import rendered_viewport as viewport
new_scene("AgX", world=(0.2, 0.2, 0.2))
scene.view_settings.look = "AgX - Punchy"
scene.render.film_transparent = False
sphere_on_floor()
light("SUN", direction=(0.4, 0.6, -0.7), energy=3.0)
f12 = render_png(f"{out}/f12.png")  # measures the view transform and gives a GPU context
dg = bpy.context.evaluated_depsgraph_get()
state = viewport.ViewState()
viewport.update_state(state, dg, first=True)
off = viewport.draw_view(state, dg, pipeline.camera_view(dg, scene.camera, RES, RES), RES, RES)
with off.bind():
    buf = gpu.state.active_framebuffer_get().read_color(0, 0, RES, RES, 4, 0, "FLOAT")
buf.dimensions = RES * RES * 4
lin = np.asarray(buf, np.float32).reshape(RES, RES, 4)
state.free()
# What the viewport shows: its scene-linear pixels through Blender's own colour management.
img = bpy.data.images.new("viewport", RES, RES, float_buffer=True)
img.pixels.foreach_set(lin.ravel())
img.save_render(f"{out}/viewport.png", scene=scene)
emit([f12, f"{out}/viewport.png"])
"""
)


@pytest.mark.slow
def test_viewport_shows_paper_under_agx(tmp_path, blender_user_dirs):
    run = run_bpy(
        VIEWPORT_AGX, args=[str(tmp_path), str(RES), "", str(LOD_BIAS)], user_dirs=blender_user_dirs
    )
    f12, shown = (read_png(p)[..., :3].astype(int) for p in run.result)
    diff = np.abs(f12 - shown)
    print("viewport vs F12 under AgX Punchy: max", diff.max(), "mean", diff.mean())
    assert shown.max() == 255 and (shown == 255).all(axis=2).mean() > 0.1  # paper is white
    assert diff.mean() < 1.0 and np.percentile(diff, 99) <= 3


MATERIAL_SWITCH = (
    EEVEE_PRELUDE
    + r"""
new_scene("Standard", world=(0.1, 0.1, 0.1))
scene.render.film_transparent = False
red, _ = diffuse("red", (0.8, 0.02, 0.02))
sphere, floor = sphere_on_floor(red, red)
light("SUN", direction=(0.3, 0.5, -0.8), energy=3.0)
on = render_png(f"{out}/material_on.png")
sphere.tam_hatching.use_material_tone = False
floor.tam_hatching.use_material_tone = False
emit([on, render_png(f"{out}/material_off.png")])
"""
)


@pytest.mark.slow
def test_tone_from_material_switch(tmp_path, blender_user_dirs):
    """A dark red material hatches darker than Blender's default grey, which the switch falls back to."""
    run = run_bpy(
        MATERIAL_SWITCH, args=[str(tmp_path), str(RES), "", str(LOD_BIAS)], user_dirs=blender_user_dirs
    )
    on, off = (darkness(p).mean() for p in run.result)
    print(f"mean darkness: material {on:.3f}, grey 0.8 {off:.3f}")
    assert on > off + 0.15


MEASURE_SETTINGS = r"""
import tam_hatching
tam_hatching.register()
from tam_hatching.render import color_management
scene = bpy.context.scene
ims = scene.render.image_settings
scene.view_settings.view_transform = "AgX"
names = ("media_type", "file_format", "color_mode", "color_depth", "color_management")
rows = []
for k, fmt in enumerate(("FFMPEG", "OPEN_EXR", "JPEG")):
    if hasattr(ims, "media_type"):
        ims.media_type = "VIDEO" if fmt == "FFMPEG" else "IMAGE"
    ims.file_format = fmt
    scene.view_settings.exposure = 0.5 * (k + 1)  # a new view setting: measured again
    before = [getattr(ims, n, None) for n in names] + [scene.render.dither_intensity]
    white = color_management.curve_for(scene).white()
    rows.append([before, [getattr(ims, n, None) for n in names] + [scene.render.dither_intensity], white])
emit(rows)
"""


def test_measuring_leaves_output_settings(bpy_run):
    """Measuring the view transform saves a 16-bit PNG through the scene's settings: video, EXR and JPEG
    output settings come back as they were; AgX's white point follows exposure (about 16.5 / 2^EV).
    """
    for k, (before, after, white) in enumerate(bpy_run(MEASURE_SETTINGS).result):
        print(before[1], "white at", white)
        assert before == after
        assert white == pytest.approx(16.5 / 2 ** (0.5 * (k + 1)), rel=0.03)


SKY = (
    EEVEE_PRELUDE
    + r'''
from tam_hatching.render import world_probe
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
        sky.sun_direction = (math.cos(math.radians(elevation)) * math.sin(math.radians(rotation)),
                             math.cos(math.radians(elevation)) * math.cos(math.radians(rotation)),
                             math.sin(math.radians(elevation)))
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
    s, f = sphere_on_floor()
    bpy.ops.mesh.primitive_cube_add(size=1.2, location=(-2.0, 1.0, 0.6), rotation=(0, 0, 0.5))
    hatch_finely(bpy.context.object)
    bpy.ops.mesh.primitive_cylinder_add(radius=0.5, depth=1.6, location=(2.0, 1.2, 0.8))
    bpy.ops.object.shade_smooth()
    hatch_finely(bpy.context.object)


def room():
    """A room 6 m wide with a window in its back wall and a sphere inside, seen through its open front."""
    walls = [((0, 0, 0), (6, 6, 0.2)), ((0, 0, 4), (6, 6, 0.2)), ((-3, 0, 2), (0.2, 6, 4)),
             ((3, 0, 2), (0.2, 6, 4))]
    # The back wall at y = 3 with a window 2 m x 1.6 m: four pieces round the hole.
    walls += [((0, 3, 0.7), (6, 0.2, 1.4)), ((0, 3, 3.2), (6, 0.2, 1.6)), ((-2, 3, 2.2), (2, 0.2, 1.6)),
              ((2, 3, 2.2), (2, 0.2, 1.6))]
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
'''
)

SKY_GROUPS = {"skies": "multiple,single,preetham,hosek", "gradient_room": "gradient,room"}


@pytest.mark.slow
@pytest.mark.parametrize("group", list(SKY_GROUPS))
def test_sky_and_node_worlds_match_eevee(group, tmp_path, blender_user_dirs):
    """Worlds the node reading does not cover (every Sky Texture type, its sun disc taken out as EEVEE's
    world sun; a Gradient through a Color Ramp and a Mix; a room lit through its window) light the tone
    as EEVEE shows them, object by object; unevaluated (the viewport colour, as before) they fail.
    """
    run = run_bpy(
        SKY, args=[str(tmp_path), str(RES), SKY_GROUPS[group], str(LOD_BIAS)], user_dirs=blender_user_dirs
    )
    for name, ee, tam, unevaluated, objects, notes in run.result:
        ids = object_ids(objects)
        err, *_ = compare(ee, tam)
        lum_tam = read_png(tam)[..., :3].astype(np.float64).mean(axis=2) / 255.0
        lum_old = read_png(unevaluated)[..., :3].astype(np.float64).mean(axis=2) / 255.0
        worst = object_failures(ee, lum_tam, ids)
        old = object_failures(ee, lum_old, ids)
        print(f"{name}: mean blurred tone error {err:.4f}; failing objects {worst}; notes {notes}")
        print(f"{name} unevaluated: mean error {compare(ee, unevaluated)[0]:.4f}; failing objects {old}")
        assert not notes, (name, notes)
        assert not worst, (name, worst)
        assert err <= MAX_ERROR, (name, err)
        assert old, name  # the control: the viewport colour's light fails


MANY_LIGHTS = (
    EEVEE_PRELUDE
    + r'''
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
        light("AREA", location=(-6.0 + k, 0.0, 3.0), direction=(0.0, 0.4, -1.0), energy=80.0, size=0.6,
              use_shadow=False)


def grid():
    """24 point lights in a 6 x 4 grid under a ceiling, over a sphere on a floor: 8 beyond the shader's 16."""
    new_scene("AgX", world=(0.02, 0.02, 0.02))
    sphere_on_floor()
    for i in range(6):
        for j in range(4):
            light("POINT", location=(-2.5 + i, -1.5 + j, 3.2), energy=60.0, use_shadow=False)


def render_with_first(name, n):
    """The engine with only the first ``n`` lights: what a shader taking ``n`` lights, the rest dropped,
    drew (the order the depsgraph gives them, creation order here)."""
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
'''
)


@pytest.mark.slow
def test_many_lights_all_count(tmp_path, blender_user_dirs):
    """13 area lights in a row all light the tone (the shader takes 16); of 24 points in a grid the 8
    weakest at the scene's centre join the nearest of the 16 kept.  Controls: the first 8 lights alone
    (what the shader took before) fail both scenes; the first 16 alone, the rest dropped, fail the grid's
    frame bound.
    """
    run = run_bpy(MANY_LIGHTS, args=[str(tmp_path), str(RES), "", str(LOD_BIAS)], user_dirs=blender_user_dirs)
    for name, ee, tam, first8, first16, objects, notes in run.result:
        ids = object_ids(objects)
        lum = {
            k: read_png(p)[..., :3].astype(np.float64).mean(axis=2) / 255.0
            for k, p in (("tam", tam), ("first8", first8), ("first16", first16))
        }
        fails = {k: object_failures(ee, v, ids) for k, v in lum.items()}
        errs = {
            k: round(compare(ee, p)[0], 4)
            for k, p in (("tam", tam), ("first8", first8), ("first16", first16))
        }
        print(f"{name}: frame errors {errs}; failing objects {fails}; notes {notes}")
        assert not fails["tam"], (name, fails["tam"])
        assert errs["tam"] <= MAX_ERROR, name
        assert fails["first8"], name
        if name == "grid":
            # Left out, the 8 weakest leave the frame 0.044 off (the sphere 0.064 darker); as ambient light
            # it was 0.043 (the sphere 0.063 lighter); joined to their neighbours 0.030 (+0.006).
            assert errs["first16"] > MAX_ERROR, name
            assert notes == [
                "8 lights beyond the 16 strongest are added to the nearest kept light of their type"
            ]
        else:
            assert not notes, notes


LUMA_LOOKUP = r"""
import tam_hatching
from tam_hatching.core import display_curve
from tam_hatching.render import color_management

tam_hatching.register()
scene = bpy.context.scene
rows = {}
for view in ("Standard", "Filmic", "AgX"):
    scene.view_settings.view_transform = view
    lut = color_management.luma_correction(scene)
    if lut is None:
        rows[view] = None
        continue
    n = display_curve.LUT_N
    p = display_curve.lut_points()
    i = int(np.argmin(np.abs(p - 4.0)))  # bright: scene-linear 4
    j = 0  # the darkest sample, 2^-10
    rows[view] = {
        "greys": float(np.abs(lut[np.arange(n), np.arange(n), np.arange(n)]).max()),
        "red": float(lut[j, j, i]),
        "green": float(lut[j, i, j]),
    }
emit(rows)
"""


def test_colour_lookup_only_where_the_view_mixes_channels(bpy_run):
    """The colour lookup of the display luma (color_management.luma_correction) is there for AgX, whose
    bright saturated colours show far from the grey curve per channel, and is None for Standard and
    Filmic (per channel); greys need no correction.
    """
    r = bpy_run("import numpy as np\n" + LUMA_LOOKUP).result
    assert r["Standard"] is None and r["Filmic"] is None
    agx = r["AgX"]
    print(agx)
    assert agx["greys"] <= 0.002
    assert agx["red"] > 0.2  # AgX takes a bright red toward white
