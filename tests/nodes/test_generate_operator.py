"""The generate operator: stroke shape fields reach the TAM; bad shape input is refused with nothing made."""

from __future__ import annotations

import numpy as np
import pytest
from PIL import Image

from helpers.artist import ARTIST_PRELUDE

pytestmark = pytest.mark.blender

SCRIPT = (
    ARTIST_PRELUDE
    + r"""
mark = sys.argv[1]
bpy.ops.wm.read_homefile(use_empty=True)
res = {}
common = dict(style="hatch", tones=4, resolution=32, levels=1, seed=2, custom_strokes=True)
bpy.ops.tam.generate(**common, taper=0.1, taper_length=0.3, pressure="0.8, 1, 0.6", curvature=0.04,
                     wobble=0.01, shadow_width=1.5, stroke_image=mark, tam_name="Shaped")
tam = tam_assets.tam_from_block(tam_assets.find_tam("Shaped"))
keys = ("taper", "taper_length", "pressure", "curvature", "wobble", "shadow_width", "image")
res["params"] = {k: tam.params[k] for k in keys}
res["achieved"] = tam.achieved.tolist()
for case, kw in {
    "pressure": dict(pressure="1, x"),
    "image": dict(stroke_image="/nonexistent/mark.png"),
}.items():
    n = len(bpy.data.node_groups)
    try:
        bpy.ops.tam.generate(**common, **kw, tam_name="Bad")
        res[case] = "generated"
    except RuntimeError as exc:
        res[case] = str(exc)
    res[case + "_new"] = len(bpy.data.node_groups) - n
emit(res)
"""
)


def test_generate_operator_takes_stroke_shapes(bpy_run, tmp_path):
    mark = tmp_path / "mark.png"
    img = np.full((8, 32), 255, np.uint8)
    img[2:6] = 20
    Image.fromarray(img).save(mark)
    res = bpy_run(SCRIPT, args=[str(mark)]).result
    assert res["params"] == {
        "taper": pytest.approx(0.1),
        "taper_length": pytest.approx(0.3),
        "pressure": pytest.approx([0.8, 1.0, 0.6]),
        "curvature": pytest.approx(0.04),
        "wobble": pytest.approx(0.01),
        "shadow_width": pytest.approx(1.5),
        "image": str(mark),
    }
    achieved = res["achieved"][0]
    assert achieved == sorted(achieved) and achieved[-1] > 0.3, achieved  # the marks were drawn
    assert "pressure" in res["pressure"] and res["pressure_new"] == 0
    assert "does not exist" in res["image"] and res["image_new"] == 0
