"""TAMs as assets: marked, with a preview, appended and linked from a library file, rendered with.

Also the built-in TAMs (generated once, then read from the user cache) and PNG export and import.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from helpers.artist import ARTIST_PRELUDE, read_png
from helpers.blender import REPO_ROOT, UserDirs, run_bpy
from helpers.snippets import snippet

pytestmark = pytest.mark.blender

LIBRARY = ARTIST_PRELUDE + snippet("assets/library")

USE = ARTIST_PRELUDE + snippet("assets/use")


@pytest.mark.slow
def test_tam_asset_library_round_trip(tmp_path: Path, blender_user_dirs: UserDirs) -> None:
    lib, out, png = tmp_path / "library.blend", tmp_path / "out", tmp_path / "png"
    out.mkdir()
    made = run_bpy(LIBRARY, args=[str(lib), str(png)], user_dirs=blender_user_dirs).result
    assert made["generated"] is True and made["asset"] is True
    assert {"TAM", "crosshatch", "grey"} <= set(made["tags"])
    assert "crosshatch" in made["description"] and "8 tones" in made["description"]
    assert made["preview_size"] == [256, 256] and made["icon_size"] == [32, 32]
    light, dark = made["ramp"]
    assert light > dark + 0.3, made["ramp"]
    assert made["png_roundtrip"] is True and made["png_tones"] is True
    assert (png / "L64_T000.png").is_file() and (png / "sheet.png").is_file() and (png / "tam.json").is_file()

    used = run_bpy(USE, args=[str(lib), str(out)], user_dirs=blender_user_dirs).result
    assert used["assets_in_library"] == ["Cross"]
    app = used["appended"]
    assert app["local"] is True and app["bytes"] == made["bytes"] and app["preview"] == [256, 256]
    assert used["reused"] is True
    assert used["linked"] == {"library": True, "bytes": made["bytes"]}
    assert used["override"] == {"is_override": True, "tam": True, "bytes": made["bytes"], "reassigned": True}
    assert used["engine"] is True
    img = read_png(out / "suzanne.png")
    ink = img[..., :3].min(axis=2) < 100
    assert 20 < ink.sum() < ink.size // 2  # hatching on Suzanne, paper around her


BUILTINS = ARTIST_PRELUDE + snippet("assets/builtins")


def test_builtin_tams_are_cached_in_the_user_folder(blender_user_dirs: UserDirs) -> None:
    own_cache = {"TAM_HATCHING_CACHE": ""}  # not the run's shared cache (conftest.py): the user folder
    first = run_bpy(BUILTINS, user_dirs=blender_user_dirs, env=own_cache).result
    cache = Path(first["cache"])
    # From a checkout there is no extension user folder: Blender's user data folder holds the cache,
    # never the add-on's own folder.
    assert cache.is_relative_to(blender_user_dirs.root), cache
    assert first["name"] == "TAM Colour Stipple"
    assert first["info"]["color"] is True and first["info"]["tones"] == 4
    assert first["info"]["file_bytes"] == first["stored_bytes"] > 0  # the sidebar: what it adds to a .blend
    assert len(first["files"]) == 1 and first["files"][0].startswith("color_stipple-t4-s32-")
    assert first["reused"] is True and "from the cache" in first["report"]
    # A second Blender finds it in the cache.
    again = run_bpy(BUILTINS, user_dirs=blender_user_dirs, env=own_cache).result
    assert again["files"] == first["files"]
    assert again["info"] == first["info"]
    assert "from the cache" in again["first_report"] and "from the cache" not in first["first_report"]
    repo_tams = list((REPO_ROOT / "tam_hatching").rglob("*.tam"))
    assert repo_tams == []
    assert again["written"] == first["written"]
