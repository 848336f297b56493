"""Scenes for tests/render/test_octaves.py (run after SCENE_PRELUDE): planes seen at footprints below,
inside and beyond the test TAM's levels, a floor under a sphere, a close-up, broken UV maps.

argv: TAM path, output folder.  Emits {name: png path}.
"""

import math
import sys
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from .child import bpy, emit
    from .scene_prelude import (
        add_camera,
        add_plane,
        add_sun,
        load_tam,
        render_png,
        scene,
        setup_render,
    )

tam_path, out = sys.argv[1], sys.argv[2]
files = {}

# The plane: 100 m with one UV square, 50 tiles across it, under an orthographic camera 160 px wide.
# The test TAM's finest level is 128 texels, so the finest level has 0.4 x ortho_scale texels per pixel:
# its level of detail is log2(0.4 s); the levels cover 0 to 2.
RES = 160
TEXELS_PER_SCALE = 128 * 50 / 100 / RES
DARK = 0.35  # the plane's darkness under the simple N.L tone: 1 - cos(theta)

setup_render(res=RES)
tam = load_tam(tam_path)
plane = add_plane(size=100.0, tam=tam, scheme="VOLUME", scale=50.0)
cam = add_camera(location=(0.3, 0.7, 10.0), ortho=1.0)
add_sun(theta=math.acos(1.0 - DARK))


def at_lod(lod):
    cam.data.ortho_scale = 2.0**lod / TEXELS_PER_SCALE


for i in range(16):  # 16 footprints over 256x: level of detail -4 to 4
    lod = -4.0 + 8.0 * i / 15.0
    at_lod(lod)
    files[f"lod{lod:+.3f}"] = render_png(f"{out}/lod{i}.png")

for lod in (-3.0, -1.0, 3.5):  # the levels alone (World stroke size): magnified, octave 0 at -1, minified
    scene.tam_hatching.stroke_size = "WORLD"
    at_lod(lod)
    files[f"world{lod:+.3f}"] = render_png(f"{out}/world{lod}.png")
scene.tam_hatching.stroke_size = "RELATIVE"

# Pairs 1 % apart where the octaves switch (-1), blend (-1.5), begin (0), end the levels (2), beyond (3),
# and inside the levels (1, a level blend).
for lod in (-1.0, -1.5, 0.0, 1.0, 2.0, 3.0):
    for k, f in enumerate((1.0, 1.01)):
        at_lod(lod + math.log2(f))
        files[f"pair{lod:+.1f}_{k}"] = render_png(f"{out}/pair{lod}_{k}.png")

# The threshold scheme at the octave blend weights 0, 0.25, 0.5, 0.75, 1 (octaves 1 and 2: level of detail
# -1 to -2), drawn four times their texels' size (a level bias of 2) so that both are cut solid.
plane.tam_hatching.scheme = "THRESHOLD"
plane.tam_hatching.lod_bias = 2.0
for w in (0.0, 0.25, 0.5, 0.75, 1.0):
    at_lod(-3.0 - w)  # the footprint without the bias
    files[f"threshold{w:.2f}"] = render_png(f"{out}/threshold{w}.png")
plane.tam_hatching.scheme = "VOLUME"
plane.tam_hatching.lod_bias = 0.0

# A close-up that fills the frame: a perspective camera 5 cm above the plane.
cam.data.type = "PERSP"
cam.data.clip_start = 0.001
cam.location = (0.3, 0.7, 0.05)
files["closeup"] = render_png(f"{out}/closeup.png")
scene.tam_hatching.stroke_size = "WORLD"
files["closeup_world"] = render_png(f"{out}/closeup_world.png")
scene.tam_hatching.stroke_size = "RELATIVE"
bpy.data.objects.remove(plane)

# A 12 m floor with one UV square under a 1 m sphere (the primitives' own UVs), seen in perspective.
setup_render(res=320, res_y=240)
floor = add_plane(size=12.0, tam=tam, scale=1.0)
bpy.ops.mesh.primitive_uv_sphere_add(radius=1.0, location=(0.0, 0.0, 1.0))
sphere = bpy.context.object
sphere.tam_hatching.tam = tam
bpy.ops.object.shade_smooth()
cam.location, cam.rotation_euler = (0.0, -7.0, 2.5), (math.radians(75), 0.0, 0.0)
for size in ("RELATIVE", "WORLD"):
    scene.tam_hatching.stroke_size = size
    files[f"floor_{size}"] = render_png(f"{out}/floor_{size}.png")
scene.tam_hatching.stroke_size = "RELATIVE"
scene.render.film_transparent = True
floor.hide_render = True
files["sphere_alone"] = render_png(f"{out}/sphere_alone.png")
floor.hide_render = False
sphere.hide_render = True
files["floor_alone"] = render_png(f"{out}/floor_alone.png")
scene.render.film_transparent = False
bpy.data.objects.remove(floor)
bpy.data.objects.remove(sphere)

# Broken UV maps on a lit plane (darkness DARK), seen from above: NaN and huge coordinates, faces of zero
# area in UV and in space, a face seen exactly edge-on.
setup_render(res=128)
cam.data.type, cam.data.ortho_scale = "ORTHO", 4.0
cam.location, cam.rotation_euler = (0.0, 0.0, 5.0), (0.0, 0.0, 0.0)
grid = 4
verts = [
    (x - 2.0 + 0.5 * (x == 2 and y == 2), y - 2.0, 0.0) for y in range(grid + 1) for x in range(grid + 1)
]
faces: list[tuple[int, ...]] = [
    (y * 5 + x, y * 5 + x + 1, (y + 1) * 5 + x + 1, (y + 1) * 5 + x) for y in range(grid) for x in range(grid)
]
verts += [
    (0.5, 0.5, 0.0),
    (0.5, 0.5, 0.0),
    (0.5, 0.5, 0.0),
    (1.5, 1.5, 0.0),
    (1.5, 1.5, 1.0),
    (1.5, 1.5, 2.0),
]
faces += [(25, 26, 27), (28, 29, 30)]  # a point, and a face edge-on to the camera
mesh = bpy.data.meshes.new("broken")
mesh.from_pydata(verts, [], faces)
uv = mesh.uv_layers.new(name="UVMap")
bad = [float("nan"), 1e20, -1e30, float("inf")]
for i, loop in enumerate(uv.data):
    loop.uv = (bad[i % 4], 0.25 * i) if i % 3 == 0 else ((0.5, 0.5) if i % 3 == 1 else (0.1 * i, 1e6))
broken = bpy.data.objects.new("broken", mesh)
scene.collection.objects.link(broken)
broken.tam_hatching.tam = tam
files["broken_uvs"] = render_png(f"{out}/broken_uvs.png")
emit(files)
emit(files)
