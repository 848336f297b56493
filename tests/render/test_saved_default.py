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
from helpers.snippets import snippet

pytestmark = pytest.mark.blender

PRELUDE = snippet("saved_default/prelude")

MAKE = PRELUDE + snippet("saved_default/make")

OPEN = PRELUDE + snippet("saved_default/open")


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
