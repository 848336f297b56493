"""The generate operator: stroke shape fields reach the TAM; bad shape input is refused with nothing made."""

from __future__ import annotations

import numpy as np
import pytest
from PIL import Image

from helpers.artist import ARTIST_PRELUDE
from helpers.snippets import snippet

pytestmark = pytest.mark.blender

SCRIPT = ARTIST_PRELUDE + snippet("generate_operator/script")


def test_generate_operator_takes_stroke_shapes(bpy_run, tmp_path):
    mark = tmp_path / "mark.png"
    img = np.full((8, 32), 255, np.uint8)
    img[2:6] = 20
    Image.fromarray(img).save(mark)
    res = bpy_run(SCRIPT, args=[str(mark)]).result
    assert res["params"] == {
        "taper": pytest.approx(0.1),
        "taper_length": pytest.approx(0.3),
        "pressure": pytest.approx([0.8, 1.0, 0.6]),
        "curvature": pytest.approx(0.04),
        "wobble": pytest.approx(0.01),
        "shadow_width": pytest.approx(1.5),
        "image": str(mark),
    }
    achieved = res["achieved"][0]
    assert achieved == sorted(achieved) and achieved[-1] > 0.3, achieved  # the marks were drawn
    assert "pressure" in res["pressure"] and res["pressure_new"] == 0
    assert "does not exist" in res["image"] and res["image_new"] == 0


LEVELS_CAP = ARTIST_PRELUDE + snippet("generate_operator/levels_cap")


@pytest.mark.slow
def test_levels_are_capped_at_what_the_shaders_take(bpy_run, tmp_path):
    res = bpy_run(LEVELS_CAP, args=[str(tmp_path)]).result
    cap = res["max"]
    print("levels cap", cap, res)
    # Every Levels option: generate, built-in TAMs, the bake, the sidebar's two, the scene's default.
    assert set(res["hard_max"].values()) == {cap} and len(res["hard_max"]) == 6
    assert res["gen_levels"] == res["bake_levels"] == res["default_levels"] == cap
    assert res["sizes"] == [256 >> k for k in range(cap)]
    img = np.asarray(Image.open(tmp_path / "capped.png").convert("L"))
    assert img.min() < 128  # the capped TAM renders strokes
