"""Blender snippet of tests/authoring/test_bad_input.py (CASES), run after artist_prelude."""

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from ..artist_prelude import (
        draw,
        gpen,
        hatching,
        jobs,
        json,
        new_canvas,
        np,
        select_only,
        sys,
        tam_assets,
        time,
    )
    from ..child import bpy, emit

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
        "new_tams": sorted({g.name for g in tam_assets.all_tams()} - set(before_tams)),
        "unchanged": before is None or json.dumps(gpen.stroke_snapshot(canvas)) == before,
    }
    return res[case]


SMALL = {"tones": 4, "resolution": 32, "levels": 2}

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
far = [dict(s, uv=np.asarray(s["uv"]) + [37.0, -12.0]) for s in inside]  # noqa: RUF005  (adds)
draw(canvas, far)
attempt("far_wrapped", canvas, unreached="KEEP", **SMALL)
res["far_wrapped"]["achieved_inside"] = achieved_inside
res["far_wrapped"]["achieved"] = tam_assets.tam_from_block(canvas.tam_hatching.tam).achieved.tolist()
res["far_wrapped"]["reports"] = [m for _l, m in jobs.REPORTS[-3:]]
# Absurdly far (float32 cannot place a stroke there to a texel): refused.
draw(canvas, [dict(s, uv=np.asarray(s["uv"]) + [1.0e7, 0.0]) for s in inside[:5]] + inside[5:])  # noqa: RUF005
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
data = open(good, "rb").read()  # noqa: SIM115
for case, payload in (
    ("corrupt", b"this is not a tonal art map" * 10),
    ("truncated", data[: len(data) // 2]),
    ("flipped", data[:200] + bytes(b ^ 0xFF for b in data[200:260]) + data[260:]),
):
    path = f"{tmp}/{case}.tam"
    open(path, "wb").write(payload)  # noqa: SIM115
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
