"""Seams of Unwrap for Hatching's lapped patches in the engine, on real headless renders of a torus and
Suzanne seen close: along the borders where the dominant patch changes (found per face from the mesh's
attributes and ray-cast to the pixels), the tone (darkness blurred over a few px), the strokes' direction
(structure tensor) and the share of stroke ends change within a stated factor of what they do inside
patches, and the mean tone there is the hard switch's.  The control writes the patches back with a hard
switch (weight 1 on each face's dominant slot, 0 elsewhere), which cuts every stroke crossing a border on
one line.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from helpers import form
from helpers.blender import run_bpy
from helpers.render_scene import SCENE_PRELUDE, blur, darkness, tam_file

pytestmark = pytest.mark.blender

RES = 384
STEP = 2  # px between the grid pixels whose patch is found
# Close views (camera target, orthographic scale), where a patch border's blend spans some pixels.
VIEWS = {"torus": ((0.0, -1.0, 0.0), 1.2), "monkey": ((0.0, 0.0, 0.0), 1.6)}

SEAMS = (
    SCENE_PRELUDE
    + r"""
import json
from mathutils import Vector
from tam_hatching.render import mesh_batches
tam_path, out, res, step = sys.argv[1], sys.argv[2], int(sys.argv[3]), int(sys.argv[4])
views = json.loads(sys.argv[5])  # per shape: (camera target, ortho scale)
setup_render(res=res)
tam = load_tam(tam_path)
cam = add_camera(location=(0, -4.5, 4.5), rotation=(math.pi / 4, 0, 0), ortho=3.0)
add_sun(theta=math.radians(50), phi=math.radians(30))
NAMES = mesh_batches.LAPPED_ATTRIBUTES


def lapped(mesh):
    # (slots, loops, 3): u, v, weight.
    out = np.empty((len(NAMES), len(mesh.loops) * 3), np.float32)
    for k, name in enumerate(NAMES):
        mesh.attributes[name].data.foreach_get("vector", out[k])
    return out.reshape(len(NAMES), -1, 3)


def dominant(mesh, values):
    # Per polygon the slot with the largest weight summed over its corners.
    starts = np.empty(len(mesh.polygons), np.int64)
    mesh.polygons.foreach_get("loop_start", starts)
    return np.add.reduceat(values[..., 2], starts, axis=1).argmax(axis=0), starts


def patch_components(ob):
    # Per polygon of the evaluated mesh: a label of its dominant patch. Neighbouring polygons share it when
    # their dominant slots' coordinates agree at both corners of their common edge (a patch's coordinates
    # are one value per vertex; another patch's differ by its own tile offset).
    mesh = ob.evaluated_get(bpy.context.evaluated_depsgraph_get()).data
    values = lapped(mesh)
    slot, starts = dominant(mesh, values)
    n_loops = len(mesh.loops)
    loop_poly = np.repeat(np.arange(len(mesh.polygons)), np.diff(np.append(starts, n_loops)))
    uv = values[slot[loop_poly], np.arange(n_loops), :2]
    loop_vert = np.empty(n_loops, np.int64)
    mesh.loops.foreach_get("vertex_index", loop_vert)
    parent = np.arange(len(mesh.polygons))

    def find(i):
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    # Corners at one vertex: polygons whose dominant coordinates agree there are joined.
    order = np.lexsort((loop_poly, loop_vert))
    for a, b in zip(order[:-1], order[1:]):
        if loop_vert[a] == loop_vert[b] and np.abs(uv[a] - uv[b]).max() < 1e-4:
            parent[find(loop_poly[a])] = find(loop_poly[b])
    return np.array([find(i) for i in range(len(parent))])


def patch_map(ob):
    # Per grid pixel (every `step` px) the label of the dominant patch of the polygon its ray hits, -1 off.
    labels = patch_components(ob)
    m = cam.matrix_world
    right, up, back = (Vector(m.col[i][:3]).normalized() for i in range(3))
    inv = ob.matrix_world.inverted()
    direction = inv.to_3x3() @ -back
    n = res // step
    out_map = np.full((n, n), -1, np.int64)
    for r in range(n):
        for c in range(n):
            x = ((c * step + 0.5) / res - 0.5) * ORTHO
            y = (0.5 - (r * step + 0.5) / res) * ORTHO
            hit, _, _, index = ob.ray_cast(inv @ (Vector(m.col[3][:3]) + right * x + up * y), direction)
            if hit:
                out_map[r, c] = labels[index]
    return out_map


def hard_switch(ob):
    # The control: each polygon's dominant slot takes weight 1 at all its corners, the others 0.
    mesh = ob.data
    values = lapped(mesh)
    slot, starts = dominant(mesh, values)
    loop_poly = np.repeat(np.arange(len(mesh.polygons)), np.diff(np.append(starts, len(mesh.loops))))
    values[..., 2] = 0.0
    values[slot[loop_poly], np.arange(len(mesh.loops)), 2] = 1.0
    for k, name in enumerate(NAMES):
        mesh.attributes[name].data.foreach_set("vector", values[k].ravel())
    mesh.update()


result = {}
bpy.ops.mesh.primitive_torus_add(major_segments=96, minor_segments=32)
torus = bpy.context.object
bpy.ops.mesh.primitive_monkey_add(rotation=(-math.pi / 4, 0, 0))  # facing the camera
monkey = bpy.context.object
subsurf = monkey.modifiers.new("subsurf", "SUBSURF")
subsurf.levels = subsurf.render_levels = 2
for name, ob in (("torus", torus), ("monkey", monkey)):
    bpy.ops.object.select_all(action="DESELECT")
    ob.select_set(True)
    bpy.context.view_layer.objects.active = ob
    bpy.ops.object.shade_smooth()
    ob.data.uv_layers.remove(ob.data.uv_layers[0])
    ob.tam_hatching.tam = tam
    ob.tam_hatching.stroke_scale = 4.0
    result[f"{name} unwrap"] = sorted(bpy.ops.tam.unwrap_for_hatching(method="LAPPED"))
for name, ob in (("torus", torus), ("monkey", monkey)):
    for other in (torus, monkey):
        other.hide_render = other is not ob
    target, ORTHO = views[name]
    cam.data.ortho_scale = ORTHO
    cam.location = Vector(target) + Vector((0, -4.5, 4.5))
    bpy.context.view_layer.update()
    result[f"{name} patches"] = patch_map(ob).tolist()
    result[f"{name} blend"] = render_png(f"{out}/{name}_blend.png")
    hard_switch(ob)
    result[f"{name} hard"] = render_png(f"{out}/{name}_hard.png")
emit(result)
"""
)


def _near(labels: np.ndarray, radius: int) -> tuple[np.ndarray, np.ndarray]:
    """Grid pixels on the surface with another patch within `radius` cells (the border band), and those
    with none within it.
    """
    on = labels >= 0
    other = np.zeros_like(on)
    for dy in range(-radius, radius + 1):
        for dx in range(-radius, radius + 1):
            if dy * dy + dx * dx > radius * radius:
                continue
            moved = np.roll(np.roll(labels, dy, axis=0), dx, axis=1)
            other |= (moved >= 0) & (moved != labels)
    return on & other, on & ~other


def change_maps(d: np.ndarray, sigma: float = 2.5, offset: int = 3) -> tuple[np.ndarray, np.ndarray]:
    """Per pixel: how much the tone (darkness blurred by sigma px) and the strokes' direction (structure
    tensor, degrees) change over `offset` px, the mean over the four neighbours that far along x and y.
    """
    tone = blur(d, sigma)
    z = np.exp(2j * np.radians(form.stroke_angles(d)))
    dt = np.zeros_like(d)
    da = np.zeros_like(d)
    for axis in (0, 1):
        for s in (-offset, offset):
            dt += np.abs(np.roll(tone, s, axis=axis) - tone) / 4
            da += np.degrees(0.5 * np.abs(np.angle(np.roll(z, s, axis=axis) * np.conj(z)))) / 4
    return dt, da


@pytest.mark.slow
def test_lapped_patch_borders_show_no_seam(tmp_path, tmp_path_factory, blender_user_dirs):
    tam = tam_file(tmp_path_factory)
    args = [str(tam), str(tmp_path), str(RES), str(STEP), json.dumps(VIEWS)]
    r = run_bpy(SEAMS, args=args, user_dirs=blender_user_dirs).result
    ratios = {}
    for shape in ("torus", "monkey"):
        assert r[f"{shape} unwrap"] == ["FINISHED"]
        labels = np.array(r[f"{shape} patches"])
        inside = form.interior(labels >= 0, cells=4)
        inside[:6] = inside[-6:] = inside[:, :6] = inside[:, -6:] = False  # the shifts wrap at the frame
        # Border: grid pixels with another patch within 2 px (a hard switch cuts strokes right there),
        # interior: none within 12 px.
        border = _near(labels, 1)[0]
        interior = _near(labels, 6)[1]
        hard_tone = blur(darkness(r[f"{shape} hard"]), 2.5)
        for variant in ("blend", "hard"):
            d = darkness(r[f"{shape} {variant}"])
            hatch = form.grid(form.hatched(d), STEP, labels.shape) & inside
            b, i = border & hatch, interior & hatch
            assert b.sum() > 500 and i.sum() > 2000, (shape, b.sum(), i.sum())
            dt, da = (form.grid(m, STEP, labels.shape) for m in change_maps(d))
            along, across = (form.grid(m, STEP, labels.shape) for m in form.stroke_end_maps(d))
            ratios[f"{shape} {variant}"] = {
                "tone": dt[b].mean() / dt[i].mean(),
                "direction": da[b].mean() / da[i].mean(),
                "stroke ends": (along[b].mean() / across[b].mean()) / (along[i].mean() / across[i].mean()),
                # Mean tone on the border against the hard switch's, which draws every pixel with one slot
                # at its own tone (a blend that darkened or lightened its band would show here).
                "tone offset": form.grid(blur(d, 2.5) - hard_tone, STEP, labels.shape)[b].mean(),
            }
    for name, f in ratios.items():
        print(name, "border / interior:", {k: round(float(v), 3) for k, v in f.items()})
    for shape in ("torus", "monkey"):
        f = ratios[f"{shape} blend"]
        # The tone changes across borders about as much as inside patches (measured 1.08 on the torus,
        # 1.27 on Suzanne); the direction a little more (1.12; Suzanne 1.27). A hard switch gives about the
        # same (0.94 and 1.23; 1.51 and 1.22): these bound the blend, the stroke ends below tell it from a
        # cut.
        assert f["tone"] <= 1.5, shape
        assert f["direction"] <= 2.0, shape
        # The band keeps the tone: its mean within 0.02 of the hard switch's (measured 0.008 and 0.005;
        # the engine broken to draw each slot at the whole tone, multiplied: 0.167 and 0.130).
        assert abs(f["tone offset"]) <= 0.02, shape
    # Stroke ends: on the torus borders hold 1.30 x the interior's share (the blend band is a few px wide
    # at this scale), where the hard switch ends every crossing stroke on the border (1.93). On Suzanne,
    # whose strokes turn with the form everywhere, neither stands out (1.20, hard 1.20).
    assert ratios["torus blend"]["stroke ends"] <= 1.6
    assert ratios["torus hard"]["stroke ends"] > 1.6  # the control: the measure sees a seam
    assert ratios["monkey blend"]["stroke ends"] <= 1.3
