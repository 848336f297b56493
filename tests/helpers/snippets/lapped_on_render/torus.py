"""Blender snippet of tests/render/test_lapped_on_render.py (TORUS), run after scene_prelude,
lapped_on_render/torus_head, form/torus_view_prelude and form/principal_directions_prelude.
"""

import os
import time
from pathlib import Path
from typing import TYPE_CHECKING

from tam_hatching.render import mesh_batches

if TYPE_CHECKING:
    from ..child import bpy, emit
    from ..form.principal_directions_prelude import principal_directions
    from ..form.torus_view_prelude import add_torus
    from ..scene_prelude import add_sun, math, render_png, scene
    from .torus_head import out, step

add_sun(theta=math.radians(50), phi=math.radians(30))
torus = add_torus()


def state(mesh):
    # Every attribute's bytes (mesh_batches.geometry_key hashes them all), the UV maps, the names.
    return [mesh_batches.geometry_key(mesh), len(mesh.uv_layers), sorted(a.name for a in mesh.attributes)]


def timed_render(name):
    t0 = time.perf_counter()
    path = render_png(f"{out}/{name}.png")
    return path, time.perf_counter() - t0


r = {"directions": principal_directions(torus, step).tolist(), "setting": scene.tam_hatching.lapped_on_render}
before = state(torus.data)
r["first"], r["first seconds"] = timed_render("first")  # the default: patches made on render
r["again"], r["again seconds"] = timed_render("again")
r["unchanged"] = state(torus.data) == before
folder = Path(os.environ["TAM_HATCHING_CACHE"]) / "lapped"
r["cache files"] = sorted(p.name for p in folder.glob("*.npz"))
scene.tam_hatching.lapped_on_render = False
r["box"] = render_png(f"{out}/box.png")
# A Subdivision Surface before an Armature changes the topology and may move the mesh: the box projection,
# with a note (a still stack gets patches made on its evaluated mesh: test_lapped_evaluated.py).
subsurf = torus.modifiers.new("subsurf", "SUBSURF")
armature = torus.modifiers.new("armature", "ARMATURE")
scene.tam_hatching.lapped_on_render = True
r["subsurf"] = render_png(f"{out}/subsurf.png")
scene.tam_hatching.lapped_on_render = False
r["subsurf box"] = render_png(f"{out}/subsurf_box.png")
torus.modifiers.remove(subsurf)
torus.modifiers.remove(armature)
# Unwrap for Hatching writes the same patches onto the mesh: the same strokes.
bpy.ops.object.select_all(action="DESELECT")
torus.select_set(True)
bpy.context.view_layer.objects.active = torus
r["unwrap"] = sorted(bpy.ops.tam.unwrap_for_hatching(method="LAPPED"))
r["operator"] = render_png(f"{out}/operator.png")
emit(r)
