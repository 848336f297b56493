"""Bad input to the artist's operators: each gets a clear report and changes nothing.

One Blender process runs every case (start-up is the slow part); each case checks that no TAM appeared,
the drawing is as it was, and the report says what is wrong.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from helpers.artist import ARTIST_PRELUDE
from helpers.blender import UserDirs, run_bpy
from helpers.snippets import snippet

pytestmark = pytest.mark.blender

CASES = ARTIST_PRELUDE + snippet("bad_input/cases")


@pytest.mark.slow
def test_bad_input_is_reported_and_changes_nothing(tmp_path: Path, blender_user_dirs: UserDirs) -> None:
    res = run_bpy(CASES, args=[str(tmp_path)], user_dirs=blender_user_dirs).result

    assert res["poll_empty_scene"] is False and res["poll_mesh_active"] is False
    assert res["no_canvas"]["outcome"] == ["ERROR"]
    assert "Grease Pencil canvas" in res["no_canvas"]["message"]

    def refused(case: str, *words: str) -> None:
        r = res[case]
        assert r["outcome"] == ["ERROR"], (case, r)
        for word in words:
            assert word in r["message"], (case, r["message"])
        assert r["new_tams"] == [] and r["unchanged"] is True, (case, r)

    def baked(case: str) -> None:
        r = res[case]
        assert r["outcome"] == ["FINISHED"], (case, r)
        assert len(r["new_tams"]) == 1 and r["unchanged"] is True, (case, r)

    refused("empty", "empty")
    refused("single_point", "not even the lightest target tone")
    baked("stipple_dots")
    refused("all_zero_radius", "leaves ink")
    baked("some_zero_radius")
    assert any("20 stroke(s) leave no ink" in m for m in res["some_zero_radius"]["reports"])
    refused("nan", "stroke 17", "NaN", "Skip Broken Strokes")
    baked("nan_skipped")
    assert any("1 broken stroke(s) were skipped" in m for m in res["nan_skipped"]["reports"])
    baked("inside")
    baked("far_wrapped")
    assert any("300 stroke(s) start outside the tile" in m for m in res["far_wrapped"]["reports"])
    inside, far = res["far_wrapped"]["achieved_inside"], res["far_wrapped"]["achieved"]
    assert np.abs(np.array(inside) - np.array(far)).max() < 2e-3
    refused("absurdly_far", "5 stroke(s)", "tiles from the tile")
    refused("hundred_thousand", "100,000 strokes", "50,000")
    assert res["hundred_thousand"]["seconds"] < 10

    for case in ("corrupt", "truncated", "flipped"):
        r = res[case]
        assert r["outcome"] == ["ERROR"] and r["new"] == 0, (case, r)
        assert f"Cannot import {case}.tam" in r["message"], r
        assert "TAM file" in r["message"] or "damaged" in r["message"], r
    assert "no such file" in res["missing"]
