"""The TAM_HATCHING engine through Blender's render pipeline: real headless renders, real pixels.

Stills and animations, farm determinism (a frame alone equals the same frame of a full run), the TAM
travelling inside the .blend, cameras (orthographic, shift, resolution %), depth between objects,
instances, no UVs / no lights / no camera / empty meshes, extreme resolutions, colour TAMs, per-pixel
modulation, shadows, paper colour and transparency.
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from helpers.blender import run_bpy
from helpers.render_scene import SCENE_PRELUDE, darkness, read_png, tam_file

pytestmark = pytest.mark.blender

SUZANNE = (
    SCENE_PRELUDE
    + r"""
out = sys.argv[1]
setup_render(res=160, tones=16, size=64, levels=2)  # the built-in default TAM, small: quick to generate
bpy.ops.mesh.primitive_monkey_add(size=2)
ob = bpy.context.object
ob.modifiers.new("subsurf", "SUBSURF").render_levels = 1
bpy.ops.object.shade_smooth()
add_camera(location=(0, -5.5, 0.3), rotation=(math.radians(87), 0, 0))
aim_sun(add_sun(), (0.5, 1.0, -0.6))
scene.tam_hatching.use_shadows = True
res = {}
for scheme in ("VOLUME", "THRESHOLD", "BLEND6"):
    ob.tam_hatching.scheme = scheme
    res[scheme] = render_png(f"{out}/suzanne_{scheme}.png")
ob.tam_hatching.scheme = "VOLUME"
ob.tam_hatching.lighting = "VERTEX"
gouraud = render_png(f"{out}/suzanne_vertex_lighting.png")
emit({"files": res, "gouraud": gouraud, "version": bpy.app.version_string})
"""
)


@pytest.mark.slow
@pytest.mark.smoke
def test_suzanne_all_schemes(tmp_path, blender_user_dirs):
    """Suzanne with the scene's default TAM in the three schemes (also run on bpy 4.5)."""
    run = run_bpy(SUZANNE, args=[str(tmp_path)], user_dirs=blender_user_dirs)
    print("bpy", run.result["version"])
    images = {}
    for scheme, path in run.result["files"].items():
        img = read_png(path)
        assert img.shape == (160, 160, 4)
        assert np.array_equal(img[..., 0], img[..., 1]) and np.array_equal(img[..., 1], img[..., 2])
        assert (img[:8, :8, :3] == 255).all()  # paper around the object, exactly
        d = darkness(path)
        on = d > 0.0
        assert 0.05 < on.mean() < 0.8  # the head covers part of the frame
        assert d.max() > 0.7 and np.percentile(d[on], 10) < 0.3  # ink and light both present
        images[scheme] = d
    assert not np.array_equal(images["VOLUME"], images["THRESHOLD"])
    assert not np.array_equal(images["VOLUME"], images["BLEND6"])
    # Per-vertex (Gouraud) tone: a different image with about the same tone on a finely tessellated head.
    gouraud = darkness(run.result["gouraud"])
    assert not np.array_equal(gouraud, images["VOLUME"])
    assert abs(gouraud.mean() - images["VOLUME"].mean()) < 0.03


ANIMATION_SAVE = (
    SCENE_PRELUDE
    + r"""
tam_path, blend, out = sys.argv[1], sys.argv[2], sys.argv[3]
setup_render(res=96)
tam = load_tam(tam_path, "anim")
bpy.ops.mesh.primitive_uv_sphere_add(segments=24, ring_count=12)
ob = bpy.context.object
ob.tam_hatching.tam = tam
ob.tam_hatching.stroke_scale = 2.0
for f, x in ((1, -0.6), (4, 0.6)):
    ob.location = (x, 0.0, 0.0)
    ob.rotation_euler = (0.0, 0.0, x)
    ob.keyframe_insert("location", frame=f)
    ob.keyframe_insert("rotation_euler", frame=f)
add_camera(location=(0, -5, 0), rotation=(math.pi / 2, 0, 0))
sun = add_sun()
aim_sun(sun, (0.4, 1.0, -0.5))
scene.tam_hatching.use_shadows = True
scene.frame_start, scene.frame_end = 1, 4
scene.render.filepath = out + "/full_"
bpy.ops.wm.save_as_mainfile(filepath=blend)
bpy.ops.render.render(animation=True)
emit(sorted(os.listdir(out)))
"""
)

ANIMATION_ONE_FRAME = r"""
import sys
import tam_hatching
from tam_hatching.assets import datablocks as tam_assets
tam_hatching.register()
blend, out = sys.argv[1], sys.argv[2]
bpy.ops.wm.open_mainfile(filepath=blend)
scene = bpy.context.scene
scene.frame_set(3)
scene.render.filepath = out + "/alone_3.png"
bpy.ops.render.render(write_still=True)
tam = tam_assets.get_tam_for_object(bpy.data.objects["Sphere"])
emit({"sizes": list(tam.sizes), "tones": len(tam.tones), "carriers": [b.name for b in tam_assets.all_tams()]})
"""


@pytest.mark.slow
def test_animation_and_farm_determinism(tmp_path, tmp_path_factory, blender_user_dirs):
    tam = tam_file(tmp_path_factory)
    blend = tmp_path / "anim.blend"
    out = tmp_path / "frames"
    out.mkdir()
    code = "import os\n" + ANIMATION_SAVE
    run = run_bpy(code, args=[str(tam), str(blend), str(out)], user_dirs=blender_user_dirs)
    assert run.result == [f"full_{f:04d}.png" for f in range(1, 5)]
    frames = [read_png(out / f"full_{f:04d}.png") for f in range(1, 5)]
    for a, b in itertools.pairwise(frames):
        assert not np.array_equal(a, b)  # the sphere moves

    # A new process that knows only the .blend renders frame 3 alone: identical pixels, and the TAM
    # came out of the file.
    run = run_bpy(ANIMATION_ONE_FRAME, args=[str(blend), str(out)], user_dirs=blender_user_dirs)
    assert run.result["sizes"] == [128, 64, 32] and run.result["tones"] == 63
    assert "anim" in run.result["carriers"]
    alone = read_png(out / "alone_3.png")
    assert np.array_equal(alone, frames[2])


EDGE_CASES = (
    SCENE_PRELUDE
    + r"""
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
"""
)


@pytest.mark.slow
def test_edge_cases(tmp_path, blender_user_dirs):
    run = run_bpy(EDGE_CASES, args=[str(tmp_path)], user_dirs=blender_user_dirs)
    r = run.result
    assert "camera" in r["no_camera"].lower()
    assert darkness(r["no_lights"]).max() == 0.0  # facing the headlight: paper
    tilted = darkness(r["no_lights_tilted"])
    assert 0.3 < tilted[tilted > 0].mean() < 0.7  # 1 - cos 60 = 0.5
    no_uv = darkness(r["no_uvs"])
    assert no_uv.max() > 0.5 and (no_uv > 0).mean() > 0.2
    assert np.array_equal(darkness(r["empty"]), no_uv)  # empty meshes add nothing
    assert read_png(r["one_pixel"]).shape[:2] == (1, 1)
    huge = read_png(r["huge"])
    assert huge.shape[:2] == (4096, 4096) and huge[..., :3].min() < 100


CAMERAS = (
    SCENE_PRELUDE
    + r"""
out = sys.argv[1]
setup_render(res=120, res_y=80, tones=16, size=64, levels=2)
# A dark square (tone offset 1) at the origin, seen from above.
sq = add_plane(size=0.5)
sq.tam_hatching.tone_offset = 1.0
cam = add_camera(location=(0, 0, 5), ortho=4.0)
add_sun()
res = {}
res["ortho"] = render_png(f"{out}/ortho.png")
cam.data.shift_x = 0.25
res["ortho_shift"] = render_png(f"{out}/ortho_shift.png")
cam.data.type = "PERSP"
cam.data.shift_x = 0.0
res["persp"] = render_png(f"{out}/persp.png")
cam.data.shift_y = -0.2
res["persp_shift"] = render_png(f"{out}/persp_shift.png")
scene.render.resolution_percentage = 50
res["half"] = render_png(f"{out}/half.png")
emit(res)
"""
)


def _centroid(path) -> tuple[float, float]:
    d = darkness(path)
    ys, xs = np.nonzero(d > 0.2)
    return float(xs.mean()), float(ys.mean())


def test_cameras(tmp_path, blender_user_dirs):
    r = run_bpy(CAMERAS, args=[str(tmp_path)], user_dirs=blender_user_dirs).result
    x, y = _centroid(r["ortho"])
    assert abs(x - 59.5) < 1.5 and abs(y - 39.5) < 1.5
    # Ortho scale 4 over 120 px: the 0.5-wide square spans 15 px.
    cols = np.nonzero((darkness(r["ortho"]) > 0.2).any(axis=0))[0]
    assert 13 <= len(cols) <= 17
    # Shift 0.25 of the larger dimension moves the view right: the square moves 30 px left.
    xs, ys = _centroid(r["ortho_shift"])
    assert abs(xs - (59.5 - 30.0)) < 1.5 and abs(ys - y) < 1.0
    xp, yp = _centroid(r["persp"])
    assert abs(xp - 59.5) < 1.5 and abs(yp - 39.5) < 1.5
    # Shift y -0.2 (of the larger dimension, 120 px) moves the view down: the square 24 px up (row 0 top).
    xq, yq = _centroid(r["persp_shift"])
    assert abs(yq - (39.5 - 24.0)) < 1.5 and abs(xq - xp) < 1.0
    assert read_png(r["half"]).shape[:2] == (40, 60)


DEPTH_INSTANCES = (
    SCENE_PRELUDE
    + r"""
out = sys.argv[1]
setup_render(res=100, tones=16, size=64, levels=2)
add_camera(location=(0, 0, 10), ortho=10.0)
add_sun()
# A dark square in front of (above) a large white one, drawn first: depth testing must keep it on top.
back = add_plane(size=8.0, location=(0, 0, 0))
back.tam_hatching.ambient = 1.0
front = add_plane(size=2.0, location=(0, 0, 1))
front.tam_hatching.tone_offset = 1.0
res = {"depth": render_png(f"{out}/depth.png")}
front.location.z = -1.0  # now behind: hidden
res["hidden"] = render_png(f"{out}/hidden.png")
bpy.data.objects.remove(back)
# Instances: an array modifier (3 copies, 3 units apart) and a collection instance 3 units up.
front.location = (-3.0, 0.0, 0.0)
arr = front.modifiers.new("array", "ARRAY")
arr.count = 3
arr.relative_offset_displace = (1.5, 0.0, 0.0)
coll = bpy.data.collections.new("inst")
coll.objects.link(front)
inst = bpy.data.objects.new("instance", None)
inst.instance_type = "COLLECTION"
inst.instance_collection = coll
inst.location = (0.0, 3.0, 0.0)
scene.collection.objects.link(inst)
res["instances"] = render_png(f"{out}/instances.png")
emit(res)
"""
)


def test_depth_and_instances(tmp_path, blender_user_dirs):
    r = run_bpy(DEPTH_INSTANCES, args=[str(tmp_path)], user_dirs=blender_user_dirs).result
    d = darkness(r["depth"])
    assert d[45:55, 45:55].mean() > 0.8  # the front square
    assert d[15:25, 15:25].max() == 0.0  # the white back plane (ambient 1)
    assert darkness(r["hidden"])[45:55, 45:55].max() == 0.0
    inst = darkness(r["instances"]) > 0.5
    # 3 squares of 20 px in a row at y = 0 and again at y = +3 (rows 15..35 from the top)
    centres = [20, 50, 80]
    for cx in centres:
        assert inst[47:53, cx - 3 : cx + 3].mean() > 0.8, cx
        assert inst[17:23, cx - 3 : cx + 3].mean() > 0.8, cx
    assert inst[5:10, :].mean() < 0.05


LOOKS = (
    SCENE_PRELUDE
    + r"""
tam_path, color_tam_path, out = sys.argv[1], sys.argv[2], sys.argv[3]
setup_render(res=96)
res = {}
add_camera(location=(0, 0, 3), ortho=2.0)
sun = add_sun(theta=math.acos(0.5))  # darkness 0.5
plane = add_plane(size=2.0, tam=load_tam(color_tam_path, "colour"), scale=2.0)
res["colour"] = render_png(f"{out}/colour.png")

# Paper colour and a transparent film.
plane.tam_hatching.tam = load_tam(tam_path)
scene.tam_hatching.paper_color = (1.0, 0.8, 0.6)
plane.scale = (0.5, 0.5, 1.0)
res["paper"] = render_png(f"{out}/paper.png")
scene.render.film_transparent = True
res["transparent"] = render_png(f"{out}/transparent.png")
scene.render.film_transparent = False
scene.tam_hatching.paper_color = (1.0, 1.0, 1.0)
plane.scale = (1.0, 1.0, 1.0)

# Threshold scheme with a modulation image: left half black, right half white.
img = bpy.data.images.new("mod", 8, 8)
px = np.ones((8, 8, 4), np.float32)
px[:, :4, :3] = 0.0
img.pixels.foreach_set(px.ravel())
plane.tam_hatching.scheme = "THRESHOLD"
sun.rotation_euler = (math.acos(0.75), 0.0, 0.0)  # darkness 0.25
res["unmodulated"] = render_png(f"{out}/unmodulated.png")
plane.tam_hatching.modulation_image = img
plane.tam_hatching.modulation_strength = 0.5
res["modulated"] = render_png(f"{out}/modulated.png")

# Shadows: a small plane hovering over the lit one; the sun casts its shadow 0.25 units toward +x.
plane.tam_hatching.modulation_image = None
plane.tam_hatching.scheme = "VOLUME"
aim_sun(sun, (0.5, 0.0, -1.0))
add_plane(size=0.6, location=(0.0, 0.0, 0.5)).tam_hatching.ambient = 1.0
scene.tam_hatching.use_shadows = True
res["shadow"] = render_png(f"{out}/shadow.png")
scene.tam_hatching.use_shadows = False
res["no_shadow"] = render_png(f"{out}/no_shadow.png")
emit(res)
"""
)


@pytest.mark.slow
def test_looks(tmp_path, tmp_path_factory, blender_user_dirs):
    grey = tam_file(tmp_path_factory)
    colour = tam_file(tmp_path_factory, tones=32, palette="#1b3a6b,#b5452b")
    r = run_bpy(LOOKS, args=[str(grey), str(colour), str(tmp_path)], user_dirs=blender_user_dirs).result

    c = read_png(r["colour"])[..., :3].astype(int)
    assert np.abs(c[..., 0] - c[..., 2]).max() > 40  # coloured strokes, not grey

    paper = read_png(r["paper"])
    assert tuple(paper[2, 2, :3]) == (255, 204, 153)  # 255 * (1, 0.8, 0.6)
    transparent = read_png(r["transparent"])
    assert transparent[2, 2, 3] == 0 and transparent[48, 48, 3] == 255

    plain, mod = darkness(r["unmodulated"]), darkness(r["modulated"])
    left, right = np.s_[:, 8:40], np.s_[:, 56:88]
    assert abs(plain[left].mean() - plain[right].mean()) < 0.05
    # Image black on the left: the light there is halved (strength 0.5), darkness 1 - 0.75 * 0.5.
    assert abs(mod[left].mean() - 0.625) < 0.05
    assert abs(mod[right].mean() - plain[right].mean()) < 0.02

    lit, shadowed = darkness(r["no_shadow"]), darkness(r["shadow"])
    strip = np.s_[36:60, 64:72]  # beside the small plane (x 0.3..0.55): in its shadow
    away = np.s_[4:20, 4:40]
    expected = 1.0 - 1.0 / np.sqrt(1.25)  # lit at cos = 1 / |(0.5, 0, -1)|
    assert abs(lit[strip].mean() - expected) < 0.05
    assert shadowed[strip].mean() > 0.9
    assert abs(shadowed[away].mean() - lit[away].mean()) < 0.01


LINES = (
    SCENE_PRELUDE
    + r"""
out = sys.argv[1]
setup_render(res=96, tones=16, size=64, levels=2)
bpy.ops.mesh.primitive_cube_add(size=1.0)
cube = bpy.context.object
cube.rotation_euler = (math.radians(35), 0.0, math.radians(45))  # two faces in view, a crease between
cube.tam_hatching.ambient = 1.0  # paper everywhere: only lines can ink
add_camera(location=(0, 0, 5), ortho=2.5)
add_sun()
s = scene.tam_hatching
res = {"off": render_png(f"{out}/off.png")}
s.use_lines = True
s.line_width = 2.0
s.use_creases = False
res["silhouette"] = render_png(f"{out}/silhouette.png")
s.use_creases = True
res["creases"] = render_png(f"{out}/creases.png")
s.line_color = (1.0, 0.0, 0.0)
res["red"] = render_png(f"{out}/red.png")
emit(res)
"""
)


@pytest.mark.slow
def test_lines(tmp_path, blender_user_dirs):
    r = run_bpy(LINES, args=[str(tmp_path)], user_dirs=blender_user_dirs).result
    assert darkness(r["off"]).max() == 0.0
    sil, cre = darkness(r["silhouette"]) > 0.5, darkness(r["creases"]) > 0.5
    assert sil.sum() > 100  # the outline
    assert not sil[40:56, 40:56].any()  # the centre corner is inside the outline
    assert cre.sum() > sil.sum() + 40 and cre[40:56, 40:56].any()  # the crease crosses the middle
    red = read_png(r["red"])[..., :3].astype(int)
    assert ((red[..., 0] == 255) & (red[..., 1] < 60)).sum() > 100


# A plane filling the frame under a sun straight above (full light), modulated by stripes of 130 cycles
# across the image, 8 texels each: about one per pixel on screen. Sampled at full resolution they alias
# into two broad dark and light bands across the frame; filtered (mip levels picked from the UV
# derivatives) they read as their mean, like a flat image of that luminance.
MIP_STRIPES = (
    SCENE_PRELUDE
    + r"""
out = sys.argv[1]
setup_render(res=128)
plane = add_plane(size=2.0, tam=load_tam(sys.argv[2]), scale=4.0)
add_camera(location=(0.0, 0.0, 4.0), ortho=2.0)
add_sun()
u = (np.arange(1024) + 0.5) / 1024
stripes = np.where(np.sin(2 * np.pi * 130 * u) > 0, 1.0, 0.0)
res = {}
for name, lum in (("stripes", stripes), ("flat", np.full(1024, stripes.mean()))):
    img = bpy.data.images.new(name, 1024, 16)
    img.colorspace_settings.name = "Non-Color"  # pixel values are the luminance
    px = np.ones((16, 1024, 4), np.float32)
    px[..., :3] = lum[None, :, None]
    img.pixels.foreach_set(px.ravel())
    plane.tam_hatching.modulation_image = img
    res[name] = render_png(f"{out}/mod_{name}.png")
emit(res)
"""
)


def test_a_modulation_image_small_on_screen_is_filtered(tmp_path, tmp_path_factory, blender_user_dirs):
    tam = tam_file(tmp_path_factory)
    r = run_bpy(MIP_STRIPES, args=[str(tmp_path), str(tam)], user_dirs=blender_user_dirs).result
    stripes, flat = darkness(r["stripes"]), darkness(r["flat"])
    # Tone in 16-pixel-wide columns: hatching averages out, the 64-pixel aliasing bands would not.
    bands = stripes.reshape(128, 8, 16).mean(axis=(0, 2))
    flat_bands = flat.reshape(128, 8, 16).mean(axis=(0, 2))
    assert abs(stripes.mean() - flat.mean()) < 0.03, (stripes.mean(), flat.mean())
    assert np.abs(bands - flat_bands).max() < 0.06, (bands, flat_bands)
