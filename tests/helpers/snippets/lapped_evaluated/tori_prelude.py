"""Shared Blender snippet of tests/render/test_lapped_evaluated.py, run after scene_prelude; argv: TAM path,
output folder, width in px. A top view 5 m across (80 px per metre at 400 px) of two tori without a UV map
(major radius 0.8, minor 0.3), `torus` on the right and its Mirror modifier's copy on the left (x = +-1.2
from the object's origin), under one sun.
"""

from typing import TYPE_CHECKING

from mathutils import Matrix

if TYPE_CHECKING:
    from ..child import bpy
    from ..scene_prelude import add_camera, add_sun, load_tam, math, setup_render, sys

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
torus.tam_hatching.tam = tam
torus.tam_hatching.stroke_scale = 4.0
