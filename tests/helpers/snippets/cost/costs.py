"""Blender snippet of tests/render/test_cost.py (COSTS), run after scene_prelude."""

import itertools
import statistics
import time
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from ..child import bpy, emit
    from ..scene_prelude import (
        add_camera,
        add_sun,
        aim_sun,
        load_tam,
        math,
        np,
        scene,
        setup_render,
        sys,
    )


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
        out[f"{scheme} vs VOLUME"] = ratio(plain, ("VOLUME", *plain[1:]))
    for mod, lighting, shadows, lines in itertools.product(
        (False, True), ("PIXEL", "VERTEX"), (False, True), (False, True)
    ):
        config = (scheme, mod, lighting, shadows, lines, 1)
        if config != plain:
            out[" ".join(map(str, config))] = ratio(config, plain)
    # Supersampling draws 4x the pixels: against the plain scheme supersampled too.
    out[f"{scheme} all options, supersample 2"] = ratio(
        (scheme, True, "PIXEL", True, True, 2), (*plain[:5], 2)
    )
emit(out)
