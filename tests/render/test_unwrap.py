"""Unwrap for Hatching: a UV map of its own, at one texel density, that the render then uses; other UV
maps, and which map is active and which renders, byte-for-byte as they were; bad input refused whole.
"""

from __future__ import annotations

import numpy as np
import pytest

from helpers.blender import run_bpy
from helpers.render_scene import SCENE_PRELUDE, read_png
from helpers.snippets import snippet

pytestmark = pytest.mark.blender

UNWRAP = SCENE_PRELUDE + snippet("unwrap/unwrap")


@pytest.mark.slow
def test_unwrap_for_hatching(tmp_path, blender_user_dirs):
    r = run_bpy(UNWRAP, args=[str(tmp_path)], user_dirs=blender_user_dirs).result

    # Bad input: a clear report, nothing changed.
    assert "Select the mesh objects" in r["nothing"]
    assert "'other camera' is not a mesh" in r["camera"]
    assert "linked mesh" in r["linked"]
    assert r["unchanged_after_bad_input"] and r["linked_layers"] == ["UVMap"]

    assert r["unwrap"] == ["FINISHED"]
    uv_name = "TAM Hatching UV"
    # Existing maps byte-identical, active and render flags as they were; the new map neither.
    for name, before in r["before"].items():
        after = r["after"][name]
        assert {k: v for k, v in after.items() if k != uv_name} == before
        assert uv_name in after
    assert r["after"]["Suzanne"][uv_name][1:] == [False, False]
    assert r["settings"] == [uv_name, uv_name]
    assert r["selected"] == ["Cylinder", "Suzanne"] and r["active"] == "Cylinder"

    # One texel density: nearly all of the surface within 10 % of the median UV area per surface area,
    # the same on both meshes (averaged together), inside the unit square.
    for name, (rows, (lo, hi)) in r["density"].items():
        rows = np.array(rows)
        ratio, area = rows[:, 0], rows[:, 1]
        median = np.median(np.array(r["density"]["Suzanne"][0])[:, 0])
        close = np.abs(ratio / median - 1.0) < 0.10
        print(name, "islands", len(rows), "area share within 10 %:", area[close].sum() / area.sum())
        assert area[close].sum() / area.sum() > 0.95
        assert lo >= 0.0 and hi <= 1.0

    # The render uses the new map: changing the old one changes nothing, changing the new one does.
    def px(key: str) -> np.ndarray:
        return read_png(r[key]).astype(np.int16)

    assert np.abs(px("png_after") - px("png_before")).max() > 0
    assert np.array_equal(px("png_old_map_scaled"), px("png_after"))
    assert np.abs(px("png_new_map_scaled") - px("png_after")).mean() > 1.0
