"""Blender snippet of tests/render/test_solid_overlay.py (REGISTRATION)."""

from typing import TYPE_CHECKING

from mathutils import Matrix, Vector

import tam_hatching
from tam_hatching.render import pipeline
from tam_hatching.render import solid_overlay as vp

if TYPE_CHECKING:
    from ..child import bpy, emit


def probe():
    h = bpy.app.handlers
    return {"handle": len(vp._handle), "app": [fn in getattr(h, name) for name, fn in vp._APP_HANDLERS]}


r = {"before": probe(), "cycles": []}

# The depth pull: x, y and w untouched; depth moves toward the eye by DEPTH_PULL of the distance
# (perspective) or of the view width (orthographic).


def ndc_z(proj, dist):
    c = proj @ Vector((0.3, -0.2, -dist, 1.0))
    return c.z / c.w, c


persp = pipeline._perspective(0.8, 0.1, 100.0)
ortho = pipeline._ortho(5.0, 0.1, 100.0)
pulls = {}
for name, proj in (("persp", persp), ("ortho", ortho)):
    pulled = vp.preview_view(Matrix.Identity(4), proj).proj
    same_rows = all(tuple(pulled[i]) == tuple(proj[i]) for i in (0, 1, 3))
    z0, _ = ndc_z(proj, 10.0)
    z1, _ = ndc_z(pulled, 10.0)
    # The distance whose unpulled depth is the pulled depth of 10: bisect.
    lo, hi = 5.0, 10.0
    for _ in range(60):
        mid = (lo + hi) / 2
        lo, hi = (mid, hi) if ndc_z(proj, mid)[0] < z1 else (lo, mid)
    pulls[name] = {"rows_kept": same_rows, "closer": z1 < z0, "pull": round(10.0 - lo, 6)}
r["pulls"] = pulls
r["depth_pull"] = vp.DEPTH_PULL
for _ in range(2):
    tam_hatching.register()
    on = probe()
    handle = vp._handle[0]
    scene = bpy.context.scene
    on["default"] = scene.tam_hatching.use_solid_preview
    # No TAM of its own anywhere: nothing is read, the default TAM is never generated.
    bpy.ops.mesh.primitive_cube_add()
    dg = bpy.context.evaluated_depsgraph_get()
    state = vp.state_for(dg)
    vp.refresh(state, dg)
    on["items"], on["arrays"] = len(state.cache.items), len(state.cache.arrays)
    on["default_tams"] = pipeline.builtin_default.cache_info().currsize
    state.dirty = True
    vp._refresh_stale()  # the timer a stale first draw asks for
    on["timer_refreshed"] = not state.dirty
    tam_hatching.unregister()
    off = probe()
    try:
        bpy.types.SpaceView3D.draw_handler_remove(handle, "WINDOW")
        off["handle_still_there"] = True
    except ValueError:
        off["handle_still_there"] = False
    off["states"] = len(vp._STATES)
    r["cycles"].append({"on": on, "off": off})
emit(r)
