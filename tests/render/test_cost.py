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

pytestmark = pytest.mark.blender

# "A few times": a real cliff is an order of magnitude; the cheapest plain case plus shadows or lines
# legitimately costs up to about twice as much.
MAX_RATIO = 4.0
PAIRS = 5

COSTS = (
    SCENE_PRELUDE
    + r"""
import itertools
import statistics
import time

setup_render(res=256)
bpy.ops.mesh.primitive_uv_sphere_add(segments=48, ring_count=24, radius=1.0)
ob = bpy.context.object
bpy.ops.object.shade_smooth()
ob.tam_hatching.tam = load_tam(sys.argv[1])
add_camera(location=(0.0, -2.8, 0.0), rotation=(math.radians(90), 0.0, 0.0))
aim_sun(add_sun(), (0.5, 1.0, -0.6))
img = bpy.data.images.new("mod", 256, 128)
rng = np.random.default_rng(3)
px = np.ones((128, 256, 4), np.float32)
px[..., :3] = rng.uniform(0.3, 1.0, (128, 256, 1))
img.pixels.foreach_set(px.ravel())
s = scene.tam_hatching
s.shadow_size = 512  # about the frame's size: shadows cost what they do at any resolution


def configure(scheme, mod, lighting, shadows, lines, ss):
    ob.tam_hatching.scheme = scheme
    ob.tam_hatching.modulation_image = img if mod else None
    ob.tam_hatching.lighting = lighting
    s.use_shadows, s.use_lines, s.supersample = shadows, lines, ss


def seconds(config):
    configure(*config)
    t0 = time.perf_counter()
    bpy.ops.render.render()
    return time.perf_counter() - t0


def ratio(config, base):
    seconds(config), seconds(base)  # warm-up: shader variants, textures
    r = []
    for _ in range(int(sys.argv[2])):
        b = seconds(base)
        r.append(seconds(config) / b)
    return statistics.median(r)


out = {}
for scheme in ("VOLUME", "THRESHOLD", "BLEND6"):
    plain = (scheme, False, "PIXEL", False, False, 1)
    if scheme != "VOLUME":
        out[f"{scheme} vs VOLUME"] = ratio(plain, ("VOLUME",) + plain[1:])
    for mod, lighting, shadows, lines in itertools.product((False, True), ("PIXEL", "VERTEX"), (False, True),
                                                           (False, True)):
        config = (scheme, mod, lighting, shadows, lines, 1)
        if config != plain:
            out[" ".join(map(str, config))] = ratio(config, plain)
    # Supersampling draws 4x the pixels: against the plain scheme supersampled too.
    out[f"{scheme} all options, supersample 2"] = ratio((scheme, True, "PIXEL", True, True, 2),
                                                          plain[:5] + (2,))
emit(out)
"""
)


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
