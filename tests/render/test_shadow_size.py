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
from helpers.snippets import snippet

pytestmark = pytest.mark.blender

RES = 128

SIZES = SCENE_PRELUDE + snippet("shadow_size/sizes")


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
