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

pytestmark = pytest.mark.blender

CONTRACT = r"""
out = sys.argv[1]
bpy.ops.wm.read_homefile(use_empty=True)
res = {"version": list(bpy.app.version)}
bpy.ops.tam.new_canvas()
canvas = bpy.context.view_layer.objects.active
res["canvas"] = canvas.type
draw(canvas, hatching(150, seed=11, radius=0.03))
before = gpen.stroke_snapshot(canvas)
bpy.ops.tam.bake_grease_pencil(tones=4, resolution=32, levels=2, unreached="KEEP")
res["unchanged"] = gpen.stroke_snapshot(canvas) == before
ng = canvas.tam_hatching.tam
res["sizes"] = list(tam_assets.tam_from_block(ng).sizes)
bpy.ops.tam.export(filepath=out + "/drawn.tam")
bpy.ops.tam.import_tam(filepath=out + "/drawn.tam")
back = bpy.context.scene[tam_assets.ACTIVE_KEY]
res["import_same_bytes"] = back != ng and tam_assets.tam_bytes(back) == tam_assets.tam_bytes(ng)
res["module"] = tam_assets.__name__
res["cache"] = str(tam_assets.cache_dir())
emit(res)
"""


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


INSTALLED_PRELUDE = r"""
import hashlib
import importlib
import sys
import time

import addon_utils
import numpy as np


def _raise(exc):
    raise exc


PKG = "bl_ext.user_default.tam_hatching"
addon_utils.enable(PKG, default_set=True, handle_error=_raise)
gpen = importlib.import_module(PKG + ".authoring.canvas")
tam_assets = importlib.import_module(PKG + ".assets.datablocks")
bake = importlib.import_module(PKG + ".core.bake")
jobs = importlib.import_module(PKG + ".jobs")
"""


@pytest.mark.slow
def test_scripting_contract_as_installed_extension(tmp_path: Path, blender_user_dirs: UserDirs) -> None:
    build = _build_module()
    zip_path = build.build(output_dir=tmp_path / "build")
    repo_dir = blender_user_dirs.extension_repo("user_default")
    repo_dir.mkdir(parents=True)
    build.run_blender_ext("install-files", "--local-dir", str(repo_dir), str(zip_path))
    # The helpers of the checkout prelude, minus its enable(): the installed package is used instead.
    helpers = ARTIST_PRELUDE.split("def srgb", 1)[1]
    code = (
        INSTALLED_PRELUDE
        + "\ndef srgb"
        + helpers
        + CONTRACT
        + r"""
bpy.ops.tam.add_builtin(builtin="hatch", tones=4, resolution=16, levels=1)
res2 = {"files": sorted(str(p) for p in tam_assets.cache_dir().glob("*.tam"))}
emit(res2)
"""
    )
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


THREAD = (
    ARTIST_PRELUDE
    + r"""
bpy.ops.wm.read_homefile(use_empty=True)
canvas = new_canvas()
draw(canvas, hatching(1500, seed=31, radius=0.004))
strokes = bake.prepare_strokes(gpen.read_drawing(canvas), 256).strokes
n_tams = len(tam_assets.all_tams())


def work(progress):
    return bake.bake_strokes(strokes, 64, (256, 128, 64, 32), "KEEP", "ink", 0.6, 0, progress)


# What the modal bake does on Esc: the worker stops at its next progress call and hands back nothing.
job = jobs.Job("test bake", work).start()
ticks = []
t0 = time.perf_counter()
while time.perf_counter() - t0 < 0.6:
    t = time.perf_counter()
    time.sleep(0.05)
    ticks.append(time.perf_counter() - t - 0.05)
progress = job.progress
t = time.perf_counter()
job.cancel()
job.wait(10)
emit({"cancelled": job.cancelled, "stop_seconds": time.perf_counter() - t, "result": job.result is None,
      "error": repr(job.error), "progress": progress, "late": max(ticks),
      "new_tams": len(tam_assets.all_tams()) - n_tams, "cached": len(bake._LAST_BAKE)})
"""
)


def test_threaded_bake_cancels_promptly(blender_user_dirs: UserDirs) -> None:
    res = run_bpy(THREAD, user_dirs=blender_user_dirs).result
    assert res["cancelled"] is True and res["result"] is True and res["error"] == "None"
    assert 0 < res["progress"] < 1
    assert res["stop_seconds"] < 1.0
    assert res["late"] < 0.5  # the main thread kept running while the worker baked
    assert res["new_tams"] == 0 and res["cached"] == 0
