"""Blender snippet of tests/render/test_tone.py (FIDELITY), run after scene_prelude."""

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from ..child import emit
    from ..scene_prelude import (
        add_camera,
        add_plane,
        add_sun,
        darkness_of,
        load_tam,
        math,
        render_png,
        setup_render,
        sys,
    )

tam_path, scheme, out = sys.argv[1], sys.argv[2], sys.argv[3]
scheme, _, layout = scheme.partition(":")
setup_render(res=128)
tam = load_tam(tam_path)
plane_size = 20.0
# One TAM tile across the view at distance 1, two at 2, four at 4: 1, 2, 4 texels of the 128-texel finest
# level per pixel, so levels 0, 1 and 2 are used, each on whole tiles.
plane = add_plane(size=plane_size, tam=tam, scheme=scheme, scale=plane_size / (1.0 * 36.0 / 50.0))
plane.tam_hatching.volume_layout = layout or "full"
# Whole tiles, so the mean is the column's tone exactly: patches (tile_variation) show parts of tiles, whose
# tone is the column's only up to the TAM's local unevenness; test_repetition checks their mean tone.
plane.tam_hatching.tile_variation = False
cam = add_camera()
sun = add_sun()
rows = []
for dist in (1.0, 2.0, 4.0):
    cam.location = (0.0, 0.0, dist)
    # Column tones (k / 16 = 4k / 64) and targets midway between two columns (k / 16 + 1 / 128): fine tone
    # must come from blending neighbouring columns, not from snapping to one.
    for d in sorted([k / 16 for k in range(17)] + [k / 16 + 1 / 128 for k in range(16)]):
        sun.rotation_euler = (math.acos(1.0 - d), 0.0, 0.0)
        png = render_png(f"{out}/{scheme}_{dist}_{d:.4f}.png")
        rows.append([dist, d, float(darkness_of(png).mean())])
emit(rows)
