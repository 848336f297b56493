"""Blender snippet of tests/render/test_lapped_evaluated.py (MIRRORED), run after scene_prelude.

argv: TAM path, output folder, width in px. Two tori without a UV map seen from above, one the Mirror
modifier's copy of the other, subdivided once: first drawn as they are (patches made on the evaluated
mesh), then with an Armature modifier added (a stack that may move the mesh: the box projection), last
the right one alone without modifiers (patches made on the base mesh).
"""

from typing import TYPE_CHECKING

from mathutils import Matrix

if TYPE_CHECKING:
    from ..child import bpy, emit
    from ..scene_prelude import add_camera, add_sun, load_tam, math, render_png, setup_render, sys

tam_path, out, res = sys.argv[1], sys.argv[2], int(sys.argv[3])
setup_render(res=res, res_y=res // 2)
tam = load_tam(tam_path)
add_camera(location=(0, 0, 5), ortho=5.0)
add_sun(theta=math.radians(50), phi=math.radians(30))
bpy.ops.mesh.primitive_torus_add(major_radius=0.8, minor_radius=0.3, major_segments=64, minor_segments=24)
torus = bpy.context.object
bpy.ops.object.shade_smooth()
mesh = torus.data
mesh.uv_layers.remove(mesh.uv_layers[0])
mesh.transform(Matrix.Translation((1.2, 0.0, 0.0)))
torus.modifiers.new("mirror", "MIRROR")
subsurf = torus.modifiers.new("subsurf", "SUBSURF")
subsurf.levels = subsurf.render_levels = 1
torus.tam_hatching.tam = tam
torus.tam_hatching.stroke_scale = 4.0
attributes = sorted(a.name for a in mesh.attributes)
r = {}
print("-- mirrored", flush=True)
r["mirrored"] = render_png(f"{out}/mirrored.png")
r["again"] = render_png(f"{out}/again.png")
r["unchanged"] = sorted(a.name for a in mesh.attributes) == attributes and len(mesh.uv_layers) == 0
armature = torus.modifiers.new("armature", "ARMATURE")
print("-- moving", flush=True)
r["moving"] = render_png(f"{out}/moving.png")
torus.modifiers.remove(armature)
torus.modifiers.remove(torus.modifiers["mirror"])
torus.modifiers.remove(torus.modifiers["subsurf"])
print("-- plain", flush=True)
r["plain"] = render_png(f"{out}/plain.png")  # one torus, no modifiers: patches made on the base mesh
emit(r)
