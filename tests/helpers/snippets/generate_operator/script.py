"""Blender snippet of tests/assets/test_generate_operator.py (SCRIPT), run after artist_prelude."""

from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from ..artist_prelude import (
        sys,
        tam_assets,
    )
    from ..child import bpy, emit

mark = sys.argv[1]
bpy.ops.wm.read_homefile(use_empty=True)
res: dict[str, Any] = {}
common = {"style": "hatch", "tones": 4, "resolution": 32, "levels": 1, "seed": 2, "custom_strokes": True}
bpy.ops.tam.generate(
    **common,
    taper=0.1,
    taper_length=0.3,
    pressure="0.8, 1, 0.6",
    curvature=0.04,
    wobble=0.01,
    shadow_width=1.5,
    stroke_image=mark,
    tam_name="Shaped",
)
tam = tam_assets.tam_from_block(tam_assets.find_tam("Shaped"))
keys = ("taper", "taper_length", "pressure", "curvature", "wobble", "shadow_width", "image")
res["params"] = {k: tam.params[k] for k in keys}
res["achieved"] = tam.achieved.tolist()
for case, kw in {
    "pressure": {"pressure": "1, x"},
    "image": {"stroke_image": "/nonexistent/mark.png"},
}.items():
    n = len(bpy.data.node_groups)
    try:
        bpy.ops.tam.generate(**common, **kw, tam_name="Bad")
        res[case] = "generated"
    except RuntimeError as exc:
        res[case] = str(exc)
    res[case + "_new"] = len(bpy.data.node_groups) - n
emit(res)
