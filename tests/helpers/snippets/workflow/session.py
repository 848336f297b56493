"""Blender snippet of tests/authoring/test_workflow.py (SESSION), run after artist_prelude."""

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from ..artist_prelude import (
        digest,
        draw,
        engine_available,
        gp_material,
        gpen,
        hatching,
        jobs,
        json,
        measure,
        new_canvas,
        np,
        render,
        select_only,
        setup_render,
        srgb,
        sys,
        tam_assets,
        time,
    )
    from ..child import bpy, emit

blend, out = sys.argv[1], sys.argv[2]
P = json.loads(sys.argv[3])
NAVY, BROWN = tuple(P["navy"]), tuple(P["brown"])
bpy.ops.wm.read_homefile(use_empty=False)  # the start-up scene: cube, camera, light
scene = bpy.context.scene
cube = bpy.data.objects["Cube"]
res = {}

# Nothing to bake yet: the operator is not even available.
select_only(cube)
res["poll_without_canvas"] = bpy.ops.tam.bake_grease_pencil.poll()

canvas = new_canvas()
res["canvas"] = {
    "type": canvas.type,
    "active": bpy.context.view_layer.objects.active == canvas,
    "layers": [layer.name for layer in canvas.data.layers],
    "guide_locked": canvas.data.layers[gpen.GUIDE_LAYER].lock,
}
canvas.data.materials.append(gp_material("Navy", NAVY))
canvas.data.materials.append(gp_material("Brown", BROWN))
navy_slot, brown_slot = len(canvas.data.materials) - 2, len(canvas.data.materials) - 1
# Light hatching in navy first, then brown cross-hatching over it: 1,500 strokes in drawing order.
strokes = hatching(900, seed=1, angle=40, radius=0.009, material=navy_slot) + hatching(
    600, seed=2, angle=-50, radius=0.009, material=brown_slot
)
draw(canvas, strokes)
before = gpen.stroke_snapshot(canvas)
res["drawn"] = len(canvas.data.layers["Strokes"].frames[0].drawing.strokes)

# The live readout measures what a bake would reach at the finest level.
state = gpen.update_readout(canvas, P["resolution"])
res["readout"] = state.darkness

select_only(cube, canvas, active=canvas)
# Background Blender pushes no undo steps for operators by itself: push them as the interface would.
bpy.ops.ed.undo_push(message="before bake")
t0 = time.perf_counter()
result = bpy.ops.tam.bake_grease_pencil(tones=P["tones"], resolution=P["resolution"], levels=P["levels"])
res["bake_seconds"] = time.perf_counter() - t0
res["bake_result"] = sorted(result)
res["reports"] = jobs.REPORTS[-3:]
after = gpen.stroke_snapshot(canvas)
res["strokes_unchanged"] = before == after
res["snapshot_keys"] = sorted(before)

ng = canvas.tam_hatching.tam
tam = tam_assets.tam_from_block(ng)
res["tam_name"] = ng.name
res["cube_has_it"] = cube.tam_hatching.tam == ng
res["is_color"] = tam.is_color
res["sizes"] = list(tam.sizes)
res["tones"] = tam.tones.tolist()
res["achieved"] = tam.achieved.tolist()
res["reached"] = tam.reached.tolist()
res["tone_nesting"] = measure.tone_nesting_violations(tam)
res["scale_nesting"] = measure.scale_nesting_violations(tam)
res["stroke_count"] = len(tam.stroke_columns)
res["stroke_colors"] = np.unique(np.round(tam.strokes.colors, 6), axis=0).tolist()
res["expected_colors"] = sorted([srgb(NAVY[:3]).round(6).tolist(), srgb(BROWN[:3]).round(6).tolist()])
# Mean colour of each image, per level: the colour path through the tones.
res["mean_rgb"] = [
    [img[t].reshape(-1, 3).mean(axis=0).tolist() for t in range(len(tam.tones))] for img in tam.images
]
res["first_brown"] = int(tam.stroke_columns[900:, 0].min())
res["bytes"] = digest(tam_assets.tam_bytes(ng))

# Undo takes the bake back, redo restores it bit for bit.
bpy.ops.ed.undo_push(message="Bake TAM")
bpy.ops.ed.undo()
res["after_undo"] = [g.name for g in tam_assets.all_tams()]
bpy.ops.ed.redo()
ng = tam_assets.find_tam(res["tam_name"])
res["after_redo"] = digest(tam_assets.tam_bytes(ng)) if ng else None

res["engine"] = engine_available()
setup_render(out + "/before.png", res=64)
render(out + "/before.png")
bpy.ops.wm.save_as_mainfile(filepath=blend)
emit(res)
