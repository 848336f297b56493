"""Shared Blender snippet of the deformation tests (helpers/form.py RIGGED_TUBE), run after scene_prelude;
argv: TAM path, output folder, size in px, helpers/form.py tube_file's file.  An orthographic front view of
100 px per metre and a tube `cyl` (radius 0.5, height 2, no UV map, its x from -0.65 to 0.35 m) bound with
weight 1 to a bone (scene_prelude.add_bone_rig; pose bone `pose`), with a shape key `key` that moves it
0.3 m along x (value 0).
"""

import json
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from ..child import bpy
    from ..scene_prelude import add_bone_rig, add_camera, add_sun, load_tam, math, scene, setup_render, sys

tam_path, out, res = sys.argv[1], sys.argv[2], int(sys.argv[3])
tube = json.loads(Path(sys.argv[4]).read_text())
setup_render(res=res)
tam = load_tam(tam_path)
add_camera(location=(0, -5, 0), rotation=(math.pi / 2, 0, 0), ortho=res / 100.0)  # 100 px per metre
add_sun(theta=math.radians(60), phi=math.radians(-40))
mesh = bpy.data.meshes.new("tube")
mesh.from_pydata([tuple(p) for p in tube["positions"]], [], [tuple(t) for t in tube["triangles"]])
mesh.shade_smooth()
cyl = bpy.data.objects.new("tube", mesh)
scene.collection.objects.link(cyl)
cyl.location.x = -0.15
cyl.tam_hatching.tam = tam
cyl.tam_hatching.stroke_scale = 2.0
pose = add_bone_rig(cyl)
cyl.shape_key_add(name="Basis")
key = cyl.shape_key_add(name="moved")
for point in key.data:
    point.co.x += 0.3
key.value = 0.0
