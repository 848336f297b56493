"""An artist's session, end to end in headless Blender: canvas, 1,500 strokes, bake, save, reload, render.

Small tone counts and sizes keep it quick; the behaviour does not depend on them.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from helpers.artist import ARTIST_PRELUDE, read_png
from helpers.blender import UserDirs, run_bpy
from helpers.samples import assert_misses_only_at_the_dark_end

pytestmark = pytest.mark.blender

TONES = 15  # darkest target 15/16
RESOLUTION = 128
LEVELS = 3
NAVY = (0.004, 0.008, 0.045, 1.0)  # scene-linear material colours
BROWN = (0.045, 0.01, 0.002, 1.0)

SESSION = (
    ARTIST_PRELUDE
    + r"""
blend, out = sys.argv[1], sys.argv[2]
P = json.loads(sys.argv[3])
NAVY, BROWN = tuple(P["navy"]), tuple(P["brown"])
bpy.ops.wm.read_homefile(use_empty=False)  # the start-up scene: cube, camera, light
scene = bpy.context.scene
cube = bpy.data.objects["Cube"]
res = {}

# Nothing to bake yet: the operator is not even available.
select_only(cube)
res["poll_without_canvas"] = bpy.ops.tam.bake_grease_pencil.poll()

canvas = new_canvas()
res["canvas"] = {"type": canvas.type, "active": bpy.context.view_layer.objects.active == canvas,
                 "layers": [layer.name for layer in canvas.data.layers],
                 "guide_locked": canvas.data.layers[gpen.GUIDE_LAYER].lock}
canvas.data.materials.append(gp_material("Navy", NAVY))
canvas.data.materials.append(gp_material("Brown", BROWN))
navy_slot, brown_slot = len(canvas.data.materials) - 2, len(canvas.data.materials) - 1
# Light hatching in navy first, then brown cross-hatching over it: 1,500 strokes in drawing order.
strokes = (hatching(900, seed=1, angle=40, radius=0.009, material=navy_slot)
           + hatching(600, seed=2, angle=-50, radius=0.009, material=brown_slot))
draw(canvas, strokes)
before = gpen.stroke_snapshot(canvas)
res["drawn"] = len(canvas.data.layers["Strokes"].frames[0].drawing.strokes)

# The live readout measures what a bake would reach at the finest level.
state = gpen.update_readout(canvas, P["resolution"])
res["readout"] = state.darkness

select_only(cube, canvas, active=canvas)
# Background Blender pushes no undo steps for operators by itself: push them as the interface would.
bpy.ops.ed.undo_push(message="before bake")
t0 = time.perf_counter()
result = bpy.ops.tam.bake_grease_pencil(tones=P["tones"], resolution=P["resolution"], levels=P["levels"])
res["bake_seconds"] = time.perf_counter() - t0
res["bake_result"] = sorted(result)
res["reports"] = jobs.REPORTS[-3:]
after = gpen.stroke_snapshot(canvas)
res["strokes_unchanged"] = before == after
res["snapshot_keys"] = sorted(before)

ng = canvas.tam_hatching.tam
tam = tam_assets.tam_from_block(ng)
res["tam_name"] = ng.name
res["cube_has_it"] = cube.tam_hatching.tam == ng
res["is_color"] = tam.is_color
res["sizes"] = list(tam.sizes)
res["tones"] = tam.tones.tolist()
res["achieved"] = tam.achieved.tolist()
res["reached"] = tam.reached.tolist()
res["tone_nesting"] = measure.tone_nesting_violations(tam)
res["scale_nesting"] = measure.scale_nesting_violations(tam)
res["stroke_count"] = int(len(tam.stroke_columns))
res["stroke_colors"] = np.unique(np.round(tam.strokes.colors, 6), axis=0).tolist()
res["expected_colors"] = sorted([srgb(NAVY[:3]).round(6).tolist(), srgb(BROWN[:3]).round(6).tolist()])
# Mean colour of each image, per level: the colour path through the tones.
res["mean_rgb"] = [[img[t].reshape(-1, 3).mean(axis=0).tolist() for t in range(len(tam.tones))]
                   for img in tam.images]
res["first_brown"] = int(tam.stroke_columns[900:, 0].min())
res["bytes"] = digest(tam_assets.tam_bytes(ng))

# Undo takes the bake back, redo restores it bit for bit.
bpy.ops.ed.undo_push(message="Bake TAM")
bpy.ops.ed.undo()
res["after_undo"] = [g.name for g in tam_assets.all_tams()]
bpy.ops.ed.redo()
ng = tam_assets.find_tam(res["tam_name"])
res["after_redo"] = digest(tam_assets.tam_bytes(ng)) if ng else None

res["engine"] = engine_available()
setup_render(out + "/before.png", res=64)
render(out + "/before.png")
bpy.ops.wm.save_as_mainfile(filepath=blend)
emit(res)
"""
)

RELOAD = (
    ARTIST_PRELUDE
    + r"""
blend, out, export = sys.argv[1], sys.argv[2], sys.argv[3]
bpy.ops.wm.open_mainfile(filepath=blend)
res = {}
ng = bpy.data.objects["Cube"].tam_hatching.tam
res["bytes"] = digest(tam_assets.tam_bytes(ng))
res["canvas_tam"] = bpy.data.objects["TAM Canvas"].tam_hatching.tam == ng
res["preview"] = list(ng.preview.image_size) if ng.preview else None
select_only(bpy.data.objects["Cube"])
bpy.ops.tam.export(filepath=export)
res["exported"] = digest(open(export, "rb").read())
render(out + "/after.png")
emit(res)
"""
)


def _session(tmp_path: Path, user_dirs: UserDirs) -> tuple[dict, Path, Path]:
    blend, out = tmp_path / "session.blend", tmp_path / "frames"
    out.mkdir()
    params = json.dumps(
        {"navy": NAVY, "brown": BROWN, "tones": TONES, "resolution": RESOLUTION, "levels": LEVELS}
    )
    return run_bpy(SESSION, args=[str(blend), str(out), params], user_dirs=user_dirs).result, blend, out


@pytest.mark.slow
def test_artist_draws_bakes_saves_and_reloads(tmp_path: Path, blender_user_dirs: UserDirs) -> None:
    res, blend, out = _session(tmp_path, blender_user_dirs)

    assert res["poll_without_canvas"] is False
    assert res["canvas"] == {
        "type": "GREASEPENCIL",
        "active": True,
        "layers": ["TAM Tile", "Strokes"],
        "guide_locked": True,
    }
    assert res["drawn"] == 1500
    assert res["bake_result"] == ["FINISHED"], res["reports"]
    assert res["bake_seconds"] < 30
    # The bake only read the drawing: every attribute of every drawing is as it was.
    assert res["strokes_unchanged"] is True
    assert any(k.endswith("/position") for k in res["snapshot_keys"])
    assert any(k.endswith("/radius") for k in res["snapshot_keys"])
    assert any(k.endswith("/opacity") for k in res["snapshot_keys"])

    assert res["sizes"] == [RESOLUTION >> i for i in range(LEVELS)]
    assert res["stroke_count"] == 1500
    assert res["cube_has_it"] is True
    # Nesting, in tone and across levels.
    assert res["tone_nesting"] == [] and res["scale_nesting"] == []
    # Tone targets: within 0.02 where reached; the finest level reaches all (the drawing is dense
    # enough), the coarser ones nearly all.
    tones = np.array(res["tones"])
    achieved, reached = np.array(res["achieved"]), np.array(res["reached"])
    assert np.allclose(tones, np.arange(1, TONES + 1) / (TONES + 1))
    assert reached[0].all(), achieved[0] - tones
    assert reached.mean() > 0.85, np.round(achieved - tones, 3).tolist()
    assert_misses_only_at_the_dark_end(achieved, reached)
    # The readout measured the whole drawing at the finest level: the darkest the bake can reach.
    assert res["readout"] >= achieved[0].max() - 0.005  # float canvas vs 8-bit images

    # Colour path: two inks make a colour TAM whose strokes carry the materials' display colours; the
    # early tones are navy (blue over red), the late ones take on the brown cross-hatching; and each
    # coarser level follows the same path (decimation then prefix keeps the hue, Section 4).
    assert res["is_color"] is True
    assert res["stroke_colors"] == res["expected_colors"]
    rgb = np.array(res["mean_rgb"]) / 255.0  # (L, T, 3)
    chroma = rgb - rgb.mean(axis=2, keepdims=True)
    first_brown = res["first_brown"]
    assert 0 < first_brown < TONES - 1
    assert np.all(rgb[0, :first_brown, 2] > rgb[0, :first_brown, 0])  # navy: blue above red
    warmth = rgb[0, :, 0] - rgb[0, :, 2]
    assert warmth[-1] > warmth[first_brown - 1] + 0.02
    for lv in range(1, LEVELS):
        assert np.abs(chroma[lv] - chroma[0]).max() < 0.03, (lv, np.abs(chroma[lv] - chroma[0]).max())

    assert res["after_undo"] == []
    assert res["after_redo"] == res["bytes"]

    # A fresh process reads the TAM back bit-exactly, exports the same bytes, and renders the same pixels.
    export = tmp_path / "exported.tam"
    run = run_bpy(RELOAD, args=[str(blend), str(out), str(export)], user_dirs=blender_user_dirs)
    again = run.result
    assert again["bytes"] == res["bytes"]
    assert again["exported"] == res["bytes"]
    assert again["canvas_tam"] is True
    assert again["preview"] == [256, 256]
    assert res["engine"] is True
    before, after = read_png(out / "before.png"), read_png(out / "after.png")
    assert np.array_equal(before, after)
    assert before[..., :3].min() < 128  # something was hatched


READOUT = (
    ARTIST_PRELUDE
    + r"""
from tam_hatching.core.replay import darkest_reached

bpy.ops.wm.read_homefile(use_empty=True)
canvas = new_canvas()
seen = []


def probe(_scene, depsgraph):
    seen.append([o.name for o in gpen.changed_canvases(depsgraph)])


bpy.app.handlers.depsgraph_update_post.append(probe)
first = hatching(120, seed=21, radius=0.02)
draw(canvas, first)
canvas.data.update_tag()
bpy.context.view_layer.update()
# Blender 4.5 as a module hangs at exit with a handler of this script still registered: remove it.
bpy.app.handlers.depsgraph_update_post.remove(probe)
res = {"handler_saw": seen[-1] if seen else None}
a = gpen.update_readout(canvas, 64)
res["first"] = [a.measured, a.darkness]
res["first_core"] = darkest_reached(
    bake.prepare_strokes(gpen.read_drawing(canvas), 64).strokes, 64)
# More strokes at the end: only they are measured (the state carries on).
draw(canvas, first + hatching(80, seed=22, radius=0.02))
b = gpen.update_readout(canvas, 64, budget=0.0)  # one stroke a slice at most
res["resumed_from"] = b.measured
b = gpen.update_readout(canvas, 64)
res["second"] = [b.measured, b.darkness]
# An erased stroke (not at the end): measured again from the start.
draw(canvas, first[1:])
c = gpen.update_readout(canvas, 64, budget=0.0)
res["restarted_at"] = c.measured
emit(res)
"""
)


def test_live_tone_readout(blender_user_dirs: UserDirs) -> None:
    res = run_bpy(READOUT, user_dirs=blender_user_dirs).result
    assert res["handler_saw"] == ["TAM Canvas"]
    assert res["first"][0] == 120
    assert abs(res["first"][1] - res["first_core"]) < 1e-3  # float canvas vs the 8-bit image
    assert res["resumed_from"] == 121  # the first 120 were kept, one new stroke measured in the slice
    assert res["second"][0] == 200 and res["second"][1] > res["first"][1]
    assert res["restarted_at"] == 1
