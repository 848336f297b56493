"""scripts/render: clear errors with exit code 2, frame ranges, and frames that do not depend on the range."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from helpers.blender import REPO_ROOT, child_env, deprecations
from helpers.snippets import snippet

pytestmark = pytest.mark.blender
RENDER = [sys.executable, str(REPO_ROOT / "scripts" / "lib" / "render.py")]

SCENE = snippet("render_command/scene")


def _blend(bpy_run, tmp_path: Path, camera: bool = True) -> Path:
    path = tmp_path / ("scene.blend" if camera else "nocam.blend")
    bpy_run(SCENE, args=[str(REPO_ROOT), "1" if camera else "", str(path)])
    return path


def _render(args, tmp_path, user_dirs):
    proc = subprocess.run(
        [*RENDER, *args], cwd=tmp_path, env=child_env(user_dirs), capture_output=True, text=True, timeout=600
    )
    assert deprecations(proc.stderr) == [], proc.stderr
    return proc


@pytest.mark.slow
def test_bad_input_exits_2_with_a_message(tmp_path, bpy_run, blender_user_dirs):
    not_blend = tmp_path / "notes.blend"
    not_blend.write_text("not a blend file")
    nocam = _blend(bpy_run, tmp_path, camera=False)
    good = _blend(bpy_run, tmp_path)
    cases = [
        ([str(tmp_path / "missing.blend")], "no such file"),
        ([str(not_blend)], "not a .blend file"),
        ([str(nocam), "-f", "1"], "no camera"),
        ([str(good), "-s", "3", "-e", "2"], "empty frame range"),
    ]
    for args, message in cases:
        r = _render(args, tmp_path, blender_user_dirs)
        assert r.returncode == 2, (args, r.stdout[-2000:], r.stderr[-2000:])
        assert message in r.stderr
    assert not list(tmp_path.glob("*.png"))


@pytest.mark.slow
def test_range_writes_each_frame_and_a_frame_alone_is_identical(tmp_path, bpy_run, blender_user_dirs):
    blend = _blend(bpy_run, tmp_path)
    r = _render([str(blend), "-a", "-o", str(tmp_path / "anim_####")], tmp_path, blender_user_dirs)
    assert r.returncode == 0, r.stderr[-3000:]
    frames = sorted(tmp_path.glob("anim_*.png"))
    assert [f.name for f in frames] == [f"anim_{i:04d}.png" for i in range(1, 5)]
    r = _render([str(blend), "-f", "3", "-o", str(tmp_path / "alone_####")], tmp_path, blender_user_dirs)
    assert r.returncode == 0, r.stderr[-3000:]
    alone = (tmp_path / "alone_0003.png").read_bytes()
    assert alone == (tmp_path / "anim_0003.png").read_bytes()  # farm-safe: bytes, not just pixels
    px = [np.asarray(Image.open(f).convert("L"), dtype=float) for f in frames]
    assert px[0].min() < 128 < px[0].max()  # strokes and paper
    assert not np.array_equal(px[0], px[3])  # the light moved


@pytest.mark.slow
def test_scheme_and_default_tam_options(tmp_path, bpy_run, blender_user_dirs):
    blend = _blend(bpy_run, tmp_path)
    outs = {}
    for scheme in ("volume", "threshold", "blend6"):
        r = _render(
            [str(blend), "-f", "1", "--scheme", scheme, "-o", str(tmp_path / f"{scheme}_####")],
            tmp_path,
            blender_user_dirs,
        )
        assert r.returncode == 0, r.stderr[-3000:]
        outs[scheme] = np.asarray(Image.open(tmp_path / f"{scheme}_0001.png").convert("L"))
    assert not np.array_equal(outs["volume"], outs["blend6"])
    assert not np.array_equal(outs["threshold"], outs["volume"])  # the option reached the renderer
    assert not np.array_equal(outs["threshold"], outs["blend6"])
    r = _render(
        [str(blend), "-f", "1", "--default-tam", "stipple", "-o", str(tmp_path / "stipple_####")],
        tmp_path,
        blender_user_dirs,
    )
    assert r.returncode == 0, r.stderr[-3000:]
    stipple = np.asarray(Image.open(tmp_path / "stipple_0001.png").convert("L"))
    assert not np.array_equal(stipple, outs["volume"])
