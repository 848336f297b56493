"""Blender snippet of tests/assets/test_generate_operator.py (LEVELS_CAP), run after artist_prelude."""

from typing import TYPE_CHECKING, Any

from tam_hatching.render.shaders import MAX_LEVELS

if TYPE_CHECKING:
    from ..artist_prelude import (
        sys,
        tam_assets,
    )
    from ..child import bpy, emit

bpy.ops.wm.read_homefile(use_empty=True)
scene = bpy.context.scene
res: dict[str, Any] = {"max": MAX_LEVELS, "hard_max": {}}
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
