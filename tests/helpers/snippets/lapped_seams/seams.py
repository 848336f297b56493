"""Blender snippet of tests/render/test_lapped_seams.py (SEAMS), run after scene_prelude."""

import itertools
import json
from typing import TYPE_CHECKING

from mathutils import Vector

from tam_hatching.render import mesh_batches

if TYPE_CHECKING:
    from ..child import bpy, emit
    from ..scene_prelude import (
        add_camera,
        add_sun,
        load_tam,
        math,
        np,
        render_png,
        setup_render,
        sys,
    )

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
    for a, b in itertools.pairwise(order):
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
