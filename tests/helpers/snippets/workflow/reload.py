"""Blender snippet of tests/authoring/test_workflow.py (RELOAD), run after artist_prelude."""

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from ..artist_prelude import (
        digest,
        render,
        select_only,
        sys,
        tam_assets,
    )
    from ..child import bpy, emit

blend, out, export = sys.argv[1], sys.argv[2], sys.argv[3]
bpy.ops.wm.open_mainfile(filepath=blend)
res = {}
ng = bpy.data.objects["Cube"].tam_hatching.tam
res["bytes"] = digest(tam_assets.tam_bytes(ng))
res["canvas_tam"] = bpy.data.objects["TAM Canvas"].tam_hatching.tam == ng
res["preview"] = list(ng.preview.image_size) if ng.preview else None
select_only(bpy.data.objects["Cube"])
bpy.ops.tam.export(filepath=export)
res["exported"] = digest(open(export, "rb").read())  # noqa: SIM115
render(out + "/after.png")
emit(res)
