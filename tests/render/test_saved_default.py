"""A hatched scene's default TAM is saved in the .blend, so a render process never generates it.

One process builds a scene whose objects have no TAM of their own, renders it and saves it; another, with
an empty TAM cache (as a fresh farm node has), opens the file and renders the same pixels without generating
anything.  Saving a scene another engine renders adds nothing; a changed default replaces the saved one.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from helpers.blender import UserDirs, run_bpy
from helpers.render_scene import read_png

pytestmark = pytest.mark.blender

PRELUDE = r"""
import sys
import tam_hatching
from tam_hatching.assets import datablocks as assets

tam_hatching.register()
out = sys.argv[1]


def carriers():
    return sorted((ng.name, ng.get(assets.DEFAULT_KEY, "")) for ng in bpy.data.node_groups)


def render(path):
    sc = bpy.context.scene
    sc.render.filepath = path
    bpy.ops.render.render(write_still=True)
"""

MAKE = (
    PRELUDE
    + r"""
bpy.ops.wm.read_homefile(use_empty=True)
sc = bpy.context.scene
res = {}
bpy.ops.mesh.primitive_uv_sphere_add(radius=1.0)
sun = bpy.data.objects.new("Sun", bpy.data.lights.new("Sun", "SUN"))
sc.collection.objects.link(sun)
sun.rotation_euler = (0.6, 0.2, 0.0)
cam = bpy.data.objects.new("Cam", bpy.data.cameras.new("Cam"))
sc.collection.objects.link(cam)
sc.camera = cam
cam.location, cam.rotation_euler = (0.0, -5.0, 0.0), (1.5708, 0.0, 0.0)
sc.render.resolution_x, sc.render.resolution_y = 96, 72
sc.render.image_settings.file_format = "PNG"
s = sc.tam_hatching
s.default_tones, s.default_size, s.default_levels = 16, 64, 2
# Another engine: the file gets nothing of ours.
sc.render.engine = "BLENDER_WORKBENCH"
bpy.ops.wm.save_as_mainfile(filepath=out + "/workbench.blend")
res["workbench"] = carriers()
sc.render.engine = "TAM_HATCHING"
render(out + "/before.png")
bpy.ops.wm.save_as_mainfile(filepath=out + "/scene.blend")
res["saved"] = carriers()
# A second save keeps the one carrier; another default style replaces it.
bpy.ops.wm.save_mainfile()
res["again"] = carriers()
s.default_style = "stipple"
bpy.ops.wm.save_as_mainfile(filepath=out + "/stipple.blend", copy=True)
res["stipple"] = carriers()
emit(res)
"""
)

OPEN = (
    PRELUDE
    + r"""
import os
bpy.ops.wm.open_mainfile(filepath=out + "/scene.blend")
res = {"carriers": carriers()}
render(out + "/after.png")
res["cache"] = sorted(os.listdir(os.environ["TAM_HATCHING_CACHE"]))
emit(res)
"""
)


@pytest.mark.slow
@pytest.mark.smoke
def test_default_tam_travels_in_the_blend(tmp_path: Path, blender_user_dirs: UserDirs) -> None:
    made = run_bpy(
        MAKE,
        args=[str(tmp_path)],
        user_dirs=blender_user_dirs,
        env={"TAM_HATCHING_CACHE": str(tmp_path / "a")},
    )
    r = made.result
    assert r["workbench"] == []
    assert [name for name, _key in r["saved"]] == ["TAM Default Hatch"]
    key = r["saved"][0][1]
    assert '"hatch", 16, [64, 32], 1' in key
    assert r["again"] == r["saved"]
    assert [name for name, _key in r["stipple"]] == ["TAM Default Stipple"]

    empty = tmp_path / "b"
    empty.mkdir()
    opened = run_bpy(
        OPEN, args=[str(tmp_path)], user_dirs=blender_user_dirs, env={"TAM_HATCHING_CACHE": str(empty)}
    )
    assert opened.result["carriers"] == r["saved"]
    # Nothing generated: no TAM in the cache (packed/ holds what the render measured from the saved one).
    assert [name for name in opened.result["cache"] if name.endswith(".tam")] == []
    assert "generated built-in TAM" in made.stdout and "generated built-in TAM" not in opened.stdout
    before, after = read_png(tmp_path / "before.png"), read_png(tmp_path / "after.png")
    ink = before[..., :3].min(axis=2) < 128
    assert 50 < ink.sum() < ink.size // 2  # hatching on the sphere
    assert np.array_equal(before, after)
