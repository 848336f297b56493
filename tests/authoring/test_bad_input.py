"""Bad input to the artist's operators: each gets a clear report and changes nothing.

One Blender process runs every case (start-up is the slow part); each case checks that no TAM appeared,
the drawing is as it was, and the report says what is wrong.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from helpers.artist import ARTIST_PRELUDE
from helpers.blender import UserDirs, run_bpy

pytestmark = pytest.mark.blender

CASES = (
    ARTIST_PRELUDE
    + r'''
tmp = sys.argv[1]
bpy.ops.wm.read_homefile(use_empty=True)
res = {}


def attempt(case, canvas=None, **kwargs):
    """Bake; record the outcome, the message, and whether anything changed."""
    before_tams = sorted(g.name for g in tam_assets.all_tams())
    before = json.dumps(gpen.stroke_snapshot(canvas)) if canvas is not None else None  # NaN-safe compare
    t0 = time.perf_counter()
    try:
        outcome = sorted(bpy.ops.tam.bake_grease_pencil(**kwargs))
        message = jobs.REPORTS[-1][1] if jobs.REPORTS else ""
    except RuntimeError as exc:
        outcome, message = ["ERROR"], str(exc)
    res[case] = {
        "outcome": outcome,
        "message": message,
        "seconds": time.perf_counter() - t0,
        "new_tams": sorted(set(g.name for g in tam_assets.all_tams()) - set(before_tams)),
        "unchanged": before is None or json.dumps(gpen.stroke_snapshot(canvas)) == before,
    }
    return res[case]


SMALL = dict(tones=4, resolution=32, levels=2)

# No Grease Pencil object at all, then a mesh active: poll fails with a message.
res["poll_empty_scene"] = bpy.ops.tam.bake_grease_pencil.poll()
bpy.ops.mesh.primitive_cube_add()
res["poll_mesh_active"] = bpy.ops.tam.bake_grease_pencil.poll()
attempt("no_canvas", **SMALL)

canvas = new_canvas()
attempt("empty", canvas, **SMALL)

# One dot cannot reach even the lightest tone.
draw(canvas, [{"uv": [[0.5, 0.5]], "radius": [0.01], "opacity": [1.0]}])
attempt("single_point", canvas, **SMALL)

# Many dots (stippling): single-point strokes are dots, and bake.
rng = np.random.default_rng(3)
dots = [{"uv": [rng.random(2)], "radius": [0.03], "opacity": [1.0]} for _ in range(400)]
draw(canvas, dots)
attempt("stipple_dots", canvas, unreached="REACHED", **SMALL)

# Zero radius everywhere: no ink.
zero = hatching(50, seed=4, radius=0.0)
draw(canvas, zero)
attempt("all_zero_radius", canvas, **SMALL)
# Some zero-radius strokes among good ones: left out, with a note.
draw(canvas, hatching(300, seed=5, radius=0.03) + hatching(20, seed=6, radius=0.0))
attempt("some_zero_radius", canvas, unreached="KEEP", **SMALL)
res["some_zero_radius"]["reports"] = [m for _l, m in jobs.REPORTS[-4:]]

# NaN coordinates: refused, naming the stroke; baked when asked to skip broken strokes.
bad = hatching(200, seed=7, radius=0.03)
bad[17]["uv"] = np.array(bad[17]["uv"])
bad[17]["uv"][3, 0] = np.nan
draw(canvas, bad)
attempt("nan", canvas, **SMALL)
attempt("nan_skipped", canvas, skip_invalid=True, unreached="KEEP", **SMALL)
res["nan_skipped"]["reports"] = [m for _l, m in jobs.REPORTS[-4:]]

# Strokes far outside the frame, by whole tiles: they wrap, and bake as if inside.
inside = hatching(300, seed=8, radius=0.03)
draw(canvas, inside)
attempt("inside", canvas, unreached="KEEP", **SMALL)
achieved_inside = tam_assets.tam_from_block(canvas.tam_hatching.tam).achieved.tolist()
far = [dict(s, uv=np.asarray(s["uv"]) + [37.0, -12.0]) for s in inside]
draw(canvas, far)
attempt("far_wrapped", canvas, unreached="KEEP", **SMALL)
res["far_wrapped"]["achieved_inside"] = achieved_inside
res["far_wrapped"]["achieved"] = tam_assets.tam_from_block(canvas.tam_hatching.tam).achieved.tolist()
res["far_wrapped"]["reports"] = [m for _l, m in jobs.REPORTS[-3:]]
# Absurdly far (float32 cannot place a stroke there to a texel): refused.
draw(canvas, [dict(s, uv=np.asarray(s["uv"]) + [1.0e7, 0.0]) for s in inside[:5]] + inside[5:])
attempt("absurdly_far", canvas, **SMALL)

# 100,000 strokes: more than a bake takes. It must say so at once, not hang.
d = canvas.data.layers["Strokes"].frames[0].drawing
d.remove_strokes()
d.add_strokes([2] * 100_000)
pos = np.zeros((200_000, 3), np.float32)
pos[:, 0] = np.tile([0.1, 0.2], 100_000)
pos[:, 2] = np.repeat(np.linspace(0, 1, 100_000), 2)
d.attributes["position"].data.foreach_set("vector", pos.ravel())
attempt("hundred_thousand", canvas, **SMALL)

# Damaged .tam files on import.
good = tmp + "/good.tam"
select_only(canvas)
draw(canvas, inside)
bpy.ops.tam.bake_grease_pencil(unreached="KEEP", **SMALL)
bpy.ops.tam.export(filepath=good)
data = open(good, "rb").read()
for case, payload in (("corrupt", b"this is not a tonal art map" * 10), ("truncated", data[: len(data) // 2]),
                      ("flipped", data[:200] + bytes(b ^ 0xFF for b in data[200:260]) + data[260:])):
    path = f"{tmp}/{case}.tam"
    open(path, "wb").write(payload)
    n_before = len(bpy.data.node_groups)
    try:
        outcome, message = sorted(bpy.ops.tam.import_tam(filepath=path)), jobs.REPORTS[-1][1]
    except RuntimeError as exc:
        outcome, message = ["ERROR"], str(exc)
    res[case] = {"outcome": outcome, "message": message, "new": len(bpy.data.node_groups) - n_before}
try:
    bpy.ops.tam.import_tam(filepath=tmp + "/missing.tam")
    res["missing"] = "imported"
except RuntimeError as exc:
    res["missing"] = str(exc)
emit(res)
'''
)


@pytest.mark.slow
def test_bad_input_is_reported_and_changes_nothing(tmp_path: Path, blender_user_dirs: UserDirs) -> None:
    res = run_bpy(CASES, args=[str(tmp_path)], user_dirs=blender_user_dirs).result

    assert res["poll_empty_scene"] is False and res["poll_mesh_active"] is False
    assert res["no_canvas"]["outcome"] == ["ERROR"]
    assert "Grease Pencil canvas" in res["no_canvas"]["message"]

    def refused(case: str, *words: str) -> None:
        r = res[case]
        assert r["outcome"] == ["ERROR"], (case, r)
        for word in words:
            assert word in r["message"], (case, r["message"])
        assert r["new_tams"] == [] and r["unchanged"] is True, (case, r)

    def baked(case: str) -> None:
        r = res[case]
        assert r["outcome"] == ["FINISHED"], (case, r)
        assert len(r["new_tams"]) == 1 and r["unchanged"] is True, (case, r)

    refused("empty", "empty")
    refused("single_point", "not even the lightest target tone")
    baked("stipple_dots")
    refused("all_zero_radius", "leaves ink")
    baked("some_zero_radius")
    assert any("20 stroke(s) leave no ink" in m for m in res["some_zero_radius"]["reports"])
    refused("nan", "stroke 17", "NaN", "Skip Broken Strokes")
    baked("nan_skipped")
    assert any("1 broken stroke(s) were skipped" in m for m in res["nan_skipped"]["reports"])
    baked("inside")
    baked("far_wrapped")
    assert any("300 stroke(s) start outside the tile" in m for m in res["far_wrapped"]["reports"])
    inside, far = res["far_wrapped"]["achieved_inside"], res["far_wrapped"]["achieved"]
    assert np.abs(np.array(inside) - np.array(far)).max() < 2e-3
    refused("absurdly_far", "5 stroke(s)", "tiles from the tile")
    refused("hundred_thousand", "100,000 strokes", "50,000")
    assert res["hundred_thousand"]["seconds"] < 10

    for case in ("corrupt", "truncated", "flipped"):
        r = res[case]
        assert r["outcome"] == ["ERROR"] and r["new"] == 0, (case, r)
        assert f"Cannot import {case}.tam" in r["message"], r
        assert "TAM file" in r["message"] or "damaged" in r["message"], r
    assert "no such file" in res["missing"]
