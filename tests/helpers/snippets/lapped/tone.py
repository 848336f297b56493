"""Blender snippet of tests/render/test_lapped.py (TONE), run after scene_prelude."""

from typing import TYPE_CHECKING

from tam_hatching.render import mesh_batches

if TYPE_CHECKING:
    from ..child import bpy, emit
    from ..scene_prelude import add_camera, add_sun, load_tam, math, np, render_png, scene, setup_render, sys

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
w = np.stack(
    [np.array([v.vector[2] for v in mesh.attributes[name].data]) for name in mesh_batches.LAPPED_ATTRIBUTES]
)
cells = []
for poly in mesh.polygons:
    cells.append([*poly.center[:2], float(w[:, list(poly.loop_indices)].max(axis=0).min())])
result["cells"] = cells
emit(result)
