"""Work the renderer saves never changes pixels: what it keeps from one frame to the next (mesh arrays,
the shadow atlas) never goes stale, and the shader variants without alpha cut draw what the cutting ones do.

One process renders frames 1-5 of an animation in which, one change per frame, an object moves (its
mesh stays), a shape key deforms a mesh (its object stays), the sun turns, then nothing changes.  Each
changed frame must equal the same frame rendered alone by a fresh process (which kept nothing), and the
caches must be used where nothing changed (the floor's arrays, the shadow atlas of a still frame).
"""

from __future__ import annotations

import numpy as np
import pytest

from helpers.blender import run_bpy
from helpers.render_scene import SCENE_PRELUDE, read_png, tam_file

pytestmark = pytest.mark.blender

SCENE = (
    SCENE_PRELUDE
    + r"""
tam_path, blend, out = sys.argv[1], sys.argv[2], sys.argv[3]
setup_render(res=96)
tam = load_tam(tam_path, "caches")
floor = add_plane(size=6.0, tam=tam, scale=2.0)
floor.name = "Floor"
bpy.ops.mesh.primitive_cube_add(size=1.0, location=(-0.8, 0.0, 0.6))
mover = bpy.context.object
mover.name = "Mover"
mover.tam_hatching.tam = tam
for f, x in ((1, -0.8), (2, -0.3)):  # moves between frames 1 and 2, then stays
    mover.location.x = x
    mover.keyframe_insert("location", frame=f)
bpy.ops.mesh.primitive_cube_add(size=1.0, location=(1.0, 0.5, 0.6))
bender = bpy.context.object
bender.name = "Bender"
bender.tam_hatching.tam = tam
bender.shape_key_add(name="Basis")
up = bender.shape_key_add(name="Up")
for v, p in zip(up.data, bender.data.vertices):
    if p.co.z > 0:
        v.co = (p.co.x * 0.4, p.co.y * 0.4, p.co.z + 0.9)  # a spire: top face narrower and higher
for f, value in ((2, 0.0), (3, 1.0)):  # deforms between frames 2 and 3
    up.value = value
    up.keyframe_insert("value", frame=f)
add_camera(location=(0, -6.5, 4.5), rotation=(math.radians(55), 0, 0))
sun = add_sun()
for f, d in ((3, (0.5, 0.6, -1.0)), (4, (-0.6, 0.3, -1.0))):  # turns between frames 3 and 4
    aim_sun(sun, d)
    sun.keyframe_insert("rotation_euler", frame=f)
scene.tam_hatching.use_shadows = True
scene.tam_hatching.shadow_size = 512
scene.frame_start, scene.frame_end = 1, 5
bpy.ops.wm.save_as_mainfile(filepath=blend)

report = {"floor_arrays": [], "shadow_redrawn": []}
last_shadow = None
for f in range(1, 6):
    scene.frame_set(f)
    render_png(f"{out}/run_{f}.png")
    floor_key = [k for k, a in pipeline._RENDER_ARRAYS.items() if len(a.positions) == 4]
    report["floor_arrays"].append(id(pipeline._RENDER_ARRAYS[floor_key[0]]))
    drawn = pipeline._RENDER_DRAWER.shadow_drawn
    report["shadow_redrawn"].append(drawn is not last_shadow)
    last_shadow = drawn
emit(report)
"""
)

ALONE = r"""
import sys
import tam_hatching
tam_hatching.register()
blend, out, frame = sys.argv[1], sys.argv[2], int(sys.argv[3])
bpy.ops.wm.open_mainfile(filepath=blend)
scene = bpy.context.scene
scene.frame_set(frame)
scene.render.filepath = f"{out}/alone_{frame}.png"
bpy.ops.render.render(write_still=True)
emit(frame)
"""


@pytest.mark.slow
def test_kept_arrays_and_shadows_follow_motion_deformation_and_light(
    tmp_path, tmp_path_factory, blender_user_dirs
):
    tam = tam_file(tmp_path_factory)
    blend = tmp_path / "caches.blend"
    run = run_bpy(SCENE, args=[str(tam), str(blend), str(tmp_path)], user_dirs=blender_user_dirs)
    frames = {f: read_png(tmp_path / f"run_{f}.png") for f in range(1, 6)}
    # Every change shows in the pixels (move, deform, light), and the still frame repeats the last.
    for f in (1, 2, 3):
        assert not np.array_equal(frames[f], frames[f + 1]), f"frames {f} and {f + 1} are the same"
    assert np.array_equal(frames[4], frames[5])
    # A fresh process, which kept nothing, renders each changed frame alone: the same pixels.
    for f in (2, 3, 4):
        run_bpy(ALONE, args=[str(blend), str(tmp_path), str(f)], user_dirs=blender_user_dirs)
        alone = read_png(tmp_path / f"alone_{f}.png")
        diff = np.abs(alone.astype(int) - frames[f].astype(int))
        assert diff.max() == 0, f"frame {f}: {int((diff.max(axis=-1) > 0).sum())} pixels differ"
    # The caches were used: the floor's arrays are the same object throughout, and the shadow atlas was
    # drawn on the frames where a caster or the light changed, not on the still frame.
    assert len(set(run.result["floor_arrays"])) == 1
    assert run.result["shadow_redrawn"] == [True, True, True, True, False]


OPAQUE = (
    SCENE_PRELUDE
    + r"""
tam_path, out = sys.argv[1], sys.argv[2]
setup_render(res=96)
tam = load_tam(tam_path, "opaque")
mat = bpy.data.materials.new("m")
compat.use_node_tree(mat)
bsdf = mat.node_tree.nodes["Principled BSDF"]
floor = add_plane(size=6.0, tam=tam, scale=2.0)
bpy.ops.mesh.primitive_monkey_add(size=1.5, location=(0.0, 0.0, 0.8))
bpy.ops.object.shade_smooth()
for ob in (floor, bpy.context.object):
    ob.tam_hatching.tam = tam
    ob.data.materials.append(mat)
add_camera(location=(0, -6.0, 4.0), rotation=(math.radians(58), 0, 0))
aim_sun(add_sun(), (0.5, 0.6, -1.0))
scene.tam_hatching.use_shadows = True
scene.tam_hatching.shadow_size = 512
# Alpha 1 draws with the shaders' opaque variants; alpha 0.99 with the cutting ones, which cut nothing at
# 0.99 (the 4x4 dither's highest threshold is 15.5 / 16).
for name, alpha in (("opaque", 1.0), ("cutting", 0.99)):
    bsdf.inputs["Alpha"].default_value = alpha
    render_png(f"{out}/{name}.png")
from tam_hatching.render import shaders
emit({
    "hatch": sorted(k[4] for k in shaders._SHADERS),  # (scheme, levels, alpha image, modulation, opaque, ...)
    "depth": sorted(k[1] for k in shaders._DEPTH_SHADERS),
})
"""
)


def test_the_opaque_shader_variants_draw_what_the_cutting_ones_draw(
    tmp_path, tmp_path_factory, blender_user_dirs
):
    tam = tam_file(tmp_path_factory)
    run = run_bpy(OPAQUE, args=[str(tam), str(tmp_path)], user_dirs=blender_user_dirs)
    assert run.result == {"hatch": [False, True], "depth": [False, True]}  # both kinds were drawn with
    opaque, cutting = (read_png(tmp_path / f"{n}.png") for n in ("opaque", "cutting"))
    assert (opaque[..., :3] < 128).mean() > 0.05  # hatching and shadow to compare
    assert np.array_equal(opaque, cutting)
