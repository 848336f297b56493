"""A sun's shadow map is sized to what the camera needs (pipeline.sun_shadow_size): the next power of two
that keeps a texel no larger than a pixel on the nearest receiver, at most the scene's Shadow Map Size.
Measured on real renders: a far camera gets a smaller map, whose frame differs from the full-size map's
only on a few pixels at the shadow's edges; a near camera keeps the full size.
"""

from __future__ import annotations

import numpy as np
import pytest

from helpers.blender import run_bpy
from helpers.render_scene import SCENE_PRELUDE, read_png, tam_file

pytestmark = pytest.mark.blender

RES = 128

SIZES = (
    SCENE_PRELUDE
    + r"""
tam_path, out, res = sys.argv[1], sys.argv[2], int(sys.argv[3])
setup_render(res=res)
tam = load_tam(tam_path, "sizes")
floor = add_plane(size=6.0, tam=tam, scale=2.0)
bpy.ops.mesh.primitive_cube_add(size=1.0, location=(0.0, 0.0, 0.8))
bpy.context.object.tam_hatching.tam = tam
cam = add_camera(location=(0, -6.0, 4.0), rotation=(math.radians(56), 0, 0))
aim_sun(add_sun(), (0.5, 0.6, -1.0))
scene.tam_hatching.use_shadows = True
scene.tam_hatching.shadow_size = 4096
full_size = pipeline.sun_shadow_size
result = {}
for name, scale in (("far", 1.0), ("near", 0.5)):
    cam.location = (0.0, -6.0 * scale, 4.0 * scale)
    bpy.context.view_layer.update()
    dg = bpy.context.evaluated_depsgraph_get()
    items = pipeline.collect_items(dg)
    lo, hi = pipeline.world_bounds(items)
    screen = (pipeline.camera_view(dg, cam, res, res), res, res)
    size = pipeline.sun_shadow_size(4096, (lo, hi), screen)
    # The nearest point of the bounds, and a pixel's width there (50 mm lens on a 36 mm sensor).
    box = [(a, b, c, 1.0) for a in (lo[0], hi[0]) for b in (lo[1], hi[1]) for c in (lo[2], hi[2])]
    corners = np.array(box)
    depth = float(-(corners @ np.asarray(cam.matrix_world.inverted()).T)[:, 2].max())
    pixel = depth * 36.0 / 50.0 / res
    texel = float(np.linalg.norm(hi - lo)) / size  # the map spans the bounds' diagonal
    result[name] = {"depth": depth, "size": size, "texel": texel, "pixel": pixel}
    render_png(f"{out}/{name}.png")
    pipeline.sun_shadow_size = lambda size, bounds, screen: size  # the Shadow Map Size as it is
    render_png(f"{out}/{name}_full.png")
    pipeline.sun_shadow_size = full_size
emit(result)
"""
)


def test_sun_maps_are_sized_to_the_camera(tmp_path, tmp_path_factory, blender_user_dirs):
    tam = tam_file(tmp_path_factory)
    r = run_bpy(SIZES, args=[str(tam), str(tmp_path), str(RES)], user_dirs=blender_user_dirs).result
    print(r)
    far, near = r["far"], r["near"]
    # A texel is no larger than a pixel on the nearest receiver, and no smaller than half of one.
    assert far["size"] < 4096 and 0.5 * far["pixel"] < far["texel"] <= far["pixel"]
    assert near["size"] > far["size"]
    for name in ("far", "near"):
        img = read_png(tmp_path / f"{name}.png").astype(int)
        full = read_png(tmp_path / f"{name}_full.png").astype(int)
        differ = np.abs(img - full).max(axis=-1) > 0
        print(name, int(differ.sum()), "pixels differ")
        assert (255 - img[..., :3]).mean() > 10  # hatched, not blank
        assert differ.mean() < 0.01  # a few pixels on the shadow's edges
    assert not np.array_equal(read_png(tmp_path / "far.png"), read_png(tmp_path / "far_full.png"))
