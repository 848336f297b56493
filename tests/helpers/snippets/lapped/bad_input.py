"""Blender snippet of tests/render/test_lapped.py (BAD_INPUT), run after scene_prelude."""

import json
import time
from pathlib import Path
from typing import TYPE_CHECKING

from tam_hatching.render import mesh_batches
from tam_hatching.render.unwrap import MAX_LAPPED_TRIANGLES

if TYPE_CHECKING:
    from ..child import bpy, emit
    from ..scene_prelude import math, np, scene, sys

out, untidy = sys.argv[1], json.loads(Path(sys.argv[2]).read_text())


def state(mesh):
    # Everything the mesh holds (every attribute, UV maps included, and the face offsets), and the UV
    # maps' names and flags.
    layers = [(layer.name, layer.active, layer.active_render) for layer in mesh.uv_layers]
    return [mesh_batches.geometry_key(mesh), layers]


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


def uv_bytes(ob):
    return np.array([d.vector[:] for d in ob.data.uv_layers["UVMap"].uv]).tobytes().hex()


result = {}
# Non-manifold edges, loose vertices, zero-area faces: unwrapped, finite, weights summing to 1.
messy = mesh_object("messy", untidy["positions"], untidy["triangles"])
uv_before = state(messy.data)[1]
uv_data = uv_bytes(messy)
result["messy"] = unwrap(messy)
w = np.stack(
    [np.array([d.vector[:] for d in messy.data.attributes[n].data]) for n in mesh_batches.LAPPED_ATTRIBUTES]
)
result["messy finite"] = bool(np.isfinite(w).all())
result["messy weight sums"] = [float(w[..., 2].sum(axis=0).min()), float(w[..., 2].sum(axis=0).max())]
result["messy uv kept"] = state(messy.data)[1] == uv_before and uv_bytes(messy) == uv_data
result["messy uv layers"] = [layer.name for layer in messy.data.uv_layers]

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
