"""Blender snippet of tests/render/test_pipeline.py (EDGE_CASES), run after scene_prelude."""

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from ..child import bpy, emit
    from ..scene_prelude import (
        add_camera,
        add_sun,
        aim_sun,
        math,
        render_png,
        scene,
        setup_render,
        sys,
    )

out = sys.argv[1]
setup_render(res=64, tones=16, size=64, levels=2)
report = {}

# No camera: a clear error.
bpy.ops.mesh.primitive_plane_add()
try:
    bpy.ops.render.render(write_still=False)
    report["no_camera"] = "rendered"
except RuntimeError as e:
    report["no_camera"] = str(e)
add_camera(location=(0, 0, 3))

# No lights: headlight along the view; a plane facing the camera is paper, tilted ones get ink.
report["no_lights"] = render_png(f"{out}/no_lights.png")
bpy.context.object.rotation_euler = (math.radians(60), 0, 0)
report["no_lights_tilted"] = render_png(f"{out}/no_lights_tilted.png")
bpy.data.objects.remove(bpy.context.object)
aim_sun(add_sun(), (0.3, 0.5, -1.0))

# No UV map: box projection from object coordinates.
bpy.ops.mesh.primitive_uv_sphere_add(radius=1.0)
sphere = bpy.context.object
while sphere.data.uv_layers:
    sphere.data.uv_layers.remove(sphere.data.uv_layers[0])
scene.tam_hatching.lapped_on_render = False  # not patches made on render
report["no_uvs"] = render_png(f"{out}/no_uvs.png")

# An empty mesh next to it, and a mesh of loose vertices only.
empty = bpy.data.objects.new("empty_mesh", bpy.data.meshes.new("empty"))
scene.collection.objects.link(empty)
verts = bpy.data.meshes.new("verts")
verts.from_pydata([(0, 0, 0), (1, 0, 0)], [], [])
scene.collection.objects.link(bpy.data.objects.new("verts", verts))
report["empty"] = render_png(f"{out}/empty.png")

# Extreme resolutions.
scene.render.resolution_x = scene.render.resolution_y = 100  # Blender's minimum is 4 pixels: use 1 %
scene.render.resolution_percentage = 1
report["one_pixel"] = render_png(f"{out}/one.png")
scene.render.resolution_percentage = 100
scene.render.resolution_x = scene.render.resolution_y = 4096
report["huge"] = render_png(f"{out}/huge.png")
emit(report)
