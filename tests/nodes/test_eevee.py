"""The TAM Hatching shader node group in EEVEE, measured on real headless EEVEE renders (1 sample).

- tone: a hatched sphere and plane under a sun, a point light and a grey world, against EEVEE's unhatched
  render of the same scene (and, printed, against the TAM engine's render), after a Gaussian blur of sigma
  1.5 % of the width, where a surface is;
- stroke size: spacing on screen (the engine tests' FFT measure) over a 4x change of camera distance, and a
  control closer than the finest level, where strokes do grow and the measure must see it;
- coherence: raising darkness by 1/64 never lightens a pixel by more than 1/255;
- insert / remove / undo / save / reload / append keep node links and images bit-exact; bad input.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import pytest

from helpers.blender import run_bpy
from helpers.render_scene import (
    SCENE_PRELUDE,
    blur,
    darkness,
    enlarged,
    read_png,
    stroke_spacing,
    stroke_width,
    tam_file,
)
from helpers.samples import COLOR_PALETTE

pytestmark = pytest.mark.blender

EEVEE_PRELUDE = (
    SCENE_PRELUDE
    + r"""
from tam_hatching import jobs
from tam_hatching.nodes import eevee_group, eevee_materials, eevee_operators, tam_images


def setup_eevee(res=128, view="Standard"):
    setup_render(res=res, tone_from="SCENE")  # the engine's tone as EEVEE's light and shade
    scene.render.engine = eevee_group.EEVEE_ENGINE
    scene.eevee.taa_render_samples = 1
    scene.view_settings.view_transform = view
    scene.render.film_transparent = True


def node_material(name):
    m = bpy.data.materials.new(name)
    compat.use_node_tree(m)
    return m


def white_material(ob, name=None, color=(0.8, 0.8, 0.8, 1.0)):
    m = node_material(name or ob.name)
    bsdf = m.node_tree.nodes["Principled BSDF"]
    bsdf.inputs["Base Color"].default_value = color
    bsdf.inputs["Roughness"].default_value = 1.0
    ob.data.materials.append(m)
    return m


def hatch(objects):
    res = eevee_materials.hatch_objects(objects, scene)
    assert res.changed, res
    return res


def group_nodes(mat):
    return eevee_materials.hatching_nodes(mat)


def links_of(mat):
    return [list(x) for x in eevee_materials.material_links(mat)]
"""
)


def luma_darkness(path: str) -> np.ndarray:
    """1 - the display luma (Rec. 709) of a render: the tone a coloured surface shows."""
    return 1.0 - read_png(path)[..., :3].astype(np.float64) @ np.array([0.2126, 0.7152, 0.0722]) / 255.0


def tone_error(path: str, reference: str, mask: np.ndarray, of: Callable = darkness) -> float:
    """Mean |blurred darkness difference| over the mask; the blur is normalised by the blurred mask, so
    what lies off the surfaces (background, other engines' paper) does not leak in.  ``of``: the darkness
    of a render (default: of its channels' mean; luma_darkness for colours).
    """
    sigma = 0.015 * mask.shape[1]
    m = mask.astype(np.float64)
    norm = np.maximum(blur(m, sigma), 1e-6)
    a = blur(of(path) * m, sigma) / norm
    b = blur(of(reference) * m, sigma) / norm
    return float(np.abs(a - b)[mask].mean())


def stroke_correlation(path: str, reference: str, mask: np.ndarray, shift: int = 0) -> float:
    """Correlation over the mask of two renders' strokes: darkness less its blur of 2 px (the tone), the
    reference's moved `shift` px to the right (a control: the same strokes elsewhere).
    """
    a, b = darkness(path), np.roll(darkness(reference), shift, axis=1)
    a, b = a - blur(a, 2.0), b - blur(b, 2.0)
    a, b = a[mask] - a[mask].mean(), b[mask] - b[mask].mean()
    return float((a * b).sum() / np.sqrt((a * a).sum() * (b * b).sum()))


TONE = (
    EEVEE_PRELUDE
    + r"""
tam_path, out, res = sys.argv[1], sys.argv[2], int(sys.argv[3])
setup_eevee(res=res, view=sys.argv[4] if len(sys.argv) > 4 else "Standard")
world = bpy.data.worlds.new("grey")
world.color = (0.05, 0.05, 0.05)
scene.world = world
tam = load_tam(tam_path)
bpy.ops.mesh.primitive_uv_sphere_add(segments=32, ring_count=16, radius=1.0, location=(0, 0, 1))
bpy.ops.object.shade_smooth()
sphere = bpy.context.object
bpy.ops.mesh.primitive_plane_add(size=8)
plane = bpy.context.object
for ob in (sphere, plane):
    ob.tam_hatching.tam = tam
    ob.tam_hatching.stroke_scale = 4.0
    # The same tiling as the engine's: the node path takes its object offset but has no islands or patches.
    ob.tam_hatching.tile_variation = False
    white_material(ob)
sun = aim_sun(add_sun(energy=2.0), (0.4, 0.6, -0.7))
point = bpy.data.objects.new("point", bpy.data.lights.new("point", "POINT"))
point.data.energy = 150.0
point.location = (-3, -2, 3)
scene.collection.objects.link(point)
add_camera(location=(0, -7, 3.5), rotation=(math.radians(68), 0, 0))
paths = {"plain": render_png(f"{out}/plain.png")}
hatch([sphere, plane])
paths["hatched"] = render_png(f"{out}/hatched.png")
scene.render.engine = "TAM_HATCHING"
scene.tam_hatching.use_shadows = True  # as EEVEE: the sun and the point light cast shadows
paths["engine"] = render_png(f"{out}/engine.png")
emit(paths)
"""
)


@pytest.mark.slow
@pytest.mark.parametrize("palette", ["", COLOR_PALETTE], ids=["grey", "colour"])
def test_eevee_tone_matches_unhatched(palette, tmp_path, tmp_path_factory, blender_user_dirs):
    """256 px and a stipple TAM (grey, and colour: coloured ink on the paper): strokes keep their size on
    screen (2-3 px wide), so at 128 px a blur of 1.9 px leaves their texture in the measure; at 256 px the
    blur (3.8 px) averages dots, while the long strokes of the hatch style still leave about 0.046 (0.034
    at 384 px).
    """
    tam = tam_file(tmp_path_factory, style="stipple", palette=palette)
    run = run_bpy(TONE, args=[str(tam), str(tmp_path), "256"], user_dirs=blender_user_dirs)
    paths = run.result
    mask = read_png(paths["plain"])[..., 3] == 255
    assert mask.mean() > 0.3
    plain = tone_error(paths["hatched"], paths["plain"], mask)
    engine = tone_error(paths["hatched"], paths["engine"], mask)
    d_h, d_p, d_e = (float(darkness(paths[k])[mask].mean()) for k in ("hatched", "plain", "engine"))
    print(f"mean darkness: hatched EEVEE {d_h:.3f}, plain EEVEE {d_p:.3f}, TAM engine {d_e:.3f}")
    print(f"tone error after blur: vs plain EEVEE {plain:.4f}, vs TAM engine {engine:.4f}")
    assert plain <= 0.04
    # The same strokes in the same places as the engine's (same TAM, UVs and level of detail): the same
    # tone, and strokes that correlate, where the engine's moved by 3 px do not.
    strokes = stroke_correlation(paths["hatched"], paths["engine"], mask)
    moved = stroke_correlation(paths["hatched"], paths["engine"], mask, shift=3)
    print(f"stroke correlation with the engine's: {strokes:.3f}, moved 3 px {moved:.3f}")
    assert engine <= 0.03
    assert strokes >= 0.5 and moved <= 0.2
    # The hatching really is strokes, not a grey copy of the shading.
    assert np.abs(darkness(paths["hatched"]) - darkness(paths["plain"]))[mask].mean() > 0.1


@pytest.mark.slow
def test_eevee_tone_matches_unhatched_agx(tmp_path, tmp_path_factory, blender_user_dirs):
    """The same under AgX (the factory view transform): the group's tone and output go through the
    measured view curve, so paper stays white and the light and shade stay EEVEE's.
    """
    tam = tam_file(tmp_path_factory, style="stipple")
    run = run_bpy(TONE, args=[str(tam), str(tmp_path), "256", "AgX"], user_dirs=blender_user_dirs)
    paths = run.result
    mask = read_png(paths["plain"])[..., 3] == 255
    plain = tone_error(paths["hatched"], paths["plain"], mask)
    print(f"AgX: tone error after blur vs plain EEVEE {plain:.4f}")
    assert plain <= 0.045  # 0.034 measured
    # Paper is white under AgX too (AgX shows scene-linear 1.0 as grey).
    assert read_png(paths["hatched"])[..., :3][mask].max() == 255


SATURATED = (
    EEVEE_PRELUDE
    + r"""
from tam_hatching.nodes import view_curve
tam_path, out, res = sys.argv[1], sys.argv[2], int(sys.argv[3])
setup_eevee(res=res, view="AgX")
world = bpy.data.worlds.new("grey")
world.color = (0.1, 0.1, 0.1)
scene.world = world
tam = load_tam(tam_path)
bpy.ops.mesh.primitive_uv_sphere_add(segments=32, ring_count=16, radius=1.0, location=(0, 0, 1))
bpy.ops.object.shade_smooth()
sphere = bpy.context.object
bpy.ops.mesh.primitive_plane_add(size=8)
floor = bpy.context.object
for ob, colour in ((sphere, (0.8, 0.02, 0.02, 1.0)), (floor, (0.05, 0.7, 0.05, 1.0))):
    ob.tam_hatching.tam = tam
    ob.tam_hatching.stroke_scale = 4.0
    ob.tam_hatching.tile_variation = False
    white_material(ob, color=colour)
aim_sun(add_sun(energy=5.0), (0.3, 0.5, -0.8))
add_camera(location=(0, -7, 3.5), rotation=(math.radians(68), 0, 0))
paths = {"plain": render_png(f"{out}/plain.png")}
floor.hide_render = True
paths["sphere"] = render_png(f"{out}/sphere.png")
floor.hide_render = False
hatch([sphere, floor])
paths["hatched"] = render_png(f"{out}/hatched.png")
paths["lookup nodes"] = sum(
    n.name.startswith(eevee_group.LUT_NODE) for g in bpy.data.node_groups for n in g.nodes
)
# The control: the group built without the colour lookup (the grey curve per channel alone).
view_curve.color_management.luma_correction = lambda scene: None
for g in bpy.data.node_groups:
    if eevee_group.VIEW_KEY in g:
        g[eevee_group.VIEW_KEY] = "measured again"
hatch([sphere, floor])
paths["without lookup"] = render_png(f"{out}/without.png")
emit(paths)
"""
)


@pytest.mark.slow
def test_eevee_saturated_colours_under_agx_read_the_colour_lookup(
    tmp_path, tmp_path_factory, blender_user_dirs
):
    """A red sphere on a green floor under AgX, which mixes the channels: the group adds the engine's
    colour lookup of the display luma to the grey curve per channel, so each object's tone is EEVEE's.
    """
    tam = tam_file(tmp_path_factory, style="stipple")
    run = run_bpy(SATURATED, args=[str(tam), str(tmp_path), "256"], user_dirs=blender_user_dirs)
    paths = run.result
    assert paths["lookup nodes"] == 2
    surface = read_png(paths["plain"])[..., 3] == 255
    sphere = read_png(paths["sphere"])[..., 3] == 255
    errors = {}
    for name in ("hatched", "without lookup"):
        errors[name] = [
            tone_error(paths[name], paths["plain"], m, of=luma_darkness) for m in (sphere, surface & ~sphere)
        ]
    print({k: [round(e, 4) for e in v] for k, v in errors.items()})
    # Measured: sphere 0.034, floor 0.030; the grey curve alone (the control) 0.078, 0.049.
    assert max(errors["hatched"]) <= 0.045
    assert max(errors["without lookup"]) > 0.06
    assert all(a < b for a, b in zip(errors["hatched"], errors["without lookup"], strict=True))


OBJECT_OFFSET = (
    EEVEE_PRELUDE
    + r"""
tam_path, out = sys.argv[1], sys.argv[2]
setup_eevee(res=256)
scene.render.resolution_y = 128
tam = load_tam(tam_path)
# Two planes with the same UVs and one material, side by side: 128 px each, tiles of 64 px.
planes = [add_plane(size=2.0, location=(x, 0, 0), tam=tam, scale=2.0) for x in (-1.0, 1.0)]
m = white_material(planes[0])
planes[1].data.materials.append(m)
add_camera(location=(0, 0, 4), ortho=4.0)
add_sun(energy=1.41)  # display 0.7 under Standard: darkness 0.3
hatch(planes)
expected = [list(pipeline.tile_vary(p.name, True, 0)[1:3]) + [0.0] for p in planes]
res = {"on": render_png(f"{out}/on.png"), "stored_on": [list(p[eevee_group.TILE_PROP]) for p in planes]}
res["expected"] = expected
for p in planes:
    p.tam_hatching.tile_variation = False  # the depsgraph handler stores the offset again: zero
res["off"] = render_png(f"{out}/off.png")
res["stored_off"] = [list(p[eevee_group.TILE_PROP]) for p in planes]
emit(res)
"""
)


@pytest.mark.slow
def test_eevee_object_tile_offset(tmp_path, tmp_path_factory, blender_user_dirs):
    """The node path starts each object's tiling at the engine's per-object offset: two objects with the
    same UVs and material show different parts of the tile, and the same with Break Repetition off.
    """
    tam = tam_file(tmp_path_factory)
    run = run_bpy(OBJECT_OFFSET, args=[str(tam), str(tmp_path)], user_dirs=blender_user_dirs)
    r = run.result
    assert np.allclose(r["stored_on"], r["expected"]) and not np.allclose(r["expected"][0], r["expected"][1])
    assert np.allclose(r["stored_off"], 0.0)

    def halves(path: str) -> float:
        d = darkness(path)
        a, b = d[4:-4, 4:124] - d[4:-4, 4:124].mean(), d[4:-4, 132:252] - d[4:-4, 132:252].mean()
        return float((a * b).sum() / np.sqrt((a * a).sum() * (b * b).sum()))

    on, off = halves(r["on"]), halves(r["off"])
    print(f"correlation of the two planes: {on:.3f} with object offsets, {off:.3f} without")
    assert off > 0.9  # the control: the same strokes on both
    assert abs(on) < 0.3


SPACING = (
    EEVEE_PRELUDE
    + r"""
tam_path, out = sys.argv[1], sys.argv[2]
setup_eevee(res=256)
tam = load_tam(tam_path)
# Two tiles of the 128-texel finest level across the view at distance 1: one texel per pixel.
plane = add_plane(size=40.0, tam=tam, scale=40.0 / (0.5 * 36.0 / 50.0))
m = white_material(plane, color=(1.0, 1.0, 1.0, 1.0))
m.node_tree.nodes["Principled BSDF"].inputs["Specular IOR Level"].default_value = 0.0
cam = add_camera()
add_sun(energy=1.41)  # display 0.7 under Standard: darkness 0.3
hatch([plane])
res = []
for dist in (0.25, 1.0, 4.0):
    cam.location = (0.0, 0.0, dist)
    res.append(render_png(f"{out}/distance_{dist}.png"))
emit(res)
"""
)


@pytest.mark.slow
def test_eevee_constant_stroke_size(tmp_path, tmp_path_factory, blender_user_dirs):
    tam = tam_file(tmp_path_factory)
    run = run_bpy(SPACING, args=[str(tam), str(tmp_path)], user_dirs=blender_user_dirs)
    images = [darkness(p) for p in run.result]
    closest, near, far = (stroke_spacing(d) for d in images)
    print(f"stroke spacing: {closest:.2f} px at distance 0.25, {near:.2f} px at 1, {far:.2f} px at 4")
    w_closest, w_near, w_far = (stroke_width(d) for d in images)
    w_enlarged = stroke_width(enlarged(images[1]))
    print(
        f"stroke width: {w_closest:.2f} px at distance 0.25, {w_near:.2f} px at 1, {w_far:.2f} px at 4; "
        f"the distance-1 image enlarged 2x {w_enlarged:.2f} px"
    )
    # From 1 to 4 the camera-driven level of detail moves two levels coarser: strokes keep their size
    # (widths 1.21 and 1.24 px, spacing 3.9 and 4.2 px). Closer than 1 there is no finer level: the group
    # reads the finest at a finer octave, and strokes keep their size there too (before the octaves they
    # grew 4x on screen: the width read 4.1x, the spacing a bit over 2x).
    assert max(w_closest, w_near, w_far) / min(w_closest, w_near, w_far) < 1.4
    assert max(closest, near, far) / min(closest, near, far) < 1.5
    # Control for the width measure: a level of detail one level off draws the strokes 2x as wide, which it
    # reads as 2.0x, past its bound (the spacing measure reads it as about 1.5x).
    assert w_enlarged / w_near > 1.4 * 1.2


COHERENCE = (
    EEVEE_PRELUDE
    + r"""
tam_path, out = sys.argv[1], sys.argv[2]
setup_eevee(res=128)
tam = load_tam(tam_path)
bpy.ops.mesh.primitive_uv_sphere_add(segments=32, ring_count=16, radius=1.0)
bpy.ops.object.shade_smooth()
ob = bpy.context.object
ob.tam_hatching.tam = tam
ob.tam_hatching.stroke_scale = 3.0
m = white_material(ob)
add_camera(location=(0, -4.2, 0), rotation=(math.pi / 2, 0, 0))
aim_sun(add_sun(energy=3.0), (0.6, 1.0, -0.7))
hatch([ob])
node = group_nodes(m)[0]
pairs = []
for i, base in enumerate((0.0, 0.15, 0.3, 0.45, 0.6)):
    names = []
    for j, off in enumerate((base, base + 1.0 / 64.0)):
        node.inputs["Tone Offset"].default_value = off
        names.append(render_png(f"{out}/{i}_{j}.png"))
    pairs.append(names)
emit(pairs)
"""
)


@pytest.mark.slow
def test_eevee_coherence(tmp_path, tmp_path_factory, blender_user_dirs):
    tam = tam_file(tmp_path_factory)
    run = run_bpy(COHERENCE, args=[str(tam), str(tmp_path)], user_dirs=blender_user_dirs)
    worst = 0.0
    for before, after in run.result:
        d0, d1 = darkness(before), darkness(after)
        assert d1.mean() > d0.mean()  # the offset took effect
        worst = max(worst, float((d0 - d1).max()))
    print("largest lightening of a pixel:", worst * 255, "/ 255")
    assert worst <= 1.0 / 255.0 + 1e-9


ROUNDTRIP = (
    EEVEE_PRELUDE
    + r"""
import hashlib
tam_path, out = sys.argv[1], sys.argv[2]
setup_eevee(res=64)
tam = load_tam(tam_path)
bpy.ops.mesh.primitive_uv_sphere_add(segments=16, ring_count=8)
sphere = bpy.context.object
m = white_material(sphere, "Sphere Material")
# Something more than the default tree: a texture into the base colour.
noise = m.node_tree.nodes.new("ShaderNodeTexNoise")
m.node_tree.links.new(noise.outputs["Color"], m.node_tree.nodes["Principled BSDF"].inputs["Base Color"])
bpy.ops.mesh.primitive_plane_add(size=4)
plane = bpy.context.object  # no material
for ob in (sphere, plane):
    ob.tam_hatching.tam = tam
    ob.select_set(True)
bpy.context.view_layer.objects.active = sphere


def state():
    images = {}
    for img in bpy.data.images:
        if img.get(tam_images.HASH_KEY):
            packed = hashlib.sha256(bytes(img.packed_file.data)).hexdigest() if img.packed_file else None
            images[img.name] = [hashlib.sha256(tam_images.image_pixels(img).tobytes()).hexdigest(), packed]
    mats = {mat.name: links_of(mat) for mat in bpy.data.materials}
    groups = {g.name: [list(x) for x in eevee_materials._links(g)] for g in bpy.data.node_groups
              if eevee_group.is_hatching_group(g)}
    return {"materials": mats, "images": images, "groups": groups,
            "plane_slots": len(plane.material_slots)}


res = {"before": state()}
bpy.ops.ed.undo_push(message="before hatching")
assert bpy.ops.tam.hatch_materials() == {"FINISHED"}
bpy.ops.ed.undo_push(message="Hatch Materials (EEVEE)")
res["hatched"] = state()
assert bpy.ops.tam.remove_hatching() == {"FINISHED"}
bpy.ops.ed.undo_push(message="Remove Hatching")
res["removed"] = state()
bpy.ops.ed.undo()  # back to hatched
sphere, plane = bpy.data.objects["Sphere"], bpy.data.objects["Plane"]
res["undo_remove"] = state()
bpy.ops.ed.undo()  # back to before
sphere, plane = bpy.data.objects["Sphere"], bpy.data.objects["Plane"]
res["undo_hatch"] = state()
for ob in (sphere, plane):
    ob.select_set(True)
assert bpy.ops.tam.hatch_materials() == {"FINISHED"}
res["hatched_again"] = state()
bpy.ops.wm.save_as_mainfile(filepath=f"{out}/hatched.blend")
res["reports"] = jobs.REPORTS
emit(res)
"""
)

RELOAD = (
    EEVEE_PRELUDE
    + r"""
import hashlib
path = sys.argv[1]
bpy.ops.wm.open_mainfile(filepath=path)
plane = bpy.data.objects["Plane"]
"""
    + ROUNDTRIP[ROUNDTRIP.index("def state():") : ROUNDTRIP.index('res = {"before"')]
    + r"""
res = {"reloaded": state()}
# Append the hatched materials into another file.
bpy.ops.wm.read_homefile(use_empty=True)
with bpy.data.libraries.load(path, link=False) as (src, dst):
    dst.materials = [n for n in src.materials]
    dst.objects = ["Plane"]
plane = dst.objects[0]
bpy.context.scene.collection.objects.link(plane)
res["appended"] = state()
emit(res)
"""
)


@pytest.mark.slow
@pytest.mark.smoke
def test_eevee_insert_remove_undo_save_append(tmp_path, tmp_path_factory, blender_user_dirs):
    tam = tam_file(tmp_path_factory)
    run = run_bpy(ROUNDTRIP, args=[str(tam), str(tmp_path)], user_dirs=blender_user_dirs)
    r = run.result
    print("reports:", r["reports"])
    before, hatched = r["before"], r["hatched"]
    assert before["plane_slots"] == 0 and hatched["plane_slots"] == 1
    assert "Sphere Material" in hatched["materials"] and len(hatched["materials"]) == 2
    assert hatched["materials"]["Sphere Material"] != before["materials"]["Sphere Material"]
    assert len(hatched["images"]) == 3 and all(p is not None for _, p in hatched["images"].values())
    # Remove restores the links exactly (and takes away the material it made); undo steps back exactly.
    assert r["removed"]["materials"] == before["materials"]
    assert r["removed"]["plane_slots"] == 0
    assert r["undo_remove"] == hatched
    assert r["undo_hatch"]["materials"] == before["materials"]
    assert r["hatched_again"]["materials"] == hatched["materials"]
    assert r["hatched_again"]["images"] == hatched["images"]

    run2 = run_bpy(RELOAD, args=[str(tmp_path / "hatched.blend")], user_dirs=blender_user_dirs)
    again = run2.result
    assert again["reloaded"]["materials"] == hatched["materials"]
    assert again["reloaded"]["images"] == hatched["images"]
    assert again["reloaded"]["groups"] == hatched["groups"]
    assert again["appended"]["materials"] == hatched["materials"]
    assert again["appended"]["images"] == hatched["images"]
    assert again["appended"]["groups"] == hatched["groups"]


BAD_INPUT = (
    EEVEE_PRELUDE
    + r"""
import hashlib

tam_path, out = sys.argv[1], sys.argv[2]
setup_eevee(res=64)
tam = load_tam(tam_path)
cam = add_camera(location=(0, -5, 0), rotation=(math.pi / 2, 0, 0))
aim_sun(add_sun(energy=2.0), (0.3, 1.0, -0.4))
res = {}

# A library file with a material, linked into this one.
lib_mat = bpy.data.materials.new("Library Material")
lib_mat.use_fake_user = True
bpy.data.libraries.write(f"{out}/lib.blend", {lib_mat})
bpy.data.materials.remove(lib_mat)
with bpy.data.libraries.load(f"{out}/lib.blend", link=True) as (src, dst):
    dst.materials = ["Library Material"]
linked = dst.materials[0]


def mesh(name, mat):
    bpy.ops.mesh.primitive_cube_add(size=0.5)
    ob = bpy.context.object
    ob.name = name
    ob.tam_hatching.tam = tam
    ob.data.materials.append(mat)
    return ob


no_output = node_material("No Output")
no_output.node_tree.nodes.remove(no_output.node_tree.nodes["Material Output"])
no_surface = node_material("No Surface")
no_surface.node_tree.links.remove(no_surface.node_tree.nodes["Material Output"].inputs["Surface"].links[0])
several = node_material("Several Outputs")
extra = several.node_tree.nodes.new("ShaderNodeOutputMaterial")
extra.name = "Second Output"
emission = several.node_tree.nodes.new("ShaderNodeEmission")
several.node_tree.links.new(emission.outputs[0], extra.inputs["Surface"])
several.node_tree.nodes["Material Output"].is_active_output = True
objects = [mesh("A", no_output), mesh("B", no_surface), mesh("C", linked), mesh("D", several)]
# E shares D's material but has another TAM: a warning, and D's group stays (no switching back and forth).
other = load_tam(sys.argv[3], "other")
shared = mesh("E", several)
shared.tam_hatching.tam = other
links_before = {m.name: links_of(m) for m in (no_output, no_surface, linked, several)}
for ob in objects + [shared]:
    ob.select_set(True)
res["result"] = sorted(bpy.ops.tam.hatch_materials())
bpy.context.view_layer.update()
res["shared_group"] = group_nodes(several)[0].node_tree.get(eevee_group.SOURCE_KEY) == tam
shared.hide_render = True
res["reports"] = list(jobs.REPORTS)
res["unchanged"] = {m.name: links_of(m) == links_before[m.name] for m in (no_output, no_surface, linked)}
res["several_hatched"] = [n.name for n in group_nodes(several)]
res["several_target"] = [lk.to_node.name for n in group_nodes(several) for lk in n.outputs["Shader"].links]
res["second_output_untouched"] = extra.inputs["Surface"].links[0].from_node == emission

# Nothing hatchable at all: an error, nothing changed.
shared.select_set(False)
for ob in objects:
    ob.select_set(ob.name in ("A", "B"))
jobs.REPORTS.clear()
try:
    bpy.ops.tam.hatch_materials()
    res["none_hatchable"] = "finished"
except RuntimeError as exc:
    res["none_hatchable"] = str(exc)

# The drivers follow the camera: a new lens and resolution give a new footprint.
group = group_nodes(several)[0].node_tree
cam.data.lens = 85.0
scene.render.resolution_x = 96
bpy.context.view_layer.update()
res["footprint"] = [group.nodes["Footprint"].outputs[0].default_value, eevee_group.footprint(scene)[0]]
cam.data.type = "ORTHO"
cam.data.ortho_scale = 3.0
bpy.context.view_layer.update()
res["ortho"] = [group.nodes["Footprint"].outputs[0].default_value, 3.0 / 96,
                group.nodes["Orthographic"].outputs[0].default_value]
cam.data.type = "PERSP"
# Relative stroke size: an image 960 pixels tall draws strokes twice as wide (the footprint doubles).
res["stroke_size"] = {}
for mode in ("RELATIVE", "ABSOLUTE"):
    scene.tam_hatching.stroke_size = mode
    scene.render.resolution_x, scene.render.resolution_y = 1280, 960
    bpy.context.view_layer.update()
    foot = group.nodes["Footprint"].outputs[0].default_value
    res["stroke_size"][mode] = [foot, eevee_group.footprint(scene)[0]]
scene.tam_hatching.stroke_size = "RELATIVE"
scene.render.resolution_x, scene.render.resolution_y = 96, 128
bpy.context.view_layer.update()


def image_digest():
    return sorted(hashlib.sha256(tam_images.image_pixels(img).tobytes()).hexdigest()
                  for img in bpy.data.images if img.get(tam_images.HASH_KEY))


# Editing a hatched mesh measures its UV density again.
dense = objects[3]
density_before = dense[eevee_group.DENSITY_PROP]
uv = dense.data.uv_layers.active.data
for loop in uv:
    loop.uv = (loop.uv[0] * 0.5, loop.uv[1] * 0.5)
dense.data.update()
bpy.context.view_layer.update()
res["density"] = [density_before, dense[eevee_group.DENSITY_PROP]]

# Updating the object's TAM updates its images (same images, new pixels).
carrier = objects[3].tam_hatching.tam
names_before, digest_before = sorted(i.name for i in bpy.data.images), image_digest()
tam_assets.write_tam(carrier, tamfile.load(sys.argv[3]))
bpy.context.view_layer.update()
res["images_same_names"] = sorted(i.name for i in bpy.data.images) == names_before
res["images_changed"] = image_digest() != digest_before

# The TAM deleted while in use: the group keeps its images and still draws.
digest_kept = image_digest()
bpy.data.node_groups.remove(carrier)
bpy.context.view_layer.update()
res["status"] = eevee_operators.group_status(group)
res["images_kept"] = image_digest() == digest_kept
objects[3].location = (0, 0, 0)
for ob in objects[:3]:
    ob.hide_render = True
res["render"] = render_png(f"{out}/deleted_tam.png")
emit(res)
"""
)


@pytest.mark.slow
def test_eevee_bad_input(tmp_path, tmp_path_factory, blender_user_dirs):
    tam = tam_file(tmp_path_factory)
    other = tam_file(tmp_path_factory, seed=2)
    run = run_bpy(BAD_INPUT, args=[str(tam), str(tmp_path), str(other)], user_dirs=blender_user_dirs)
    r = run.result
    text = "\n".join(m for _, m in r["reports"])
    print(text)
    assert r["result"] == ["FINISHED"]
    assert "'No Output' has no Material Output" in text
    assert "'No Surface': nothing is connected to the Surface" in text
    assert "'Library Material' is linked from" in text
    assert "of several" in text
    assert "'Several Outputs' is shared with 'D', which has another TAM" in text and r["shared_group"]
    assert all(r["unchanged"].values()), r["unchanged"]
    assert (
        r["several_hatched"] and r["several_target"] == ["Material Output"] and r["second_output_untouched"]
    )
    assert "no material could be hatched" in r["none_hatchable"]
    lens_value, expected = r["footprint"]
    assert lens_value == pytest.approx(expected, rel=1e-5) and expected == pytest.approx(
        36 / 85 / 96, rel=1e-6
    )
    assert r["ortho"][0] == pytest.approx(r["ortho"][1], rel=1e-5) and r["ortho"][2] == 1.0
    relative, absolute = r["stroke_size"]["RELATIVE"], r["stroke_size"]["ABSOLUTE"]
    assert relative[0] == pytest.approx(relative[1], rel=1e-5) and absolute[0] == pytest.approx(
        absolute[1], rel=1e-5
    )
    assert absolute[0] == pytest.approx(36 / 85 / 1280, rel=1e-5) and relative[0] == pytest.approx(
        2 * absolute[0]
    )
    assert r["density"][1] == pytest.approx(r["density"][0] * 0.5, rel=1e-6)
    assert r["images_same_names"] and r["images_changed"]
    assert "was deleted" in r["status"] and r["images_kept"]
    covered = read_png(r["render"])[..., 3] == 255
    d = darkness(r["render"])[covered]
    print(f"TAM deleted: {covered.sum()} px of the cube, mean darkness {d.mean():.3f}")
    assert covered.sum() > 100
    # Still hatched: paper and ink, neither blank nor a flat fill.
    assert 0.1 < d.mean() < 0.9 and (d < 0.05).mean() > 0.05 and (d > 0.5).mean() > 0.05


NO_CAMERA = (
    EEVEE_PRELUDE
    + r"""
tam_path = sys.argv[1]
setup_eevee(res=64)
tam = load_tam(tam_path)
bpy.ops.mesh.primitive_cube_add(size=0.5)
ob = bpy.context.object
ob.tam_hatching.tam = tam
white_material(ob)
hatch([ob])
group = group_nodes(ob.data.materials[0])[0].node_tree
res = {}
for frame in (1, 2, 3):
    scene.frame_set(frame)
res["no_camera"] = group.nodes["Footprint"].outputs[0].default_value
# A camera added later is followed by the same drivers.
cam = add_camera(location=(0, -5, 0), rotation=(math.pi / 2, 0, 0), lens=40.0)
bpy.context.view_layer.update()
scene.frame_set(4)
res["camera"] = [group.nodes["Footprint"].outputs[0].default_value, eevee_group.footprint(scene)[0]]
emit(res)
"""
)


@pytest.mark.slow
def test_eevee_drivers_without_a_camera(tmp_path_factory, blender_user_dirs):
    """A scene without a camera hatches without an error from the drivers on every frame."""
    run = run_bpy(NO_CAMERA, args=[str(tam_file(tmp_path_factory))], user_dirs=blender_user_dirs)
    r = run.result
    assert "Error in Driver" not in run.stderr + run.stdout
    assert r["no_camera"] == 0.0
    value, expected = r["camera"]
    assert expected > 0 and value == pytest.approx(expected, rel=1e-5)


SETTINGS = (
    EEVEE_PRELUDE
    + r"""
tam_path, out = sys.argv[1], sys.argv[2]
setup_eevee(res=128)
tam = load_tam(tam_path)
plane = add_plane(size=2.0, tam=tam, scale=2.0)
plane.tam_hatching.tile_variation = False  # the same tiling as the engine's (no islands or patches there)
white_material(plane, color=(1.0, 1.0, 1.0, 1.0))
add_camera(location=(0, 0, 4), ortho=2.0)
add_sun(energy=1.41)  # display 0.7 under Standard: darkness 0.3
s = plane.tam_hatching
SET = {"stroke_rotation": 1.1, "tone_gamma": 0.6, "tone_contrast": 1.4, "tone_offset": 0.1, "lod_bias": -1.0}
for name, value in SET.items():
    setattr(s, name, value)
hatch([plane])
node = group_nodes(plane.active_material)[0]
res = {"inputs": {k: node.inputs[k].default_value for k in ("Rotation", "Tone Gamma", "Tone Contrast",
                                                              "Tone Offset", "Level Bias")}}
res["set"] = render_png(f"{out}/set.png")
scene.render.engine = "TAM_HATCHING"
res["engine"] = render_png(f"{out}/engine.png")
scene.render.engine = eevee_group.EEVEE_ENGINE
for name in SET:
    s.property_unset(name)
hatch([plane])  # brings the group node up to the object's settings again
res["defaults"] = render_png(f"{out}/defaults.png")
emit(res)
"""
)


@pytest.mark.slow
def test_eevee_group_takes_rotation_tone_curve_and_level_bias_from_the_object(
    tmp_path, tmp_path_factory, blender_user_dirs
):
    run = run_bpy(
        SETTINGS, args=[str(tam_file(tmp_path_factory)), str(tmp_path)], user_dirs=blender_user_dirs
    )
    r = run.result
    assert r["inputs"] == pytest.approx(
        {"Rotation": 1.1, "Tone Gamma": 0.6, "Tone Contrast": 1.4, "Tone Offset": 0.1, "Level Bias": -1.0}
    )
    mask = np.ones(darkness(r["set"]).shape, bool)
    same = stroke_correlation(r["set"], r["engine"], mask)
    other = stroke_correlation(r["defaults"], r["engine"], mask)
    tones = {k: float(darkness(r[k]).mean()) for k in ("set", "engine", "defaults")}
    print(
        f"stroke correlation with the engine's: {same:.3f} with the settings, {other:.3f} without; "
        f"mean darkness {tones}"
    )
    # With the object's settings the group draws the engine's strokes (rotated, at the biased level);
    # with the defaults, other strokes.
    assert same >= 0.5 and other <= 0.2
    # Its tone goes through the object's tone curve (lib_tone.glsl tone_curve): darkness 0.3 to 0.170.
    d = 1.0 - (1.0 - 0.3) ** 0.6
    curved = float(np.clip((d - 0.5) * 1.4 + 0.5 + 0.1, 0.0, 1.0))
    assert tones["set"] == pytest.approx(curved, abs=0.03)
    assert tones["defaults"] == pytest.approx(0.3, abs=0.03)
