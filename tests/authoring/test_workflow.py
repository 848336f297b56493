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
from helpers.snippets import snippet

pytestmark = pytest.mark.blender

TONES = 15  # darkest target 15/16
RESOLUTION = 128
LEVELS = 3
NAVY = (0.004, 0.008, 0.045, 1.0)  # scene-linear material colours
BROWN = (0.045, 0.01, 0.002, 1.0)

SESSION = ARTIST_PRELUDE + snippet("workflow/session")

RELOAD = ARTIST_PRELUDE + snippet("workflow/reload")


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


READOUT = ARTIST_PRELUDE + snippet("workflow/readout")


def test_live_tone_readout(blender_user_dirs: UserDirs) -> None:
    res = run_bpy(READOUT, user_dirs=blender_user_dirs).result
    assert res["handler_saw"] == ["TAM Canvas"]
    assert res["first"][0] == 120
    assert abs(res["first"][1] - res["first_core"]) < 1e-3  # float canvas vs the 8-bit image
    assert res["resumed_from"] == 121  # the first 120 were kept, one new stroke measured in the slice
    assert res["second"][0] == 200 and res["second"][1] > res["first"][1]
    assert res["restarted_at"] == 1
