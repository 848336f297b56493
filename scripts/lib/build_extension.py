"""Build the Blender extension zips with Blender's own tool (blender_ext.py), then validate them.

Run through `scripts/build`, or import it: tests/install/test_extension.py calls `build()` and
`build_platforms()`. `build()` makes the zip for every platform (all ten Pillow wheels);
`build_platforms()` one zip per platform of the manifest, each with only that platform's wheels
(one per Python), which is what a user of that platform needs to download.
It needs no bpy import, only an interpreter whose site-packages holds the bpy wheel, because
the tool ships inside that wheel (bpy/<version>/scripts/addons_core/bl_pkg/cli/blender_ext.py).

Why staging: `blender_ext.py build` zips its --source-dir as the add-on package, so it wants
`__init__.py` next to `blender_manifest.toml`. The manifest lives at the repo root (one source of
truth) and the code in tam_hatching/, so we stage manifest + package contents + wheels into
build/extension/ and build from there; the zip then holds the package's modules at its top level
and installs as `bl_ext.<repo>.tam_hatching`.
"""

from __future__ import annotations

import argparse
import importlib.util
import os
import shutil
import subprocess
import sys
import tempfile
import tomllib
from pathlib import Path

REPO_ROOT = Path(__file__).resolve().parents[2]
PACKAGE_DIR = REPO_ROOT / "tam_hatching"
MANIFEST = REPO_ROOT / "blender_manifest.toml"
WHEELS_DIR = REPO_ROOT / "wheels"
BUILD_DIR = REPO_ROOT / "build"


def find_blender_ext() -> Path:
    """blender_ext.py from the bpy wheel of this interpreter (4.5, 5.0 and 5.3 keep it in the same place)."""
    spec = importlib.util.find_spec("bpy")  # finds the package without starting Blender
    if spec is None or not spec.submodule_search_locations:
        raise RuntimeError(f"no bpy for {sys.executable}; run scripts/test once to set up .venv")
    bpy_dir = Path(next(iter(spec.submodule_search_locations)))
    found = sorted(bpy_dir.glob("*/scripts/addons_core/bl_pkg/cli/blender_ext.py"))
    if len(found) != 1:
        raise RuntimeError(f"expected one blender_ext.py under {bpy_dir}, found {found}")
    return found[0]


def read_manifest() -> dict:
    with MANIFEST.open("rb") as fh:
        return tomllib.load(fh)


def manifest_wheels() -> list[str]:
    """The manifest's wheel paths, e.g. './wheels/pillow-13.0.0-cp311-cp311-win_amd64.whl'."""
    return list(read_manifest().get("wheels", []))


def ensure_wheels(wheels_dir: Path = WHEELS_DIR) -> list[Path]:
    """Download every wheel the manifest lists into wheels_dir, unless it is there already.

    Name, version and platform tags come from each wheel's file name, so the manifest is the
    only place that says which wheels ship.
    """
    paths = []
    for rel in manifest_wheels():
        target = wheels_dir / Path(rel).name
        paths.append(target)
        if target.is_file():
            continue
        # name-version-pythontag-abitag-platformtag(s).whl; a platform may list several tags with '.'
        name, version, python_tag, abi_tag, platform_tags = target.name[: -len(".whl")].split("-")
        # Into a private folder first, then renamed: others may build from the same wheels/ at once.
        wheels_dir.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryDirectory(dir=wheels_dir, prefix=".download-") as tmp:
            cmd = [
                sys.executable,
                "-m",
                "pip",
                "download",
                "-qq",
                "--disable-pip-version-check",
                "--only-binary=:all:",
                "--no-deps",
                "--python-version",
                python_tag.removeprefix("cp"),
                "--implementation",
                "cp",
                "--abi",
                abi_tag,
                "-d",
                tmp,
            ]
            for tag in platform_tags.split("."):
                cmd += ["--platform", tag]
            cmd.append(f"{name}=={version}")
            print(f"downloading {target.name}", file=sys.stderr)
            subprocess.run(cmd, check=True)
            got = sorted(p.name for p in Path(tmp).glob("*.whl"))
            if got != [target.name]:
                raise RuntimeError(
                    f"pip downloaded {got}, not {target.name} (the index may name it differently); "
                    f"fix the wheels list in {MANIFEST.name}"
                )
            os.replace(Path(tmp) / target.name, target)
    return paths


def stage(stage_dir: Path, wheels: list[Path]) -> Path:
    """Lay out what the zip should hold: manifest + package contents at the top + listed wheels."""
    if stage_dir.exists():
        shutil.rmtree(stage_dir)
    shutil.copytree(PACKAGE_DIR, stage_dir, ignore=shutil.ignore_patterns("__pycache__", "*.pyc", ".*"))
    shutil.copy2(MANIFEST, stage_dir / MANIFEST.name)
    for rel, wheel in zip(manifest_wheels(), wheels, strict=True):
        dest = stage_dir / rel
        dest.parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(wheel, dest)
    return stage_dir


def run_blender_ext(*args: str) -> str:
    """Run Blender's extension tool (it exits 1 on errors) and return what it printed."""
    proc = subprocess.run([sys.executable, str(find_blender_ext()), *args], capture_output=True, text=True)
    out = proc.stdout + proc.stderr
    if proc.returncode != 0 or "FATAL_ERROR" in out:
        raise RuntimeError(f"blender_ext.py {' '.join(args)} failed (exit {proc.returncode}):\n{out}")
    return out


def validate(zip_path: Path) -> str:
    return run_blender_ext("validate", str(zip_path))


def zip_name(platform: str = "") -> str:
    """The zip's file name: tam_hatching-0.1.0.zip, or with a platform tam_hatching-0.1.0-linux_x64.zip
    (the suffix blender_ext.py's --split-platforms adds to --output-filepath).
    """
    manifest = read_manifest()
    suffix = f"-{platform.replace('-', '_')}" if platform else ""
    return f"{manifest['id']}-{manifest['version']}{suffix}.zip"


def _build_validated(output_dir: Path, wheels_dir: Path, platforms: list[str]) -> list[Path]:
    """One zip for all platforms (platforms empty), or with --split-platforms one for each of platforms."""
    output_dir = Path(output_dir)
    output_dir.mkdir(parents=True, exist_ok=True)
    staged = stage(output_dir / "extension", ensure_wheels(Path(wheels_dir)))
    split = ["--split-platforms"] if platforms else []
    out = output_dir / zip_name()
    run_blender_ext("build", "--source-dir", str(staged), "--output-filepath", str(out), *split)
    zips = [output_dir / zip_name(p) for p in platforms] or [out]
    for zip_path in zips:
        if not zip_path.is_file():
            raise RuntimeError(f"blender_ext.py build did not write {zip_path}")
        validate(zip_path)
    return zips


def build(output_dir: Path = BUILD_DIR, wheels_dir: Path = WHEELS_DIR) -> Path:
    """Build and validate the all-platform extension zip into output_dir; returns its path."""
    return _build_validated(output_dir, wheels_dir, [])[0]


def build_platforms(output_dir: Path = BUILD_DIR, wheels_dir: Path = WHEELS_DIR) -> dict[str, Path]:
    """Build and validate one zip per platform the manifest lists; returns {platform: path}.

    Blender's tool keeps the wheels whose platform tag fits and appends a `[build.generated]` table
    to each zip's manifest naming that one platform and those wheels, so Blender on any other
    platform refuses to install it.
    """
    platforms = list(read_manifest()["platforms"])
    return dict(zip(platforms, _build_validated(output_dir, wheels_dir, platforms), strict=True))


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--output-dir", type=Path, default=BUILD_DIR, help="where the zips go (build/)")
    args = parser.parse_args()
    rows = [("all platforms", build(args.output_dir)), *build_platforms(args.output_dir).items()]
    # One line per zip, its path first: "PATH  SIZE MB  PLATFORM".
    width = max(len(str(path)) for _, path in rows)
    for platform, path in rows:
        print(f"{path!s:<{width}}  {path.stat().st_size / 1e6:5.1f} MB  {platform}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
