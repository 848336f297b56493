"""Blender snippet of tests/render/test_lapped_on_render.py (CUBE), run after scene_prelude."""

from typing import TYPE_CHECKING

from bpy_extras.object_utils import world_to_camera_view
from mathutils import Vector

from tam_hatching.render import unwrap

if TYPE_CHECKING:
    from ..child import bpy, emit
    from ..scene_prelude import (
        add_camera,
        add_sun,
        aim_sun,
        load_tam,
        math,
        pipeline,
        render_png,
        scene,
        setup_render,
        sys,
    )

tam_path, out, res = sys.argv[1], sys.argv[2], int(sys.argv[3])
setup_render(res=res)
tam = load_tam(tam_path)
cam = add_camera(location=(6.0, -6.0, 5.0), rotation=(math.radians(60), 0, math.radians(45)), ortho=4.2)
aim_sun(add_sun(), (-0.3, 0.6, -0.75))  # the three faces seen, each its own mid tone
bpy.ops.mesh.primitive_cube_add(size=2.0)
cube = bpy.context.object
cube.data.uv_layers.remove(cube.data.uv_layers[0])
cube.tam_hatching.tam = tam
cube.tam_hatching.stroke_scale = 2.0
bpy.context.view_layer.update()
faces = []  # each face the camera sees, as its corners in pixels (x right, y down)
for poly in cube.data.polygons:
    if poly.normal.dot(Vector(cam.location).normalized()) > 0.2:
        world = [cube.matrix_world @ cube.data.vertices[i].co for i in poly.vertices]
        pts = [world_to_camera_view(scene, cam, w) for w in world]
        faces.append([[p.x * res, (1.0 - p.y) * res] for p in pts])
r = {"faces": faces, "cut": render_png(f"{out}/cut.png")}
unwrap.CREASE_ANGLE = math.pi  # the control: patches wrap over the edges, as before they were cut there
pipeline._RENDER_ARRAYS.clear()  # the frames' arrays keep their patches
r["wrapped"] = render_png(f"{out}/wrapped.png")
emit(r)
