"""The .tam file: bit-exact round trip and clear errors for files it cannot read."""

import io
import json
import zipfile
from pathlib import Path

import numpy as np
import pytest

from helpers.samples import COLOR_PALETTE, sample
from tam_hatching.core import tamfile


@pytest.mark.slow
@pytest.mark.parametrize("palette", [None, COLOR_PALETTE])
def test_round_trip_is_bit_exact(tmp_path, palette):
    tam = sample("stipple" if palette else "hatch", palette=palette)
    path = tamfile.save(tam, tmp_path / "a.tam")
    back = tamfile.load(path)
    assert back.sizes == tam.sizes and back.style == tam.style and back.params == tam.params
    assert back.palette == tam.palette and back.seed == tam.seed
    np.testing.assert_array_equal(back.tones, tam.tones)
    for a, b in zip(tam.images, back.images, strict=True):
        assert a.dtype == b.dtype and np.array_equal(a, b)
    np.testing.assert_array_equal(back.stroke_columns, tam.stroke_columns)
    np.testing.assert_array_equal(back.strokes.points, tam.strokes.points)
    if palette is None:  # hatch strokes grow (stipple dots do not): which prefix each draws on
        assert (tam.strokes.extends >= 0).any()
        np.testing.assert_array_equal(back.strokes.extends, tam.strokes.extends)
    else:
        assert back.strokes.extends is None
    assert tamfile.to_bytes(back) == path.read_bytes()


def test_truncated_file_is_refused(tmp_path):
    data = tamfile.to_bytes(sample("hatch"))
    for cut in (10, len(data) // 2, len(data) - 30):
        with pytest.raises(ValueError, match="TAM file"):
            tamfile.from_bytes(data[:cut])


def test_foreign_files_are_refused(tmp_path):
    with pytest.raises(ValueError, match="not a TAM file"):
        tamfile.from_bytes(b"\x89PNG\r\n\x1a\n" + bytes(100))
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w") as zf:
        zf.writestr("readme.txt", "hello")
    with pytest.raises(ValueError, match=r"no tam\.json"):
        tamfile.from_bytes(buf.getvalue())
    with pytest.raises(ValueError, match="no such file"):
        tamfile.load(tmp_path / "missing.tam")


def _rewrite_header(data: bytes, **changes) -> bytes:
    src = zipfile.ZipFile(io.BytesIO(data))
    out = io.BytesIO()
    with zipfile.ZipFile(out, "w") as zf:
        for name in src.namelist():
            body = src.read(name)
            if name == "tam.json":
                header = json.loads(body)
                header.update(changes)
                body = json.dumps(header).encode()
            zf.writestr(name, body)
    return out.getvalue()


def test_newer_format_version_is_refused_with_a_clear_message():
    data = _rewrite_header(tamfile.to_bytes(sample("hatch")), format_version=tamfile.VERSION + 1)
    with pytest.raises(ValueError, match=r"newer|update"):
        tamfile.from_bytes(data)


def test_other_format_is_refused():
    data = _rewrite_header(tamfile.to_bytes(sample("hatch")), format="something.else")
    with pytest.raises(ValueError, match="not a TAM file"):
        tamfile.from_bytes(data)


def test_failed_save_keeps_the_old_file(tmp_path, monkeypatch):
    path = tamfile.save(sample("hatch"), tmp_path / "keep.tam")
    before = path.read_bytes()
    real_write = Path.write_bytes

    def disk_full(self, data):
        real_write(self, data[: len(data) // 2])  # half the file reaches the disk, then the write fails
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(Path, "write_bytes", disk_full)
    with pytest.raises(OSError):
        tamfile.save(sample("stipple"), path)
    monkeypatch.undo()
    assert path.read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["keep.tam"]  # no half file left beside it


def _entries(data: bytes) -> dict[str, bytes]:
    with zipfile.ZipFile(io.BytesIO(data)) as zf:
        return {name: zf.read(name) for name in zf.namelist()}


def _zip(entries: dict[str, bytes]) -> bytes:
    out = io.BytesIO()
    with zipfile.ZipFile(out, "w", zipfile.ZIP_DEFLATED) as zf:
        for name, body in entries.items():
            zf.writestr(name, body)
    return out.getvalue()


def test_version_1_files_with_their_images_stored_as_they_are_still_read():
    tam = sample("hatch")
    entries = _entries(tamfile.to_bytes(tam))
    header = json.loads(entries["tam.json"])
    header["format_version"] = 1
    entries["tam.json"] = json.dumps(header).encode()
    for size, img in zip(tam.sizes, tam.images, strict=True):
        buf = io.BytesIO()
        np.save(buf, img, allow_pickle=False)
        entries[f"images/L{size}.npy"] = buf.getvalue()
    back = tamfile.from_bytes(_zip(entries))
    for a, b in zip(tam.images, back.images, strict=True):
        assert np.array_equal(a, b)


def test_a_256_px_level_is_stored_in_a_fraction_of_its_pixels():
    """A tone is the one before plus a few strokes: stored as that difference, a 256 px level of 24 tones
    takes under a third of its 1.5 MB (0.24; stored as images, deflate kept 0.74 of them: its window is
    shorter than one tone; the default's 64 tones, closer together, take 0.11).
    """
    tam = sample("hatch", tones=24, sizes=(256,))
    with zipfile.ZipFile(io.BytesIO(tamfile.to_bytes(tam))) as zf:
        info = zf.getinfo("images/L256.npy")
    raw = tam.images[0].nbytes
    assert info.compress_size < 0.33 * raw, (info.compress_size, raw)


def test_damaged_tone_differences_are_refused():
    entries = _entries(tamfile.to_bytes(sample("hatch")))
    name = next(n for n in entries if n.startswith("images/"))
    buf = io.BytesIO()
    np.save(buf, np.zeros((2, 2), np.float32), allow_pickle=False)
    entries[name] = buf.getvalue()
    with pytest.raises(ValueError, match="damaged"):
        tamfile.from_bytes(_zip(entries))
