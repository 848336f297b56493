"""Blender snippet of tests/assets/test_assets.py (BUILTINS), run after artist_prelude."""

from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from ..artist_prelude import (
        jobs,
        tam_assets,
    )
    from ..child import bpy, emit

bpy.ops.wm.read_homefile(use_empty=True)
res: dict[str, Any] = {"cache": str(tam_assets.cache_dir())}
bpy.ops.tam.add_builtin(builtin="color_stipple", tones=4, resolution=32, levels=1)
res["first_report"] = jobs.REPORTS[-1][1]
ng = tam_assets.active_tam(bpy.context)
res["name"], res["info"] = ng.name, tam_assets.info(ng)
res["stored_bytes"] = len(tam_assets.tam_bytes(ng))
res["files"] = sorted(p.name for p in tam_assets.cache_dir().glob("*.tam"))
bpy.ops.tam.add_builtin(builtin="color_stipple", tones=4, resolution=32, levels=1)
# Read from the cache, not made and written again: the file keeps its time stamp.
res["written"] = {p.name: p.stat().st_mtime_ns for p in tam_assets.cache_dir().glob("*.tam")}
res["reused"] = tam_assets.active_tam(bpy.context) == ng and len(tam_assets.all_tams()) == 1
res["report"] = jobs.REPORTS[-1][1]
emit(res)
