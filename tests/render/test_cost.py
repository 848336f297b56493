"""No scheme/option combination costs many times what the plain scheme costs on the same scene.

A combination that looks harmless (the threshold scheme with a modulation image once cost 20x either part
alone) hides in benchmarks of the plain case.  This test renders a sphere filling the frame with every
combination of scheme x modulation x lighting x shadows x lines, and with supersampling, each against the
plain scheme in the same process, interleaved, and compares the median of the ratios: no absolute time is
asserted, and other processes' load falls on both sides of every ratio.  Speed figures: scripts/bench render.
"""

from __future__ import annotations

import pytest

from helpers.blender import run_bpy
from helpers.render_scene import SCENE_PRELUDE, tam_file
from helpers.snippets import snippet

pytestmark = pytest.mark.blender

# "A few times": a real cliff is an order of magnitude; the cheapest plain case plus shadows or lines
# legitimately costs up to about twice as much.
MAX_RATIO = 4.0
PAIRS = 5

COSTS = SCENE_PRELUDE + snippet("cost/costs")


@pytest.mark.slow
def test_no_combination_costs_many_times_the_plain_scheme(tmp_path_factory, blender_user_dirs):
    ratios = run_bpy(
        COSTS, args=[str(tam_file(tmp_path_factory)), str(PAIRS)], user_dirs=blender_user_dirs, timeout=900
    ).result
    assert len(ratios) == 3 * 15 + 2 + 3
    for name, r in sorted(ratios.items(), key=lambda kv: -kv[1])[:5]:
        print(f"{name}: {r:.2f}x the plain scheme")
    slow = {name: round(r, 2) for name, r in ratios.items() if r > MAX_RATIO}
    assert not slow, f"combinations costing more than {MAX_RATIO}x the plain scheme: {slow}"
