"""Lapped patches made on render in the viewports: the Rendered viewport (rendered_viewport.py) and the
Solid preview (solid_overlay.py) draw a torus without a UV map through the same patches as F12, made once
on the cache refresh that first needs them; with the setting off both show the box projection, as F12
does; the mesh data stays as it was.
"""

from __future__ import annotations

import numpy as np
import pytest

from helpers.blender import run_bpy
from helpers.form import TORUS_VIEW, angle_error, grid, hatched, interior
from helpers.render_scene import SCENE_PRELUDE, darkness, read_png, tam_file
from helpers.snippets import snippet

pytestmark = pytest.mark.blender

RES = 480
STEP = 4

VIEWPORTS = (
    SCENE_PRELUDE + snippet("lapped_viewport/torus_head") + TORUS_VIEW + snippet("lapped_viewport/viewports")
)


@pytest.mark.slow
def test_viewports_draw_the_patches_f12_draws(tmp_path, tmp_path_factory, blender_user_dirs):
    tam = tam_file(tmp_path_factory)
    args = [str(tam), str(tmp_path), str(RES), str(STEP)]
    env = {"TAM_HATCHING_CACHE": str(tmp_path / "cache")}
    run = run_bpy(VIEWPORTS, args=args, user_dirs=blender_user_dirs, env=env)
    r = run.result
    assert r["unchanged"]  # nothing written to the mesh
    directions = np.array(r["directions"])
    inside = interior(np.isfinite(directions[0]))
    figures = {}
    for name in ("f12", "rendered", "solid", "f12 box", "rendered box", "solid box"):
        d = darkness(r[name])
        mask = inside & grid(hatched(d), STEP, inside.shape)
        figures[name] = float(np.median(angle_error(d, directions, mask, STEP)))
    diffs = {
        name: int(np.abs(read_png(r[name])[..., :3].astype(int) - read_png(r[ref])[..., :3]).max())
        for name, ref in (
            ("rendered", "f12"),
            ("solid", "f12"),
            ("rendered box", "f12 box"),
            ("solid box", "f12 box"),
        )
    }
    seconds = {k: round(v, 2) for k, v in r.items() if "seconds" in k}
    print({k: round(v, 2) for k, v in figures.items()}, diffs, seconds)
    # Made once, by the viewport's first update; the Solid preview and F12 then take them from memory.
    viewport_out, f12_out = run.stdout.split("-- viewport")[1].split("-- subsurf")[0].split("-- f12")
    made = "lapped patches for 'Torus' on render"
    assert viewport_out.count(made) == 1 and made not in f12_out
    assert r["second update seconds"] < r["first update seconds"] / 4
    # Both viewports draw F12's strokes (to the rounding of the readback), along the form; with the
    # setting off the box projection of F12 (test_lapped_on_render: 7 against 25 degrees).
    assert max(diffs.values()) <= 1, diffs
    for name in ("f12", "rendered", "solid"):
        assert figures[name] <= 15.0, figures
    for name in ("f12 box", "rendered box", "solid box"):
        assert figures[name] > 20.0, figures
    subsurf, sculpt = run.stdout.split("-- subsurf")[1].split("-- sculpt")
    assert subsurf.count("'Torus' has no UV map and modifiers that change its topology") == 1
    assert r["subsurf lapped"] == [False]
    # A sculpted mesh keeps its last patches without making new ones until it leaves sculpt mode.
    sculpt, dragging = sculpt.split("-- stroke scale")
    sculpting, leaving = sculpt.split("-- object mode")
    assert r["sculpt lapped"] == [True] and made not in sculpting
    assert r["object mode lapped"] == [True] and leaving.count(made) == 1
    # Dragged: the last patches stand in, nothing made until the timer, then made once, as F12's.
    dragging, settled = dragging.split("-- settled")
    assert r["dragged lapped"] == [True] and r["timer"] and made not in dragging
    assert r["draw updates"] and settled.count(made) == 1
    f12_35 = read_png(r["f12 3.5"])[..., :3]
    assert np.abs(read_png(r["rendered 3.5"]).astype(int) - f12_35).max() <= 1
    standing_in = float(np.abs(darkness(r["rendered dragged"]) - darkness(r["f12 3.5"])).mean())
    print("stand-ins against F12 at the new scale:", round(standing_in, 3))
    assert standing_in > 0.05
