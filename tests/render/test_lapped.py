"""Unwrap for Hatching's lapped patches on real headless renders: strokes along the form of a torus (the
angle between the strokes' local direction and the nearer principal curvature direction, computed from
the torus itself and projected to the screen) and orientation disorder on the torus and Suzanne, against
the Smart UV Project method; tone kept where patches overlap; bad input refused with nothing changed.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from helpers.blender import run_bpy
from helpers.form import (
    RIGGED_TUBE,
    TORUS_VIEW,
    angle_error,
    disorder_map,
    grid,
    hatched,
    interior,
    stroke_angles,
    tube_file,
    tube_inside,
)
from helpers.render_scene import SCENE_PRELUDE, darkness, tam_file

pytestmark = pytest.mark.blender

RES = 480
STEP = 4  # px between the grid pixels measured

FORM = (
    SCENE_PRELUDE
    + r"""
tam_path, out, res = sys.argv[1], sys.argv[2], int(sys.argv[3])
setup_render(res=res)
tam = load_tam(tam_path)
"""
    + TORUS_VIEW
    + r"""
add_sun(theta=math.radians(50), phi=math.radians(30))


def unwrap(ob, method):
    bpy.ops.object.select_all(action="DESELECT")
    ob.select_set(True)
    bpy.context.view_layer.objects.active = ob
    return sorted(bpy.ops.tam.unwrap_for_hatching(method=method))


def uv_scale(ob, k):
    # The Smart UV map packs into the unit square: a stroke scale giving as many tiles per object unit.
    mesh = ob.data
    mesh.calc_loop_triangles()
    uv = np.empty(len(mesh.loops) * 2, np.float32)
    mesh.uv_layers["TAM Hatching UV"].uv.foreach_get("vector", uv)
    uv = uv.reshape(-1, 2)
    area = uv_area = 0.0
    for tri in mesh.loop_triangles:
        a, b, c = (uv[i] for i in tri.loops)
        uv_area += 0.5 * abs((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]))
        area += tri.area
    return k * math.sqrt(area / uv_area)


res_out = {}
torus = add_torus()
res_out["directions"] = principal_directions(torus, int(sys.argv[4])).tolist()
res_out["torus lapped unwrap"] = unwrap(torus, "LAPPED")
res_out["torus lapped"] = render_png(f"{out}/torus_lapped.png")
res_out["torus smart unwrap"] = unwrap(torus, "SMART_UV")
res_out["torus lapped attributes after smart"] = [a.name for a in torus.data.attributes if "lapped" in a.name]
torus.tam_hatching.stroke_scale = uv_scale(torus, 4.0)
res_out["torus smart"] = render_png(f"{out}/torus_smart.png")
torus.data.uv_layers.remove(torus.data.uv_layers[0])
torus.tam_hatching.stroke_scale = 4.0
scene.tam_hatching.lapped_on_render = False  # the box projection, not patches made on render
res_out["torus box"] = render_png(f"{out}/torus_box.png")
torus.hide_render = True

bpy.ops.mesh.primitive_monkey_add(rotation=(-math.pi / 4, 0, 0))  # facing the camera
monkey = bpy.context.object
subsurf = monkey.modifiers.new("subsurf", "SUBSURF")
subsurf.levels = subsurf.render_levels = 2
bpy.ops.object.shade_smooth()
monkey.data.uv_layers.remove(monkey.data.uv_layers[0])
monkey.tam_hatching.tam = tam
monkey.tam_hatching.stroke_scale = 4.0
bpy.context.view_layer.update()
res_out["monkey hits"] = principal_directions(monkey, int(sys.argv[4]), torus=False)[0].tolist()
res_out["monkey lapped unwrap"] = unwrap(monkey, "LAPPED")
res_out["monkey lapped"] = render_png(f"{out}/monkey_lapped.png")
monkey.tam_hatching.stroke_guide = "NONE"  # the curvature alone (the control of the default guide)
res_out["monkey form only unwrap"] = unwrap(monkey, "LAPPED")
res_out["monkey form only"] = render_png(f"{out}/monkey_form_only.png")
res_out["monkey smart unwrap"] = unwrap(monkey, "SMART_UV")
monkey.tam_hatching.stroke_scale = uv_scale(monkey, 4.0)
res_out["monkey smart"] = render_png(f"{out}/monkey_smart.png")
emit(res_out)
"""
)


def test_lapped_strokes_follow_the_form(tmp_path, tmp_path_factory, blender_user_dirs):
    tam = tam_file(tmp_path_factory)
    r = run_bpy(FORM, args=[str(tam), str(tmp_path), str(RES), str(STEP)], user_dirs=blender_user_dirs).result
    unwraps = ("torus lapped", "torus smart", "monkey lapped", "monkey form only", "monkey smart")
    for key in (f"{name} unwrap" for name in unwraps):
        assert r[key] == ["FINISHED"]
    assert r["torus lapped attributes after smart"] == []  # the Smart UV method replaces the patches

    directions = np.array(r["directions"])
    inside = {
        "torus": interior(np.isfinite(directions[0])),
        "monkey": interior(np.isfinite(np.array(r["monkey hits"]))),
    }
    figures = {}
    for name in (
        "torus lapped",
        "torus smart",
        "torus box",
        "monkey lapped",
        "monkey form only",
        "monkey smart",
    ):
        d = darkness(r[name])
        shape = name.split()[0]
        mask = inside[shape] & grid(hatched(d), STEP, inside[shape].shape)
        figures[name] = {
            "disorder": float(grid(disorder_map(d), STEP, mask.shape)[mask].mean()),
            "samples": int(mask.sum()),
        }
        if shape == "torus":
            figures[name]["median angle"] = float(np.median(angle_error(d, directions, mask, STEP)))
    for name, f in figures.items():
        print(name, {k: round(v, 3) for k, v in f.items()})
    assert figures["torus lapped"]["samples"] > 1500 and figures["monkey lapped"]["samples"] > 1500
    # Along the form: the strokes within 15 degrees of a principal direction (median), where the Smart UV
    # map's islands and the box projection turn them every way (measured 6.9 against 26.3 and 25.2).
    assert figures["torus lapped"]["median angle"] <= 15.0
    assert figures["torus smart"]["median angle"] > 20.0 and figures["torus box"]["median angle"] > 20.0
    # Orientation disorder: 0.03 or less on the torus and below both others (measured 0.026, Smart UV
    # 0.075, box 0.042). On Suzanne the default guide, rings about the object's Z where the head is round,
    # against the curvature alone (control) and Smart UV: 0.166 against 0.21 and 0.266.
    assert figures["torus lapped"]["disorder"] <= 0.03
    assert figures["torus lapped"]["disorder"] < min(
        figures["torus smart"]["disorder"], figures["torus box"]["disorder"]
    )
    assert figures["monkey lapped"]["disorder"] < figures["monkey form only"]["disorder"] - 0.02
    assert figures["monkey form only"]["disorder"] < figures["monkey smart"]["disorder"]


TONE = (
    SCENE_PRELUDE
    + r"""
tam_path, out, res, scheme = sys.argv[1], sys.argv[2], int(sys.argv[3]), sys.argv[4]
setup_render(res=res)
tam = load_tam(tam_path)
add_camera(location=(0, 0, 4), ortho=2.0)
sun = add_sun()
# A 2 x 2 plane of 48 x 48 cells filling the view, without a UV map: first the box projection, then the
# lapped patches (at 6 tiles per unit: many patches, about a quarter of the surface where two overlap).
bpy.ops.mesh.primitive_grid_add(x_subdivisions=49, y_subdivisions=49, size=2.0)
plane = bpy.context.object
plane.data.uv_layers.remove(plane.data.uv_layers[0])
plane.tam_hatching.tam = tam
plane.tam_hatching.scheme = scheme
plane.tam_hatching.stroke_scale = 6.0
scene.tam_hatching.lapped_on_render = False  # the box projection first, not patches made on render
result = {}
for target in (0.3, 0.6):
    sun.rotation_euler = (math.acos(1.0 - target), 0.0, 0.0)
    result[f"box {target}"] = render_png(f"{out}/box_{target}.png")
result["unwrap"] = sorted(bpy.ops.tam.unwrap_for_hatching(method="LAPPED"))
for target in (0.3, 0.6):
    sun.rotation_euler = (math.acos(1.0 - target), 0.0, 0.0)
    result[f"lapped {target}"] = render_png(f"{out}/lapped_{target}.png")
# Per cell: its centre and its corners' largest slot weight, the smallest over the cell's corners.
mesh = plane.data
w = np.stack([
    np.array([v.vector[2] for v in mesh.attributes[name].data]) for name in mesh_batches.LAPPED_ATTRIBUTES
])
cells = []
for poly in mesh.polygons:
    cells.append([*poly.center[:2], float(w[:, list(poly.loop_indices)].max(axis=0).min())])
result["cells"] = cells
emit(result)
"""
).replace(
    "from tam_hatching.render import pipeline", "from tam_hatching.render import mesh_batches, pipeline"
)


@pytest.mark.parametrize("scheme", ["VOLUME", "THRESHOLD", "BLEND6"])
def test_lapped_overlap_keeps_tone(scheme, tmp_path, tmp_path_factory, blender_user_dirs):
    res = 384
    tam = tam_file(tmp_path_factory)
    args = [str(tam), str(tmp_path), str(res), scheme]
    r = run_bpy(TONE, args=args, user_dirs=blender_user_dirs).result
    assert r["unwrap"] == ["FINISHED"]
    cells = np.array(r["cells"])
    # Pixel -> cell (nearest centre on the 48 x 48 grid); overlap: a cell where at every corner no slot
    # holds more than 0.8 of the weight.
    x = (np.arange(res) + 0.5) / res * 2.0 - 1.0
    col = np.clip(((x + 1.0) / 2.0 * 48).astype(int), 0, 47)
    index = np.full((48, 48), -1)
    cx = np.clip(((cells[:, 0] + 1.0) / 2.0 * 48).astype(int), 0, 47)
    cy = np.clip(((cells[:, 1] + 1.0) / 2.0 * 48).astype(int), 0, 47)
    index[cy, cx] = np.arange(len(cells))
    cell_of = index[col[::-1][:, None], col[None, :]]  # image rows run down, y up
    overlap = cells[cell_of, 2] < 0.8
    print("overlap share of the plane:", round(float(overlap.mean()), 3))
    assert 0.1 < overlap.mean() < 0.9
    for target in (0.3, 0.6):
        box, lapped = darkness(r[f"box {target}"]), darkness(r[f"lapped {target}"])
        figures = {
            "box": box.mean(),
            "lapped": lapped.mean(),
            "lapped overlap": lapped[overlap].mean(),
            "lapped single": lapped[~overlap].mean(),
        }
        print(target, {k: round(float(v), 4) for k, v in figures.items()})
        # The box projection on a plane is one projection: the TAM's own tone, the reference.
        for key in ("lapped", "lapped overlap", "lapped single"):
            assert abs(figures[key] - figures["box"]) <= 0.02, key


BAD_INPUT = (
    SCENE_PRELUDE
    + r"""
import json
import time
from tam_hatching.render import mesh_batches
from tam_hatching.render.unwrap import MAX_LAPPED_TRIANGLES
out, untidy = sys.argv[1], json.loads(open(sys.argv[2]).read())


def state(mesh):
    # Everything the mesh holds (every attribute, UV maps included, and the face offsets), and the UV
    # maps' names and flags.
    return [mesh_batches.geometry_key(mesh), [(l.name, l.active, l.active_render) for l in mesh.uv_layers]]


def unwrap(*objects):
    bpy.ops.object.select_all(action="DESELECT")
    for ob in objects:
        ob.select_set(True)
    bpy.context.view_layer.objects.active = objects[0]
    try:
        return sorted(bpy.ops.tam.unwrap_for_hatching())
    except RuntimeError as e:  # an operator's error report
        return str(e)


def mesh_object(name, positions, triangles):
    mesh = bpy.data.meshes.new(name)
    mesh.from_pydata([tuple(p) for p in positions], [], [tuple(t) for t in triangles])
    mesh.uv_layers.new(name="UVMap")  # the user's map: must stay as it is
    uv = np.random.default_rng(0).random(len(mesh.loops) * 2).astype(np.float32)
    mesh.uv_layers["UVMap"].uv.foreach_set("vector", uv)
    ob = bpy.data.objects.new(name, mesh)
    scene.collection.objects.link(ob)
    return ob


result = {}
# Non-manifold edges, loose vertices, zero-area faces: unwrapped, finite, weights summing to 1.
messy = mesh_object("messy", untidy["positions"], untidy["triangles"])
uv_before = state(messy.data)[1]
uv_bytes = lambda ob: np.array([d.vector[:] for d in ob.data.uv_layers["UVMap"].uv]).tobytes().hex()
uv_data = uv_bytes(messy)
result["messy"] = unwrap(messy)
w = np.stack([
    np.array([d.vector[:] for d in messy.data.attributes[n].data]) for n in mesh_batches.LAPPED_ATTRIBUTES
])
result["messy finite"] = bool(np.isfinite(w).all())
result["messy weight sums"] = [float(w[..., 2].sum(axis=0).min()), float(w[..., 2].sum(axis=0).max())]
result["messy uv kept"] = state(messy.data)[1] == uv_before and uv_bytes(messy) == uv_data
result["messy uv layers"] = [l.name for l in messy.data.uv_layers]

# A cylinder's caps (64-gons, wider than a patch): unwrapped, with a warning (see the test).
bpy.ops.mesh.primitive_cylinder_add(vertices=64, radius=1.0, depth=1.0, location=(0, -5, 0))
print("-- cylinder")
result["cylinder"] = unwrap(bpy.context.object)
print("-- cylinder done")

# A NaN position: refused, nothing changed (together with a good mesh: all or nothing).
good = mesh_object("good", untidy["positions"][:-5], untidy["triangles"][:-4])
bad_positions = [list(p) for p in untidy["positions"]]
bad_positions[3][1] = float("nan")
nan_mesh = mesh_object("nan", bad_positions, untidy["triangles"])
before = [state(good.data), state(nan_mesh.data)]
result["nan"] = unwrap(good, nan_mesh)
result["nan unchanged"] = [state(good.data), state(nan_mesh.data)] == before

# Over the limit: refused at once, nothing changed.
n = int(math.ceil(math.sqrt(MAX_LAPPED_TRIANGLES / 2))) + 2
bpy.ops.mesh.primitive_grid_add(x_subdivisions=n, y_subdivisions=n)
big = bpy.context.object
before = state(big.data)
t0 = time.perf_counter()
result["big"] = unwrap(big)
result["big seconds"] = time.perf_counter() - t0
result["big unchanged"] = state(big.data) == before
result["limit"] = MAX_LAPPED_TRIANGLES

# A linked mesh: refused, nothing changed on the local one selected with it.
bpy.ops.mesh.primitive_cube_add(location=(0, 5, 0))
library_ob = bpy.context.object
library_ob.name = "library cube"
library_path = f"{out}/library.blend"
bpy.data.libraries.write(library_path, {library_ob})
bpy.data.objects.remove(library_ob)
with bpy.data.libraries.load(library_path, link=True) as (data_from, data_to):
    data_to.objects = ["library cube"]
linked = data_to.objects[0]
scene.collection.objects.link(linked)
before = [state(good.data), state(linked.data)]
result["linked"] = unwrap(good, linked)
result["linked unchanged"] = [state(good.data), state(linked.data)] == before
emit(result)
"""
)


def test_lapped_bad_input(tmp_path, blender_user_dirs):
    from helpers import meshes

    p, t, _ = meshes.untidy_mesh()
    mesh_file = tmp_path / "untidy.json"
    mesh_file.write_text(json.dumps({"positions": p.tolist(), "triangles": t.tolist()}))
    run = run_bpy(BAD_INPUT, args=[str(tmp_path), str(mesh_file)], user_dirs=blender_user_dirs)
    r = run.result
    print({k: v for k, v in r.items() if "seconds" in k or k in ("nan", "big", "linked")})

    assert r["messy"] == ["FINISHED"] and r["messy finite"]
    lo, hi = r["messy weight sums"]
    assert abs(lo - 1.0) < 1e-5 and abs(hi - 1.0) < 1e-5
    assert r["messy uv kept"] and r["messy uv layers"] == ["UVMap"]  # no map added either
    reports = run.stdout.split("-- cylinder")
    assert "wider than a patch" not in reports[0]  # the messy torus: no face wider than a patch
    assert r["cylinder"] == ["FINISHED"] and "2 faces are wider than a patch" in reports[1]

    assert "'nan'" in r["nan"] and "NaN" in r["nan"] and "nothing was changed" in r["nan"]
    assert r["nan unchanged"]
    assert f"at most {r['limit']}" in r["big"] and "Smart UV" in r["big"] and r["big unchanged"]
    assert r["big seconds"] < 5.0
    assert "linked mesh" in r["linked"] and r["linked unchanged"]


ARMATURE = (
    SCENE_PRELUDE
    + RIGGED_TUBE
    + r"""
# The same 0.3 m along x by a lattice around the tube (all points).
lattice = bpy.data.objects.new("lattice", bpy.data.lattices.new("lattice"))
scene.collection.objects.link(lattice)
lattice.location.x, lattice.scale = -0.15, (1.5, 1.5, 2.5)
cyl.modifiers.new("lattice", "LATTICE").object = lattice


lattice_rest = [point.co_deform.x for point in lattice.data.points]


def set_lattice(x):
    for point, rest in zip(lattice.data.points, lattice_rest):
        point.co_deform.x = rest + x / lattice.scale.x


def set_bone(x):
    pose.location = (x, 0, 0)  # the bone's local x is the world x here (it points up +Z)


def set_key(x):
    key.value = x / 0.3


def set_location(x):
    cyl.location.x = -0.15 + x  # the control: the object's own location


result = {}
scene.tam_hatching.lapped_on_render = False  # BOX: the box projection, not patches made on render
motions = {"bone": set_bone, "shape key": set_key, "lattice": set_lattice, "located": set_location}
for method in ("BOX", "LAPPED"):
    if method == "LAPPED":
        bpy.ops.object.select_all(action="DESELECT")
        cyl.select_set(True)
        bpy.context.view_layer.objects.active = cyl
        result["unwrap"] = sorted(bpy.ops.tam.unwrap_for_hatching(method="LAPPED"))
    result[f"{method} rest"] = render_png(f"{out}/{method}_rest.png")
    for name, move in motions.items():
        move(0.3)  # 30 px
        result[f"{method} {name}"] = render_png(f"{out}/{method}_{name}.png")
        move(0.0)
emit(result)
"""
)


def test_lapped_strokes_stick_to_a_deforming_mesh(tmp_path, tmp_path_factory, blender_user_dirs):
    res, shift = 320, 30
    tam = tam_file(tmp_path_factory)
    args = [str(tam), str(tmp_path), str(res), str(tube_file(tmp_path))]
    r = run_bpy(ARMATURE, args=args, user_dirs=blender_user_dirs).result
    assert r["unwrap"] == ["FINISHED"]
    mask = tube_inside(res)  # pixels inside the tube in both frames, 4 px from its outline
    residual = {}
    for method in ("BOX", "LAPPED"):
        rest = darkness(r[f"{method} rest"])
        carried = np.roll(rest, shift, axis=1)  # the first frame carried along by the motion
        for motion in ("bone", "shape key", "lattice", "located"):
            residual[f"{method} {motion}"] = float(
                np.abs(darkness(r[f"{method} {motion}"]) - carried)[mask].mean()
            )
    print({k: round(v, 4) for k, v in residual.items()})
    assert residual["BOX located"] < 0.01  # the measure: an exact shift where nothing swims
    for motion in ("bone", "shape key", "lattice"):
        # The box projection reads the deformed positions: strokes swim; the lapped patches are carried.
        assert residual[f"BOX {motion}"] > 0.1, motion
        assert residual[f"LAPPED {motion}"] <= 0.02, motion
    assert residual["LAPPED located"] <= 0.02


GUIDES = (
    SCENE_PRELUDE
    + r"""
tam_path, out, res = sys.argv[1], sys.argv[2], int(sys.argv[3])
setup_render(res=res)
tam = load_tam(tam_path)
add_camera(location=(0, -5, 0), rotation=(math.pi / 2, 0, 0), ortho=2.4)
aim_sun(add_sun(), (0.866, 0.5, 0.0))  # half tone in the middle of the front
bpy.ops.mesh.primitive_uv_sphere_add(segments=48, ring_count=24)
ball = bpy.context.object
bpy.ops.object.shade_smooth()
mesh = ball.data
mesh.uv_layers.remove(mesh.uv_layers[0])  # patches made on render
ball.tam_hatching.tam = tam
ball.tam_hatching.stroke_scale = 6.0
across = mesh.attributes.new("across", "FLOAT_VECTOR", "POINT")
across.data.foreach_set("vector", [1.0, 0.0, 0.0] * len(mesh.vertices))
upward = mesh.attributes.new("upward", "BYTE_COLOR", "CORNER")  # painted: mid grey, blue up
upward.data.foreach_set("color_srgb", [0.5, 0.5, 1.0, 1.0] * len(mesh.loops))
from tam_hatching.render.unwrap import DEFAULT_GUIDE

result = {"defaults": [ball.tam_hatching.stroke_guide, ball.tam_hatching.guide_strength, list(DEFAULT_GUIDE)]}
ball.tam_hatching.stroke_guide = "ATTRIBUTE"
ball.tam_hatching.guide_strength = 8.0
for name in ("across", "upward", "missing"):
    ball.tam_hatching.guide_attribute = name
    print(f"-- {name}", flush=True)
    result[name] = render_png(f"{out}/{name}.png")
# The operator refuses a missing attribute and changes nothing.
bpy.ops.object.select_all(action="DESELECT")
ball.select_set(True)
bpy.context.view_layer.objects.active = ball
names = sorted(a.name for a in mesh.attributes)
try:
    bpy.ops.tam.unwrap_for_hatching(method="LAPPED")
    result["operator"] = "finished"
except RuntimeError as exc:
    result["operator"] = str(exc)
result["unchanged"] = sorted(a.name for a in mesh.attributes) == names
ball.tam_hatching.guide_attribute = "upward"
result["operator upward"] = sorted(bpy.ops.tam.unwrap_for_hatching(method="LAPPED"))
result["operator upward png"] = render_png(f"{out}/operator_upward.png")
emit(result)
"""
)


def test_a_painted_guide_turns_the_strokes(tmp_path, tmp_path_factory, blender_user_dirs):
    res = 240
    tam = tam_file(tmp_path_factory)
    run = run_bpy(GUIDES, args=[str(tam), str(tmp_path), str(res)], user_dirs=blender_user_dirs)
    r = run.result
    # The object's default guide is the one the core's callers assume (unwrap.DEFAULT_GUIDE).
    assert r["defaults"] == ["AROUND_Z", 2.0, ["AROUND_Z", 2.0, ""]]
    yy, xx = np.mgrid[:res, :res]
    front = np.hypot(xx - res / 2, yy - res / 2) < 0.3 * res  # the sphere's radius is 0.42 res

    def across_share(name):
        """Share of the front's hatched pixels whose strokes run within 30 degrees of horizontal."""
        d = darkness(r[name])
        a = stroke_angles(d) % 180.0
        mask = front & hatched(d)
        return float((np.minimum(a, 180.0 - a)[mask] < 30.0).mean())

    shares = {name: across_share(name) for name in ("across", "upward", "missing", "operator upward png")}
    print(shares)
    # A vector attribute along X: strokes across the view; a colour painted blue (up): strokes upright.
    assert shares["across"] > 0.6 and shares["upward"] < 0.25
    assert shares["operator upward png"] < 0.25  # Unwrap for Hatching reads it as render does
    # A missing attribute: a note, and the curvature alone (none on a sphere: the +Z fallback, upright).
    assert "no attribute 'missing'" in run.stdout.split("-- missing")[1]
    assert "no attribute 'missing'" in r["operator"] and "nothing was changed" in r["operator"]
    assert r["unchanged"] and r["operator upward"] == ["FINISHED"]
