"""Blender snippet of tests/authoring/test_scripting.py (CONTRACT), run after artist_prelude (or
scripting/installed_prelude).
"""

from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from ..artist_prelude import (
        draw,
        gpen,
        hatching,
        sys,
        tam_assets,
    )
    from ..child import bpy, emit

out = sys.argv[1]
bpy.ops.wm.read_homefile(use_empty=True)
res: dict[str, Any] = {"version": list(bpy.app.version)}
bpy.ops.tam.new_canvas()
canvas = bpy.context.view_layer.objects.active
res["canvas"] = canvas.type
draw(canvas, hatching(150, seed=11, radius=0.03))
before = gpen.stroke_snapshot(canvas)
bpy.ops.tam.bake_grease_pencil(tones=4, resolution=32, levels=2, unreached="KEEP")
res["unchanged"] = gpen.stroke_snapshot(canvas) == before
ng = canvas.tam_hatching.tam
res["sizes"] = list(tam_assets.tam_from_block(ng).sizes)
bpy.ops.tam.export(filepath=out + "/drawn.tam")
bpy.ops.tam.import_tam(filepath=out + "/drawn.tam")
back = bpy.context.scene[tam_assets.ACTIVE_KEY]
res["import_same_bytes"] = back != ng and tam_assets.tam_bytes(back) == tam_assets.tam_bytes(ng)
res["module"] = tam_assets.__name__
res["cache"] = str(tam_assets.cache_dir())
emit(res)
