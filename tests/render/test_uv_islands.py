"""Per-UV-island tile placement (render/uv_islands.py), on real headless renders: two islands of one
mesh with the same UVs show the same part of the tile without the repetition breaking and different
parts with it, and strokes run on across the inner edges of an island (the control: the same faces cut
into separate islands, UVs unchanged, shows a jump there).  Plus the island computation on small meshes.
"""

from __future__ import annotations

import numpy as np
import pytest

from helpers.blender import run_bpy
from helpers.render_scene import SCENE_PRELUDE, darkness, tam_file
from helpers.snippets import snippet
from tam_hatching.render import uv_islands

H = 160  # pixels per island side (a tile is 64 px)

ISLANDS = SCENE_PRELUDE + snippet("uv_islands/islands")


def _corr(a: np.ndarray, b: np.ndarray) -> float:
    a, b = a - a.mean(), b - b.mean()
    return float((a * b).sum() / np.sqrt((a * a).sum() * (b * b).sum()))


def _jump(d: np.ndarray, at: int) -> float:
    """Mean |difference| between columns at-1 and at, over the median of that between neighbouring
    columns elsewhere (about 1 where strokes run on across column `at`), and the same for rows.
    """
    ratios = []
    for img in (d, d.T):
        steps = np.abs(np.diff(img, axis=1)).mean(axis=0)
        others = np.delete(steps, [at - 2, at - 1, at])
        ratios.append(steps[at - 1] / np.median(others))
    return float(np.mean(ratios))


@pytest.mark.blender
def test_islands_show_different_tiles_and_strokes_run_on(tmp_path, tmp_path_factory, blender_user_dirs):
    tam = tam_file(tmp_path_factory)
    run = run_bpy(ISLANDS, args=[str(tam), str(tmp_path), str(H)], user_dirs=blender_user_dirs)
    img = {k: darkness(p) for k, p in run.result.items()}
    # Two islands, same UVs: the left (2 x 2 faces) and right (one face) halves of the frame.
    inner = slice(2, H - 2)
    same = _corr(img["10"][inner, inner], img["10"][inner, H + 2 : 2 * H - 2])
    apart = _corr(img["11"][inner, inner], img["11"][inner, H + 2 : 2 * H - 2])
    # Strokes across the left island's inner edges (column and row H/2).
    run_on, cut = _jump(img["11"][:, :H], H // 2), _jump(img["01"][:, :H], H // 2)
    print(
        f"islands: correlation {same:.3f} off, {apart:.3f} on; inner-edge jump {run_on:.2f} (cut {cut:.2f})"
    )
    assert same > 0.9  # the control: one tile twice
    assert abs(apart) < 0.3
    # The control: four islands on the same faces jump at their borders (1.65 with the previous generator's
    # strokes, 1.53 with these; held to 1.6 before): clear of the run-on bound either way.
    assert cut > 1.4
    assert run_on < 1.3
    assert abs(img["11"].mean() - img["10"].mean()) < 0.02


def test_island_computation():
    # Two quads sharing the edge (1, 2): one island where its UVs agree on both sides, else two.
    cv = np.array([0, 1, 2, 3, 1, 4, 5, 2])
    totals = np.array([4, 4])
    uv = np.array([[0, 0], [1, 0], [1, 1], [0, 1], [1, 0], [2, 0], [2, 1], [1, 1]], float)
    assert uv_islands.face_islands(cv, totals, uv).tolist() == [0, 0]
    cut = uv.copy()
    cut[4:] -= [1.0, 0.0]  # the second quad laid over the first: a seam along the shared edge
    assert uv_islands.face_islands(cv, totals, cut).tolist() == [0, 1]
    # A strip of 6 quads, joined in the order 5-4-3-2-1-0 only through the UVs; one seam after quad 2.
    n = 6
    cv = np.concatenate([[i, i + 1, n + 2 + i, n + 1 + i] for i in range(n)])
    uv = np.array([[float(v % (n + 1)), float(v // (n + 1))] for v in cv])
    uv[12:] += 10.0  # quads 3.. moved in UV space
    assert uv_islands.face_islands(cv, np.full(n, 4), uv).tolist() == [0, 0, 0, 1, 1, 1]
    place = uv_islands.island_placement(cv, np.full(n, 4), uv)
    assert place.shape == (4 * n, 3)
    assert np.all(place[:12] == place[0]) and np.all(place[12:] == place[12])
    assert not np.array_equal(place[0], place[12])
    assert set(np.unique(place[:, 2])) <= {-1.0, 1.0}
    assert np.all((place[:, :2] >= 0) & (place[:, :2] < uv_islands.ISLAND_SPAN))
    # UVs that are not numbers (a broken import) still give islands, without warnings.
    bad = uv.copy()
    bad[0] = np.nan
    assert len(uv_islands.face_islands(cv, np.full(n, 4), bad)) == n


def test_island_density_relative_to_the_median():
    # Three unit quads in a row, each its own UV island: two at one UV unit per unit, one 4x denser in UV.
    cv = np.array([0, 1, 5, 4, 1, 2, 6, 5, 2, 3, 7, 6])
    square = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], float)
    uv = np.concatenate([square, square + 2.0, square * 4.0 + 5.0])
    dens = uv_islands.island_density(cv, np.full(3, 4), uv, np.ones(3))
    assert dens == pytest.approx([1.0, 1.0, 4.0])
    # No area in UV (a collapsed island) reads 1; so does an empty mesh.
    flat = uv.copy()
    flat[8:] = 0.5
    assert uv_islands.island_density(cv, np.full(3, 4), flat, np.ones(3)) == pytest.approx([1.0, 1.0, 1.0])
    assert len(uv_islands.island_density(cv[:0], np.zeros(0, int), uv[:0], np.zeros(0))) == 0


def test_the_object_panel_notes_uv_islands_of_uneven_density(bpy_run):
    run = bpy_run(snippet("uv_islands/panel"))
    even, uneven = run.result
    assert even == []
    assert uneven[0] == "UV islands differ 5.0x in texel density"
