"""The extension as users get it: built zip, install, enable/disable cycles, enabling a checkout.

The Blender tests are marked `smoke`, so scripts/test runs them on bpy 5.3, 5.0 and 4.5 LTS; each
builds the zips (the one for all platforms and one per platform) with its own Blender's blender_ext.py.
"""

from __future__ import annotations

import importlib.util
import re
import subprocess
import sys
import tomllib
import zipfile
from pathlib import Path
from types import ModuleType

import pytest

from helpers.blender import REPO_ROOT, UserDirs, run_bpy
from helpers.snippets import snippet

ADDON_ID = "tam_hatching"
REPO = "user_default"
EXTENSION_MODULE = f"bl_ext.{REPO}.{ADDON_ID}"
PLATFORMS = ["linux-x64", "linux-arm64", "macos-arm64", "macos-x64", "windows-x64"]
# Lock file -> the Python its venv runs (the Python of that Blender): 5.0, 4.5 LTS, 5.3.
LOCKS = {"requirements.txt": "3.11", "requirements-bpy45.txt": "3.11", "requirements-bpy53.txt": "3.13"}
BPY53_EXTRA_DEPS = {"attrs", "cattrs", "typing-extensions"}  # what bpy 5.3 needs beyond bpy 5.0's needs
SUITE_RUNNER = {"pytest-xdist", "execnet"}  # the whole suite runs on .venv53 in two workers (scripts/test)

# Blender-side code: what of the add-on is present in bpy right now.
LEAK_PROBE = snippet("extension/leak_probe")


def load_module(name: str, path: Path) -> ModuleType:
    """A script as a module, e.g. scripts/lib/build_extension.py (scripts/ is not a package)."""
    spec = importlib.util.spec_from_file_location(name, path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="session")
def build_module() -> ModuleType:
    return load_module("tam_build_extension", REPO_ROOT / "scripts" / "lib" / "build_extension.py")


@pytest.fixture(scope="session")
def blender_ext(build_module: ModuleType) -> ModuleType:
    """Blender's extension tool (blender_ext.py of the running bpy) as a module, for its platform mapping."""
    return load_module("tam_blender_ext", build_module.find_blender_ext())


@pytest.fixture(scope="session")
def built_zip(build_module: ModuleType, tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The zip, built and validated by the same code as scripts/build, into a temp folder."""
    return build_module.build(output_dir=tmp_path_factory.mktemp("extension-build"))


@pytest.fixture(scope="session")
def platform_zips(build_module: ModuleType, tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    """The zip for each platform, {platform: path}, built and validated as scripts/build does."""
    return build_module.build_platforms(output_dir=tmp_path_factory.mktemp("extension-build-platforms"))


def package_files() -> set[str]:
    """What of tam_hatching/ a zip must hold, as paths relative to the package."""
    return {
        p.relative_to(REPO_ROOT / "tam_hatching").as_posix()
        for p in (REPO_ROOT / "tam_hatching").rglob("*")
        if p.is_file()
        and "__pycache__" not in p.parts
        and p.suffix != ".pyc"
        and not any(part.startswith(".") for part in p.parts)
    }


def wheel_platforms(blender_ext: ModuleType, wheel: str) -> tuple[str, set[str]]:
    """A wheel file name's Python tag and the Blender platforms it runs on, mapped as Blender's tool does."""
    _name, _version, python_tag, abi_tag, platform_tags = Path(wheel).name[: -len(".whl")].split("-")
    assert python_tag == abi_tag, wheel
    return python_tag, {
        p for tag in platform_tags.split(".") for p in blender_ext.blender_platforms_from_wheel_platform(tag)
    }


def read_lock(name: str) -> dict[str, str]:
    pins = {}
    for line in (REPO_ROOT / name).read_text().splitlines():
        line = line.split("#", 1)[0].strip()
        if line:
            package, _, version = line.partition("==")
            assert version, f"{name}: {line!r} is not pinned with =="
            pins[re.sub(r"[-_.]+", "-", package).lower()] = version  # names as pip compares them
    return pins


def assert_no_leftovers(report: dict) -> None:
    assert report["before"]["addon_enabled"] is False
    for enabled, after in zip(report["enabled"], report["after"], strict=True):
        assert enabled["addon_enabled"] is True
        # Proves the probe sees the add-on at all: at least the preferences class is registered.
        assert any(c.endswith(".TAM_AddonPreferences") for c in enabled["classes"]), enabled
        assert after == report["before"], "left behind after disable"
    assert report["class_count"] >= 1
    assert report["object_prop"] is False and report["scene_prop"] is False
    assert report["prefs"] == {
        "type": "TAM_AddonPreferences",
        "tam_resolution": 512,
        "bake_resolution": 256,
        "tone_count": 64,
        "candidate_count": 24,
    }


# --- no Blender needed -------------------------------------------------------------------------


def test_package_imports_without_bpy() -> None:
    # bpy blocked: the package and its pure-numpy core must import anyway.
    run = run_bpy(
        snippet("extension/without_bpy"),
        import_bpy=False,
    )
    assert Path(run.result["file"]).resolve() == REPO_ROOT / "tam_hatching" / "__init__.py"


def test_locks_agree_with_each_other_and_the_manifest(blender_ext: ModuleType) -> None:
    main, lts, newest = (read_lock(name) for name in LOCKS)
    for name, python in LOCKS.items():
        assert f"# python: {python}\n" in (REPO_ROOT / name).read_text(), f"{name}: not # python: {python}"
    assert main.pop("bpy") == "5.0.1"
    assert re.fullmatch(r"4\.5\.\d+", lts.pop("bpy"))
    assert re.fullmatch(r"5\.3\.\d+", newest.pop("bpy"))
    assert main["numpy"] == lts["numpy"] == "1.26.4", "numpy stays at the version bpy 4.5 and 5.0 pin (<2)"
    assert newest["numpy"].startswith("2."), "bpy 5.3 needs numpy 2"
    assert {k: main.get(k) for k in lts} == lts, "requirements.txt and requirements-bpy45.txt differ"
    # The dev tools (and what they need) run from .venv alone: they are what requirements.txt adds.
    dev = {k: v for k, v in main.items() if k not in lts}
    assert {"ruff", "mypy"} <= set(dev) and not {"ruff", "mypy"} & set(newest), dev
    runtime = {k: v for k, v in lts.items() if k != "numpy"}
    assert {k: newest.get(k) for k in runtime} == runtime, (
        "requirements-bpy53.txt differs on a shared package"
    )
    assert set(newest) - set(lts) == BPY53_EXTRA_DEPS | SUITE_RUNNER, (
        "requirements-bpy53.txt: no dev tools, only what bpy and the suite's two workers need"
    )
    assert all(newest[k] == dev[k] for k in set(newest) & set(dev)), "one version of a package in all locks"
    for tool in ("pillow", "pytest"):
        assert tool in lts and tool in newest

    with (REPO_ROOT / "blender_manifest.toml").open("rb") as fh:
        manifest = tomllib.load(fh)
    assert manifest["id"] == ADDON_ID and manifest["type"] == "add-on"
    assert manifest["blender_version_min"] == "4.5.0"
    wheels = [Path(w).name for w in manifest["wheels"]]
    assert {w.split("-")[1] for w in wheels} == {main["pillow"]}, "manifest wheels != pillow pin"
    assert sorted(manifest["platforms"]) == sorted(PLATFORMS)
    # Map each wheel to Blender platforms the way Blender's own tool does: for every Python the
    # supported Blenders run, one wheel for each platform.
    covered: dict[str, list[str]] = {}
    for wheel in wheels:
        python_tag, platforms = wheel_platforms(blender_ext, wheel)
        covered.setdefault(python_tag, []).extend(platforms)
    assert {tag: sorted(platforms) for tag, platforms in covered.items()} == {
        "cp311": sorted(PLATFORMS),
        "cp313": sorted(PLATFORMS),
    }, wheels


def test_scripts_are_executable() -> None:
    git = subprocess.run(
        ["git", "ls-files", "-s", "scripts/test", "scripts/build", ".ci/run"],
        cwd=REPO_ROOT,
        capture_output=True,
        text=True,
    )
    lines = git.stdout.splitlines() if git.returncode == 0 else []  # not a git checkout: files only
    modes = {line.split()[-1]: line.split()[0] for line in lines}
    for path in ("scripts/test", "scripts/build", ".ci/run"):
        if path in modes:  # committed: the mode git stores is what a fresh clone gets
            assert modes[path] == "100755", f"{path} is committed without its executable bit"
        assert (REPO_ROOT / path).stat().st_mode & 0o111, f"{path} is not executable"


# --- Blender ---------------------------------------------------------------------------------


@pytest.mark.blender
@pytest.mark.smoke
def test_zip_holds_the_package_at_its_top_level(built_zip: Path, build_module: ModuleType) -> None:
    build_module.validate(built_zip)
    with zipfile.ZipFile(built_zip) as zf:
        names = set(zf.namelist())
    wheels = {f"wheels/{Path(w).name}" for w in build_module.manifest_wheels()}
    package = package_files()
    assert {"__init__.py", "registration.py", "preferences.py", "core/__init__.py"} <= package
    assert names == {"blender_manifest.toml"} | wheels | package
    assert not any(n.startswith(("tam_hatching/", "tests/", "scripts/", ".")) for n in names)


@pytest.mark.slow
@pytest.mark.blender
@pytest.mark.smoke
def test_installed_extension_enables_and_disables_cleanly(
    built_zip: Path, build_module: ModuleType, blender_user_dirs: UserDirs
) -> None:
    repo_dir = blender_user_dirs.extension_repo(REPO)
    repo_dir.mkdir(parents=True)
    out = build_module.run_blender_ext("install-files", "--local-dir", str(repo_dir), str(built_zip))
    assert (repo_dir / ADDON_ID / "__init__.py").is_file(), out
    assert (repo_dir / ADDON_ID / "blender_manifest.toml").is_file(), out

    run = run_bpy(
        LEAK_PROBE + snippet("extension/enable_disable"),
        args=[EXTENSION_MODULE],
        user_dirs=blender_user_dirs,
    )
    report = run.result
    assert Path(report["file"]).resolve() == (repo_dir / ADDON_ID / "__init__.py").resolve()
    assert all(c.startswith(EXTENSION_MODULE + ".") for c in report["enabled"][0]["classes"])
    assert_no_leftovers(report)
    # Blender unpacked the zip's Pillow wheel for this platform and Python on enable, removed it on disable.
    python = f"python{sys.version_info.major}.{sys.version_info.minor}"
    assert report["wheels_enabled"] == [f"lib/{python}/site-packages/PIL/__init__.py"], run.stdout
    assert report["wheels_disabled"] == []


@pytest.mark.slow
@pytest.mark.blender
@pytest.mark.smoke
def test_platform_zips_hold_only_their_platforms_wheels(
    platform_zips: dict[str, Path],
    built_zip: Path,
    build_module: ModuleType,
    blender_ext: ModuleType,
    tmp_path: Path,
) -> None:
    assert sorted(platform_zips) == sorted(PLATFORMS)
    package = {"blender_manifest.toml"} | package_files()
    for platform, zip_path in platform_zips.items():
        assert zip_path.name == f"{ADDON_ID}-0.1.0-{platform.replace('-', '_')}.zip"  # validated when built
        with zipfile.ZipFile(zip_path) as zf:
            names = set(zf.namelist())
            manifest = tomllib.loads(zf.read("blender_manifest.toml").decode())
        # The package whole, and of the wheels exactly one per Python for this platform.
        wheels = sorted(names - package)
        assert names >= package, (platform, package - names)
        tags = {}
        for wheel in wheels:
            assert wheel.startswith("wheels/") and wheel.endswith(".whl"), (platform, wheel)
            python_tag, platforms = wheel_platforms(blender_ext, wheel)
            assert platform in platforms, (platform, wheel)
            tags[python_tag] = wheel
        assert sorted(tags) == ["cp311", "cp313"] and len(wheels) == 2, (platform, wheels)
        # Blender reads the platform and wheels from [build.generated], which overrides the top level's.
        generated = manifest["build"]["generated"]
        assert generated["platforms"] == [platform]
        assert sorted(generated["wheels"]) == [f"./{w}" for w in wheels]
        assert zip_path.stat().st_size < built_zip.stat().st_size / 3, (platform, zip_path.stat().st_size)

    # Blender's installer refuses another platform's zip (it says why and exits 0: read the output).
    this = blender_ext.platform_from_this_system()
    other = next(p for p in PLATFORMS if p != this)
    repo_dir = tmp_path / "repo"
    repo_dir.mkdir()
    out = build_module.run_blender_ext(
        "install-files", "--local-dir", str(repo_dir), str(platform_zips[other])
    )
    assert f"This platform ({this}) isn't one of ({other})" in out, out
    assert not (repo_dir / ADDON_ID).exists()


@pytest.mark.blender
@pytest.mark.smoke
def test_this_platforms_zip_installs_and_imports_its_own_pillow(
    platform_zips: dict[str, Path],
    build_module: ModuleType,
    blender_ext: ModuleType,
    blender_user_dirs: UserDirs,
) -> None:
    # The zip a user of this machine's platform downloads (linux-x64 here): only its wheels inside.
    zip_path = platform_zips[blender_ext.platform_from_this_system()]
    repo_dir = blender_user_dirs.extension_repo(REPO)
    repo_dir.mkdir(parents=True)
    out = build_module.run_blender_ext("install-files", "--local-dir", str(repo_dir), str(zip_path))
    assert (repo_dir / ADDON_ID / "__init__.py").is_file(), out
    # Blender puts the extensions' site-packages ahead of its Python's own when the folder is there at
    # start-up, as after any earlier session with wheels; a first enable would append it instead, behind
    # the Pillow of the venv that runs bpy here (Blender's own Python has none).
    python = f"python{sys.version_info.major}.{sys.version_info.minor}"
    site = blender_user_dirs.extensions / ".local" / "lib" / python / "site-packages"
    site.mkdir(parents=True)

    run = run_bpy(
        LEAK_PROBE + snippet("extension/own_pillow"),
        args=[EXTENSION_MODULE],
        user_dirs=blender_user_dirs,
    )
    report = run.result
    assert Path(report["file"]).resolve() == (repo_dir / ADDON_ID / "__init__.py").resolve()
    assert report["class_count"] >= 1
    assert f"{EXTENSION_MODULE}.preferences.TAM_AddonPreferences" in report["classes"], report
    # Pillow imports from the wheel that enabling unpacked, and works.
    assert Path(report["pil"]).resolve() == (site / "PIL" / "__init__.py").resolve(), run.stdout
    assert {report["version"]} == {Path(w).name.split("-")[1] for w in build_module.manifest_wheels()}
    assert report["png"] == [[3, 2], "L", 77]


@pytest.mark.blender
@pytest.mark.smoke
def test_enable_from_checkout(blender_user_dirs: UserDirs) -> None:
    # run_bpy puts the repo root first on sys.path, as a developer would.
    run = run_bpy(LEAK_PROBE + f"emit(cycle({ADDON_ID!r}, 2))", user_dirs=blender_user_dirs)
    report = run.result
    assert Path(report["file"]).resolve() == REPO_ROOT / "tam_hatching" / "__init__.py"
    assert all(c.startswith("tam_hatching.") for c in report["enabled"][0]["classes"])
    assert_no_leftovers(report)


@pytest.mark.blender
@pytest.mark.smoke
def test_failed_register_leaves_nothing_behind(blender_user_dirs: UserDirs) -> None:
    run = run_bpy(
        LEAK_PROBE + snippet("extension/failed_register"),
        user_dirs=blender_user_dirs,
    )
    out = run.result
    assert out["hook"] == "setup failed on purpose"
    assert out["hook_left"] is True and out["handler_left"] is False
    assert out["calls"] == ["setup", "teardown"]
    assert out["class"] != "registered" and out["class_left"] is True
    assert out["props_on"] == [True, True] and out["handler_on"] is True
    assert {"Object.tam_hatching", "Scene.tam_hatching"} <= set(out["registered_props"])
    assert out["final_clean"] is True


@pytest.mark.blender
def test_build_script(tmp_path: Path) -> None:
    # What people run: builds (reusing wheels/ and .venv), validates, prints the zip path last.
    proc = subprocess.run(
        [str(REPO_ROOT / "scripts" / "build"), "--output-dir", str(tmp_path)],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=900,
    )
    assert proc.returncode == 0, proc.stdout + proc.stderr
    # One line per zip: "PATH  SIZE MB  PLATFORM", the all-platform zip first.
    rows = [line.split() for line in proc.stdout.strip().splitlines()]
    assert [(Path(path).name, platform) for path, _size, _mb, *platform in rows] == [
        ("tam_hatching-0.1.0.zip", ["all", "platforms"]),
        *((f"tam_hatching-0.1.0-{p.replace('-', '_')}.zip", [p]) for p in PLATFORMS),
    ], proc.stdout
    for path, size, unit, *_ in rows:
        zip_path = Path(path)
        assert zip_path.parent == tmp_path and zip_path.is_file()
        assert unit == "MB" and abs(float(size) - zip_path.stat().st_size / 1e6) <= 0.05, (path, size)
