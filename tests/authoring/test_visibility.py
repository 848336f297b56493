"""Which Grease Pencil strokes a bake reads, on every supported Blender (`smoke`: 5.3, 5.0 and 4.5).

Blender 5.1 moved "this stroke draws its line" from the material (MaterialGPencilStyle.show_stroke,
deprecated since) to each stroke (the curve attribute `hide_stroke`); hiding a material still hides its
strokes everywhere. The snippet sets both the way an artist's Blender stores them, by version.
"""

from __future__ import annotations

import pytest

from helpers.artist import ARTIST_PRELUDE
from helpers.blender import UserDirs, run_bpy
from helpers.snippets import snippet

pytestmark = [pytest.mark.blender, pytest.mark.smoke]

SNIPPET = snippet("visibility/snippet")


def test_hidden_materials_and_strokes_are_not_baked(blender_user_dirs: UserDirs) -> None:
    res = run_bpy(ARTIST_PRELUDE + SNIPPET, user_dirs=blender_user_dirs).result
    assert res["slots"][-2:] == ["Hidden", "Line off"]
    assert res["visible"] == [True, False, False]
    assert res["frame_filled"] is False
    assert "None of the 3 strokes leaves ink" in res["all_hidden"]
