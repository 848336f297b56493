"""scripts/tam: generate, export, sheet, stats, and bad input (exit code 2, nothing written)."""

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from tam_hatching.core import tamfile
from tam_hatching.core.cli import main

REPO = Path(__file__).resolve().parents[2]
SMALL = ["--tones", "8", "--sizes", "64,32"]


@pytest.fixture(scope="module")
def small_tam(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("cli") / "small.tam"
    assert main(["generate", "--style", "crosshatch", *SMALL, "--seed", "2", "-o", str(out)]) == 0
    return out


def test_generate_writes_a_tam_file(small_tam):
    tam = tamfile.load(small_tam)
    assert tam.style == "crosshatch" and tam.sizes == (64, 32) and len(tam.tones) == 8 and tam.seed == 2
    assert tam.name == "small"


@pytest.mark.slow
def test_generate_colour_and_style_parameters(tmp_path):
    out = tmp_path / "c.tam"
    args = [
        "generate",
        "--style",
        "arcs",
        *SMALL,
        "--palette",
        "#f2c14e,#1d1a2f",
        "--width",
        "1.8",
        "-o",
        str(out),
    ]
    assert main(args) == 0
    tam = tamfile.load(out)
    assert tam.is_color and tam.params["width"] == 1.8


def test_generate_stroke_shape_options(tmp_path):
    mark = tmp_path / "mark.png"
    img = np.full((8, 32), 255, np.uint8)
    img[2:6] = 30
    Image.fromarray(img).save(mark)
    out = tmp_path / "s.tam"
    args = ["generate", *SMALL, "--taper", "0.1", "--taper-length", "0.3", "--pressure", "0.8,1,0.6"]
    args += ["--curvature", "0.04", "--wobble", "0.01", "--shadow-width", "1.5"]
    args += ["--stroke-image", str(mark), "-o", str(out)]
    assert main(args) == 0
    p = tamfile.load(out).params
    assert (p["taper"], p["taper_length"], p["pressure"]) == (0.1, 0.3, [0.8, 1.0, 0.6])
    assert (p["curvature"], p["wobble"], p["image"]) == (0.04, 0.01, str(mark.resolve()))
    assert p["shadow_width"] == 1.5


def test_export_writes_every_level_and_tone(small_tam, tmp_path):
    folder = tmp_path / "png"
    assert main(["export", str(small_tam), "--png", str(folder)]) == 0
    tam = tamfile.load(small_tam)
    names = sorted(p.name for p in folder.glob("*.png"))
    assert names == sorted(f"L{s}_T{t:03d}.png" for s in (64, 32) for t in range(8))
    img = np.asarray(Image.open(folder / "L64_T005.png"))
    assert img.dtype == np.uint8 and img.shape == (64, 64)
    np.testing.assert_array_equal(img, tam.images[0][5])
    meta = json.loads((folder / "tam.json").read_text())
    assert meta["sizes"] == [64, 32] and meta["style"] == "crosshatch"
    np.testing.assert_allclose(meta["tones"], tam.tones)


def test_sheet_shows_tones_across_and_levels_down(small_tam, tmp_path):
    out = tmp_path / "sheet.png"
    assert main(["sheet", str(small_tam), "-o", str(out)]) == 0
    sheet = np.asarray(Image.open(out))
    assert sheet.shape[0] < sheet.shape[1]  # 2 levels down, 8 tones across
    # Darker to the right: the last column's cell holds more ink than the first's.
    row = sheet[6 : 6 + 64, :, 0].astype(float)
    assert row[:, 6 : 6 + 64].mean() > row[:, -70:-6].mean()


def test_stats_prints_tone_table_nesting_thresholds_and_memory(small_tam, capsys):
    assert main(["stats", str(small_tam)]) == 0
    out = capsys.readouterr().out
    for needle in (
        "Tone table",
        "Nesting: tone OK",
        "scale OK",
        "Thresholds vs volume",
        "Spacing (finest level)",
        "Crispness",
        "GPU memory",
        "six-tone",
    ):
        assert needle in out
    assert len([ln for ln in out.splitlines() if ln.strip()[:1].isdigit()]) >= 8


@pytest.mark.parametrize(
    "args",
    [
        ["--tones", "0"],
        ["--tones", "300"],
        ["--sizes", "64,48"],
        ["--sizes", "32,64"],
        ["--style", "watercolour"],
        ["--width", "nan"],
        ["--width", "-2"],
        ["--tones", "abc"],
        ["--pressure", "1,-1"],
        ["--curvature", "2"],
        ["--stroke-image", "/nonexistent/mark.png"],
    ],
)
def test_bad_generate_input_exits_2_and_writes_nothing(tmp_path, args, capsys):
    out = tmp_path / "x.tam"
    base = {"--tones": "4", "--sizes": "32"}
    for k, v in zip(args[::2], args[1::2], strict=True):
        base[k] = v
    flat = [x for kv in base.items() for x in kv]
    with pytest.raises(SystemExit) as exc:
        sys.exit(main(["generate", *flat, "-o", str(out)]))
    assert exc.value.code == 2
    assert "error" in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []


def test_bad_tam_files_exit_2(tmp_path, capsys):
    broken = tmp_path / "broken.tam"
    broken.write_bytes(b"PK\x03\x04 not really a zip")
    for cmd in (
        ["stats", str(broken)],
        ["export", str(broken), "--png", str(tmp_path / "out")],
        ["sheet", str(tmp_path / "missing.tam"), "-o", str(tmp_path / "s.png")],
    ):
        assert main(cmd) == 2
    assert sorted(p.name for p in tmp_path.iterdir()) == ["broken.tam"]
    assert broken.read_bytes() == b"PK\x03\x04 not really a zip"


def test_scripts_tam_runs_from_any_folder(tmp_path, small_tam):
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    r = subprocess.run(
        [str(REPO / "scripts" / "tam"), "stats", str(small_tam)],
        cwd=tmp_path,
        env=env,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert r.returncode == 0, r.stderr
    assert "Tone table" in r.stdout
    r = subprocess.run(
        [str(REPO / "scripts" / "tam"), "generate", "--tones", "0", "-o", "x.tam"],
        cwd=tmp_path,
        env=env,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert r.returncode == 2 and "tone count" in r.stderr
    assert not (tmp_path / "x.tam").exists()


def test_core_imports_without_bpy():
    code = (
        "import sys; import tam_hatching.core.cli, tam_hatching.core.generate, tam_hatching.core.pack, "
        "tam_hatching.core.replay, tam_hatching.core.measure, tam_hatching.core.images; "
        "assert 'bpy' not in sys.modules, 'core imported bpy'"
    )
    r = subprocess.run([sys.executable, "-c", code], cwd=REPO, capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stderr
