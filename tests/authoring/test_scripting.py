"""The scripting contract, from a checkout (also on bpy 4.5: `smoke`) and as the installed extension.

bpy.ops.tam.new_canvas(); bpy.ops.tam.bake_grease_pencil()
bpy.ops.tam.export(filepath=...)  ->  a .tam that `scripts/tam export --png` reads
bpy.ops.tam.import_tam(filepath=...)
"""

from __future__ import annotations

import importlib.util
import subprocess
from pathlib import Path

import pytest

from helpers.artist import ARTIST_PRELUDE
from helpers.blender import REPO_ROOT, UserDirs, run_bpy
from helpers.snippets import snippet

pytestmark = pytest.mark.blender

CONTRACT = snippet("scripting/contract")


def _check(res: dict, out: Path) -> None:
    assert res["canvas"] == "GREASEPENCIL"
    assert res["unchanged"] is True
    assert res["sizes"] == [32, 16]
    assert res["import_same_bytes"] is True
    assert (out / "drawn.tam").is_file()


@pytest.mark.smoke
def test_scripting_contract_from_a_checkout(tmp_path: Path, blender_user_dirs: UserDirs) -> None:
    run = run_bpy(ARTIST_PRELUDE + CONTRACT, args=[str(tmp_path)], user_dirs=blender_user_dirs)
    res = run.result
    _check(res, tmp_path)
    assert res["module"] == "tam_hatching.assets.datablocks"
    # The exported file is what the command-line tool reads (plain Python, no Blender).
    png = tmp_path / "png"
    cmd = [str(REPO_ROOT / "scripts" / "tam"), "export", str(tmp_path / "drawn.tam"), "--png", str(png)]
    proc = subprocess.run(cmd, cwd=tmp_path, capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert sorted(p.name for p in png.glob("L*_T*.png")) == [
        f"L{s}_T{t:03d}.png" for s in (16, 32) for t in range(4)
    ]


def _build_module():
    path = REPO_ROOT / "scripts" / "lib" / "build_extension.py"
    spec = importlib.util.spec_from_file_location("tam_build_extension", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


INSTALLED_PRELUDE = snippet("scripting/installed_prelude")


@pytest.mark.slow
def test_scripting_contract_as_installed_extension(tmp_path: Path, blender_user_dirs: UserDirs) -> None:
    build = _build_module()
    zip_path = build.build(output_dir=tmp_path / "build")
    repo_dir = blender_user_dirs.extension_repo("user_default")
    repo_dir.mkdir(parents=True)
    build.run_blender_ext("install-files", "--local-dir", str(repo_dir), str(zip_path))
    # The helpers of the checkout prelude, minus its enable(): the installed package is used instead.
    helpers = ARTIST_PRELUDE.split("def srgb", 1)[1]
    code = INSTALLED_PRELUDE + "\ndef srgb" + helpers + CONTRACT + snippet("scripting/installed_contract")
    # Not the run's shared cache (conftest.py): the extension's user folder.
    run = run_bpy(code, args=[str(tmp_path)], user_dirs=blender_user_dirs, env={"TAM_HATCHING_CACHE": ""})
    res, files = run.results[0], run.results[1]["files"]
    _check(res, tmp_path)
    assert res["module"] == "bl_ext.user_default.tam_hatching.assets.datablocks"
    cache = Path(res["cache"])
    installed = repo_dir / "tam_hatching"
    # The extension's user folder, never its own folder.
    assert cache.is_relative_to(blender_user_dirs.extensions) and not cache.is_relative_to(installed), cache
    assert len(files) == 1 and Path(files[0]).parent == cache
    assert not list(installed.rglob("*.tam"))


THREAD = ARTIST_PRELUDE + snippet("scripting/thread")


def test_threaded_bake_cancels_promptly(blender_user_dirs: UserDirs) -> None:
    res = run_bpy(THREAD, user_dirs=blender_user_dirs).result
    assert res["cancelled"] is True and res["result"] is True and res["error"] == "None"
    assert 0 < res["progress"] < 1
    assert res["stop_seconds"] < 1.0
    assert res["late"] < 0.5  # the main thread kept running while the worker baked
    assert res["new_tams"] == 0 and res["cached"] == 0
