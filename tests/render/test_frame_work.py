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
from helpers.snippets import snippet

pytestmark = pytest.mark.blender

SCENE = SCENE_PRELUDE + snippet("frame_work/scene")

ALONE = snippet("frame_work/alone")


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


OPAQUE = SCENE_PRELUDE + snippet("frame_work/opaque")


def test_the_opaque_shader_variants_draw_what_the_cutting_ones_draw(
    tmp_path, tmp_path_factory, blender_user_dirs
):
    tam = tam_file(tmp_path_factory)
    run = run_bpy(OPAQUE, args=[str(tam), str(tmp_path)], user_dirs=blender_user_dirs)
    assert run.result == {"hatch": [False, True], "depth": [False, True]}  # both kinds were drawn with
    opaque, cutting = (read_png(tmp_path / f"{n}.png") for n in ("opaque", "cutting"))
    assert (opaque[..., :3] < 128).mean() > 0.05  # hatching and shadow to compare
    assert np.array_equal(opaque, cutting)
