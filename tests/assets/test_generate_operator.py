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


LEVELS_CAP = (
    ARTIST_PRELUDE
    + r"""
from tam_hatching.core import tamfile
from tam_hatching.render.shaders import MAX_LEVELS
bpy.ops.wm.read_homefile(use_empty=True)
scene = bpy.context.scene
res = {"max": MAX_LEVELS, "hard_max": {}}
for op in (bpy.ops.tam.generate, bpy.ops.tam.add_builtin, bpy.ops.tam.bake_grease_pencil):
    res["hard_max"][op.idname()] = op.get_rna_type().properties["levels"].hard_max
wm = bpy.context.window_manager.tam_hatching
for owner, name in ((wm, "gen_levels"), (wm, "bake_levels"), (scene.tam_hatching, "default_levels")):
    res["hard_max"][name] = owner.bl_rna.properties[name].hard_max
    setattr(owner, name, 8)  # more than the shaders take: capped
    res[name] = getattr(owner, name)
# Asked for 8 levels, the operator makes what the shaders take, and it renders.
bpy.ops.tam.generate(style="hatch", tones=2, resolution=256, levels=8, seed=1, tam_name="Capped")
tam = tam_assets.tam_from_block(tam_assets.find_tam("Capped"))
res["sizes"] = list(tam.sizes)
scene.render.engine = "TAM_HATCHING"
scene.render.resolution_x = scene.render.resolution_y = 32
bpy.ops.mesh.primitive_plane_add()
bpy.context.object.tam_hatching.tam = tam_assets.find_tam("Capped")
cam = bpy.data.objects.new("cam", bpy.data.cameras.new("cam"))
cam.location = (0.0, 0.0, 3.0)
scene.collection.objects.link(cam)
scene.camera = cam
scene.render.filepath = sys.argv[1] + "/capped.png"
bpy.ops.render.render(write_still=True)
emit(res)
"""
)


@pytest.mark.slow
def test_levels_are_capped_at_what_the_shaders_take(bpy_run, tmp_path):
    res = bpy_run(LEVELS_CAP, args=[str(tmp_path)]).result
    cap = res["max"]
    print("levels cap", cap, res)
    # Every Levels option: generate, built-in TAMs, the bake, the sidebar's two, the scene's default.
    assert set(res["hard_max"].values()) == {cap} and len(res["hard_max"]) == 6
    assert res["gen_levels"] == res["bake_levels"] == res["default_levels"] == cap
    assert res["sizes"] == [256 >> k for k in range(cap)]
    img = np.asarray(Image.open(tmp_path / "capped.png").convert("L"))
    assert img.min() < 128  # the capped TAM renders strokes
