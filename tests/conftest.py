"""Shared pytest set-up: import paths, and isolated Blender user folders.

Both venvs (.venv with bpy 5.0, .venv45 with bpy 4.5) run these tests the same way: the repo
root and tests/ go first on sys.path here, so `import tam_hatching` is the checkout and
`import helpers` is tests/helpers/, the one place for what several tests share. Test modules
mirror the package (tests/core, tests/render, ...) and never import each other.
"""

from __future__ import annotations

import os
import shutil
import sys
import tempfile
from collections.abc import Callable, Iterator
from functools import partial
from pathlib import Path

import pytest

REPO_ROOT = Path(__file__).resolve().parent.parent
for _path in (str(Path(__file__).resolve().parent), str(REPO_ROOT)):
    if _path not in sys.path:
        sys.path.insert(0, _path)

from helpers.blender import USER_DIR_VARS, BlenderRun, UserDirs, run_bpy  # noqa: E402

_session_user_dirs: Path | None = None


def pytest_configure(config: pytest.Config) -> None:
    # A safety net: should a test import bpy in this process, Blender must not read or write the
    # real user folders. Subprocesses from run_bpy() get their own folders anyway.
    global _session_user_dirs
    _session_user_dirs = Path(tempfile.mkdtemp(prefix="tam-pytest-blender-"))
    for var in USER_DIR_VARS:
        os.environ.pop(var, None)
    os.environ.update(UserDirs.create(_session_user_dirs).env())
    # Built-in and default TAMs (and their packed thresholds) are cached once for the whole run: each
    # Blender child would otherwise generate the scenes' default TAM again (seconds each). Tests of the
    # cache itself pass TAM_HATCHING_CACHE="" (their user folder) or a folder of their own.
    os.environ.setdefault("TAM_HATCHING_CACHE", str(_session_user_dirs / "tam-cache"))


def pytest_unconfigure(config: pytest.Config) -> None:
    if _session_user_dirs is not None:
        shutil.rmtree(_session_user_dirs, ignore_errors=True)


@pytest.fixture(scope="session")
def repo_root() -> Path:
    return REPO_ROOT


@pytest.fixture
def blender_user_dirs(tmp_path: Path) -> UserDirs:
    """Empty Blender user folders (config, scripts, extensions, ...) for one test."""
    return UserDirs.create(tmp_path / "blender-user")


@pytest.fixture
def bpy_run(blender_user_dirs: UserDirs) -> Iterator[Callable[..., BlenderRun]]:
    """run_bpy() bound to this test's blender_user_dirs: `bpy_run("emit(bpy.app.version)")`."""
    yield partial(run_bpy, user_dirs=blender_user_dirs)
