"""What EEVEE does not draw as a surface, and shadows of point and spot lights: each case rendered by EEVEE
(1 sample) and by the engine in the same Blender, compared by masks.

- a fog box (Volume output only) around the scene: the engine draws the same image as without it, and
  its tone against EEVEE's is no worse than without the box;
- holdout (a hole in the film, alpha 0, as EEVEE), Transparent BSDF, hidden from camera rays (still
  casting its shadow): what changes against the scene without the object is where EEVEE changes;
- backface culling of an open box, a checker alpha image cutting a plane (Closest and Linear), and a
  mesh with a transparent second material slot: coverage masks (film alpha) against EEVEE's;
- shadows of a point and a spot light on the floor: the region darkened by switching the light's shadow
  on, against EEVEE's.
"""

from __future__ import annotations

import numpy as np
import pytest

from helpers.blender import run_bpy
from helpers.render_scene import SCENE_PRELUDE, read_png

pytestmark = pytest.mark.blender

COMMON = (
    SCENE_PRELUDE
    + r'''
out = sys.argv[1]
EEVEE = next(e for e in ("BLENDER_EEVEE_NEXT", "BLENDER_EEVEE")
             if e in {i.identifier for i in bpy.types.RenderSettings.bl_rna.properties["engine"].enum_items})
setup_render(res=96, tones=31, levels=3, tone_from="SCENE")
scene.eevee.taa_render_samples = 1
scene.render.film_transparent = True  # EEVEE's alpha says where a surface is
world = bpy.data.worlds.new("grey")  # a Background of 0.05, as in a new file
scene.world = world


def both(name):
    """(EEVEE png, engine png) of the scene as it is."""
    paths = []
    for engine_id in (EEVEE, "TAM_HATCHING"):
        scene.render.engine = engine_id
        paths.append(render_png(f"{out}/{name}_{engine_id}.png"))
    return paths


def material(name, shader=None):
    m = bpy.data.materials.new(name)
    compat.use_node_tree(m)
    nt = m.node_tree
    if shader is not None:
        nt.nodes.remove(nt.nodes["Principled BSDF"])
        node = nt.nodes.new(shader)
        nt.links.new(node.outputs[0], nt.nodes["Material Output"].inputs["Surface"])
    return m


def add_cube(size, location, mat=None):
    bpy.ops.mesh.primitive_cube_add(size=size, location=location)
    ob = bpy.context.object
    if mat is not None:
        ob.data.materials.append(mat)
    return ob
'''
)

SURFACES = (
    COMMON
    + r"""
import bmesh
res = {}
cam = add_camera(location=(0, -6, 4), rotation=(math.radians(60), 0, 0))
sun = add_sun(energy=3.0)
sun.rotation_euler = (math.radians(30), 0, math.radians(20))
scene.tam_hatching.use_shadows = True
floor = add_plane(size=8)
bpy.ops.mesh.primitive_uv_sphere_add(radius=0.8, location=(0, 0, 0.8))
sphere = bpy.context.object
res["plain"] = both("plain")

fog_mat = bpy.data.materials.new("fog")
compat.use_node_tree(fog_mat)
nt = fog_mat.node_tree
nt.nodes.remove(nt.nodes["Principled BSDF"])
vol = nt.nodes.new("ShaderNodeVolumePrincipled")
vol.inputs["Density"].default_value = 0.02
nt.links.new(vol.outputs[0], nt.nodes["Material Output"].inputs["Volume"])
fog = add_cube(8, (0, 0, 1), fog_mat)
res["fog"] = both("fog")
bpy.data.objects.remove(fog)

for case in ("holdout", "transparent", "hidden"):
    shader = {"holdout": "ShaderNodeHoldout", "transparent": "ShaderNodeBsdfTransparent"}.get(case)
    cube = add_cube(1.2, (0.9, -1.5, 0.65), material(case, shader))
    cube.visible_camera = case != "hidden"
    res[case] = both(case)
    bpy.data.objects.remove(cube)

# Coverage cases: nothing behind.
for ob in (floor, sphere):
    ob.hide_render = True
cam.location, cam.rotation_euler = (0, -6, 2.2), (math.radians(80), 0, 0)
box = add_cube(2.5, (0, 0, 1.25), material("culled"))
bm = bmesh.new()
bm.from_mesh(box.data)
# Open to the camera.
bmesh.ops.delete(bm, geom=[f for f in bm.faces if f.normal.y < -0.9], context="FACES_ONLY")
bm.to_mesh(box.data)
bm.free()
bpy.ops.mesh.primitive_uv_sphere_add(radius=0.6, location=(0, 0, 0.7))
inner = bpy.context.object
res["box_open"] = both("box_open")
box.data.materials[0].use_backface_culling = True
res["box_culled"] = both("box_culled")
for ob in (box, inner):
    bpy.data.objects.remove(ob)

img = bpy.data.images.new("checker", 8, 8, alpha=True)
px = np.zeros((8, 8, 4), np.float32)
px[..., :3] = 0.8
yy, xx = np.mgrid[0:8, 0:8]
px[..., 3] = ((xx // 2 + yy // 2) % 2).astype(np.float32)
img.pixels.foreach_set(px.ravel())
bpy.ops.mesh.primitive_plane_add(size=3.0, location=(0, 0, 1.2), rotation=(math.radians(80), 0, 0))
leaf = bpy.context.object
m = material("leaf")
tex = m.node_tree.nodes.new("ShaderNodeTexImage")
tex.image = img
m.node_tree.links.new(tex.outputs["Alpha"], m.node_tree.nodes["Principled BSDF"].inputs["Alpha"])
leaf.data.materials.append(m)
for interp in ("Closest", "Linear"):
    tex.interpolation = interp
    res["alpha_" + interp] = both("alpha_" + interp)
bpy.data.objects.remove(leaf)

# Two slots: the second (the right half) is a Transparent BSDF.
bpy.ops.mesh.primitive_grid_add(x_subdivisions=4, y_subdivisions=2, size=3.0, location=(0, 0, 1.2),
                                rotation=(math.radians(80), 0, 0))
two = bpy.context.object
two.data.materials.append(material("opaque"))
two.data.materials.append(material("clear", "ShaderNodeBsdfTransparent"))
for poly in two.data.polygons:
    poly.material_index = 1 if poly.center.x > 0 else 0
res["two_slots"] = both("two_slots")
emit(res)
"""
)


def _gray(path: str) -> np.ndarray:
    img = read_png(path).astype(np.float64) / 255.0
    return img[..., :3] @ np.array([0.2126, 0.7152, 0.0722])


def _alpha(path: str) -> np.ndarray:
    return read_png(path)[..., 3] > 127


def _blur(a: np.ndarray, sigma: float) -> np.ndarray:
    """Separable Gaussian blur, edges extended."""
    r = max(int(3 * sigma + 0.5), 1)
    k = np.exp(-0.5 * (np.arange(-r, r + 1) / sigma) ** 2)
    k /= k.sum()
    a = np.pad(a, r, mode="edge")
    a = np.apply_along_axis(np.convolve, 0, a, k, mode="valid")
    return np.apply_along_axis(np.convolve, 1, a, k, mode="valid")


def _iou(a: np.ndarray, b: np.ndarray) -> float:
    union = np.count_nonzero(a | b)
    return np.count_nonzero(a & b) / union if union else 1.0


def _tone_error(eevee: str, engine: str) -> float:
    """Mean blurred tone (display luminance) difference where EEVEE shows a surface."""
    e, t = _gray(eevee), _gray(engine)
    sigma = 0.015 * e.shape[1]
    return float(np.abs(_blur(e, sigma) - _blur(t, sigma))[_alpha(eevee)].mean())


@pytest.mark.slow
def test_surfaces_against_eevee(tmp_path, blender_user_dirs):
    run = run_bpy(SURFACES, args=[str(tmp_path)], user_dirs=blender_user_dirs)
    r = run.result

    # Fog box: not drawn.  Against EEVEE the tone error stays what it is without the box.
    plain_e, plain_t = r["plain"]
    fog_e, fog_t = r["fog"]
    assert np.abs(_gray(fog_t) - _gray(plain_t)).max() == 0.0
    err_plain, err_fog = _tone_error(plain_e, plain_t), _tone_error(fog_e, fog_t)
    print(f"tone error against EEVEE: without the fog box {err_plain:.3f}, with it {err_fog:.3f}")
    assert err_fog <= err_plain + 0.02
    surface = _alpha(plain_e)  # EEVEE too shows the scene through the fog
    assert np.abs(_gray(fog_e) - _gray(plain_e))[surface].mean() < 0.03

    # Holdout: a hole in the film where EEVEE has one (over the surfaces).
    hole_e, hole_t = (~_alpha(p) & _alpha(q) for p, q in zip(r["holdout"], r["plain"], strict=True))
    print("holdout hole IoU", _iou(hole_e, hole_t), np.count_nonzero(hole_e))
    assert np.count_nonzero(hole_e) > 200 and _iou(hole_e, hole_t) > 0.85

    # Transparent: nothing changes; hidden from camera: only its shadow shows, where EEVEE's does.
    for case in ("transparent", "hidden"):
        changed = []
        for case_png, plain_png in zip(r[case], r["plain"], strict=True):
            diff = _blur(_gray(case_png) - _gray(plain_png), 1.0)
            changed.append(np.abs(diff) > 0.1)
        print(
            case,
            "changed pixels EEVEE / engine:",
            [int(np.count_nonzero(c)) for c in changed],
            "IoU",
            _iou(*changed),
        )
        if case == "transparent":
            assert np.count_nonzero(changed[1]) == 0 and np.count_nonzero(changed[0]) < 20
        else:
            assert np.count_nonzero(changed[0]) > 100 and _iou(*changed) > 0.6

    # Coverage: backface culling, alpha images, material slots.
    open_e, open_t = (_alpha(p) for p in r["box_open"])
    culled_t = _alpha(r["box_culled"][1])
    assert _iou(open_e, open_t) > 0.9
    assert np.count_nonzero(open_t & ~culled_t) > 1000  # culling opened the view into the box
    for name in ("box_culled", "alpha_Closest", "two_slots"):
        e, t = (_alpha(p) for p in r[name])
        print(name, "coverage IoU", round(_iou(e, t), 3), "pixels", np.count_nonzero(e), np.count_nonzero(t))
        assert _iou(e, t) > 0.85, name
    plane = _alpha(r["two_slots"][0]).sum() * 2  # the whole plane, both halves
    for name in ("alpha_Closest", "two_slots"):  # about half of the plane is cut away
        assert 0.35 < _alpha(r[name][1]).sum() / plane < 0.65
    # Linear interpolation: fractional alpha at the cell edges, dithered (EEVEE with noise, the engine with
    # an ordered pattern): compare coverage densities, which differ from the Closest ones.
    density = {
        k: [_blur(_alpha(p).astype(float), 1.5) for p in r[k]] for k in ("alpha_Closest", "alpha_Linear")
    }
    linear = float(np.abs(density["alpha_Linear"][0] - density["alpha_Linear"][1]).mean())
    closest = float(np.abs(density["alpha_Linear"][0] - density["alpha_Closest"][1]).mean())
    print(f"linear alpha coverage density error {linear:.3f} (against the closest cut: {closest:.3f})")
    assert linear < 0.05 and linear < 0.6 * closest


SHADOWS = (
    COMMON
    + r"""
kind = sys.argv[2]
setup_render(res=192, tones=31, levels=3, tone_from="SCENE")
add_camera(location=(0, -7, 7), rotation=(math.radians(45), 0, 0))
add_plane(size=10)
add_cube(1.0, (0.6, 0, 0.5))
for ob in scene.objects:  # fine strokes (1.2 tiles a metre, two levels finer): the masks compare tone
    ob.tam_hatching.stroke_scale = 12.0
    ob.tam_hatching.lod_bias = -2.0
data = bpy.data.lights.new("lamp", type=kind)
data.energy = 300.0
data.shadow_soft_size = 0.0
if kind == "SPOT":
    data.spot_size = math.radians(90)
    data.spot_blend = 0.1
lamp = bpy.data.objects.new("lamp", data)
lamp.location = (-0.5, 0, 3)
scene.collection.objects.link(lamp)
scene.tam_hatching.use_shadows = True
scene.tam_hatching.shadow_size = 1024
res = {"shadow": both(kind + "_shadow")}
data.use_shadow = False
res["none"] = both(kind + "_none")
emit(res)
"""
)


@pytest.mark.slow
@pytest.mark.parametrize("kind", ["POINT", "SPOT"])
def test_point_and_spot_shadows_against_eevee(kind, tmp_path, blender_user_dirs):
    """The region a light's shadow darkens (its shadow on against off) matches EEVEE's."""
    run = run_bpy(SHADOWS, args=[str(tmp_path), kind], user_dirs=blender_user_dirs)
    r = run.result
    e_on, t_on = (_gray(p) for p in r["shadow"])
    e_off, t_off = (_gray(p) for p in r["none"])
    # Where the shadow takes more than half of the light away; the engine's tone blurred (hatching is no
    # shadow).
    eevee = (e_off > 0.05) & (e_on < 0.5 * e_off)
    t_on, t_off = _blur(t_on, 1.5), _blur(t_off, 1.5)
    engine = (t_off > 0.05) & (t_on < 0.5 * t_off)
    iou = _iou(eevee, engine)
    print(
        kind,
        "shadow pixels EEVEE / engine:",
        np.count_nonzero(eevee),
        np.count_nonzero(engine),
        f"IoU {iou:.3f}",
    )
    assert np.count_nonzero(eevee) > 400
    # 0.81-0.87 at 192 px with two TAM generators' strokes (at 128 px it was 0.69-0.74, held to 0.7: the
    # border pixels, where hatching and a shadow edge cannot agree, were too large a share).
    assert iou > 0.75
