"""The disk cache of packed threshold and six-tone textures: the same bytes as packing, read back from
the file, keyed by what changes the bytes, and a damaged file packed again.
"""

from __future__ import annotations

import numpy as np
import pytest

from tam_hatching.core import pack, pack_cache
from tam_hatching.core.generate import generate
from tam_hatching.core.tam import Tam


@pytest.fixture(scope="module")
def tam() -> Tam:
    return generate("hatch", tones=16, sizes=(32, 16), seed=3)


def _same_thresholds(a: pack.ThresholdPack, b: pack.ThresholdPack) -> bool:
    same = np.array_equal(a.bin_edges, b.bin_edges) and np.array_equal(a.edge_tones, b.edge_tones)
    return same and all(
        x.dtype == y.dtype and np.array_equal(x, y) for x, y in zip(a.levels, b.levels, strict=True)
    )


def test_thresholds_come_from_the_file_with_the_bytes_of_packing(tam, tmp_path):
    fresh = pack.thresholds(tam, seed=5)
    first = pack_cache.thresholds(tam, seed=5, folder=tmp_path)
    assert _same_thresholds(first, fresh)
    files = list(tmp_path.glob("thresholds-*.npz"))
    assert len(files) == 1
    # Read back, not packed again: a file with other (well-formed) contents is what comes back.
    marked = [lv.copy() for lv in fresh.levels]
    marked[0][0, 0, 0, 0] ^= 0xFF
    np.savez(
        files[0],
        **{f"level{i}": a for i, a in enumerate(marked)},
        bin_edges=fresh.bin_edges,
        edge_tones=fresh.edge_tones,
    )
    again = pack_cache.thresholds(tam, seed=5, folder=tmp_path)
    assert np.array_equal(again.levels[0], marked[0])


def test_the_key_follows_seed_and_tam_content(tam, tmp_path):
    pack_cache.thresholds(tam, seed=5, folder=tmp_path)
    other_seed = pack_cache.thresholds(tam, seed=6, folder=tmp_path)
    assert _same_thresholds(other_seed, pack.thresholds(tam, seed=6))
    images = [img.copy() for img in tam.images]
    images[0][:, 0, 0] = 0  # one texel inked in every tone (still nested)
    assert not np.array_equal(images[0], tam.images[0])
    edited = Tam(tam.sizes, tam.tones.copy(), images)
    result = pack_cache.thresholds(edited, seed=5, folder=tmp_path)
    assert _same_thresholds(result, pack.thresholds(edited, seed=5))
    assert len(list(tmp_path.glob("thresholds-*.npz"))) == 3


def test_a_damaged_or_mismatched_file_is_packed_again(tam, tmp_path):
    fresh = pack.thresholds(tam, seed=5)
    pack_cache.thresholds(tam, seed=5, folder=tmp_path)
    (path,) = tmp_path.glob("thresholds-*.npz")
    path.write_bytes(path.read_bytes()[:100])  # truncated
    assert _same_thresholds(pack_cache.thresholds(tam, seed=5, folder=tmp_path), fresh)
    np.savez(
        path, level0=np.zeros((4, 8, 8, 4), np.uint8), bin_edges=fresh.bin_edges, edge_tones=fresh.edge_tones
    )  # wrong shapes
    assert _same_thresholds(pack_cache.thresholds(tam, seed=5, folder=tmp_path), fresh)
    assert _same_thresholds(pack_cache.thresholds(tam, seed=5, folder=tmp_path), fresh)  # rewritten


def test_six_tone_from_the_file(tam, tmp_path):
    fresh = pack.six_tone(tam)
    for _ in range(2):  # packed and saved, then read back
        sp = pack_cache.six_tone(tam, folder=tmp_path)
        assert np.array_equal(sp.tones, fresh.tones) and np.array_equal(sp.columns, fresh.columns)
        assert all(np.array_equal(a, b) for a, b in zip(sp.levels, fresh.levels, strict=True))
    assert len(list(tmp_path.glob("six-*.npz"))) == 1


def test_volume_lookup_tones_come_from_the_file_and_a_wrong_one_is_measured_again(tam, tmp_path):
    vp = pack.volume(tam)
    fresh = np.stack([pack.volume_edge_tones(lv[..., 0]) for lv in vp.levels])
    first = pack_cache.volume_edge_tones(tam, vp, folder=tmp_path)
    assert np.array_equal(first, fresh)
    (path,) = tmp_path.glob("volume-edges-*.npz")
    np.savez(path, edge_tones=fresh + 0.25)  # well-formed: read back as it is
    assert np.array_equal(pack_cache.volume_edge_tones(tam, vp, folder=tmp_path), fresh + 0.25)
    np.savez(path, edge_tones=fresh[:1])  # one row short: measured again and replaced
    assert np.array_equal(pack_cache.volume_edge_tones(tam, vp, folder=tmp_path), fresh)
    assert np.array_equal(pack_cache.volume_edge_tones(tam, vp, folder=tmp_path), fresh)
    assert np.array_equal(pack_cache.volume_edge_tones(tam, vp, folder=None), fresh)
