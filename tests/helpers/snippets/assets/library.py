"""Blender snippet of tests/assets/test_assets.py (LIBRARY), run after artist_prelude."""

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from ..artist_prelude import (
        digest,
        np,
        select_only,
        sys,
        tam_assets,
    )
    from ..child import bpy, emit

lib, png_dir = sys.argv[1], sys.argv[2]
bpy.ops.wm.read_homefile(use_empty=True)
res = {}
bpy.ops.tam.generate(style="crosshatch", tones=8, resolution=64, levels=2, seed=3, tam_name="Cross")
ng = tam_assets.find_tam("Cross")
res["generated"] = ng is not None and ng == bpy.context.scene[tam_assets.ACTIVE_KEY]
bpy.ops.tam.mark_asset(tam_name="Cross")
res["asset"] = ng.asset_data is not None
res["tags"] = sorted(t.name for t in ng.asset_data.tags)
res["description"] = ng.asset_data.description
p = ng.preview
res["preview_size"] = list(p.image_size)
px = np.empty(p.image_size[0] * p.image_size[1] * 4, np.float32)
p.image_pixels_float.foreach_get(px)
px = px.reshape(p.image_size[1], p.image_size[0], 4)
# The ramp runs light to dark, left to right.
res["ramp"] = [float(px[:, :32, :3].mean()), float(px[:, -32:, :3].mean())]
res["icon_size"] = list(p.icon_size)
res["bytes"] = digest(tam_assets.tam_bytes(ng))

# An object using the TAM, in a collection another file can link and override.
props = bpy.data.collections.new("Props")
bpy.context.scene.collection.children.link(props)
mesh = bpy.data.meshes.new("Plane")
mesh.from_pydata([(-1, -1, 0), (1, -1, 0), (1, 1, 0), (-1, 1, 0)], [], [(0, 1, 2, 3)])
plane = bpy.data.objects.new("Plane", mesh)
props.objects.link(plane)
plane.tam_hatching.tam = ng

# PNG stack out and back in: the same images.
select_only()
bpy.ops.tam.export_png(directory=png_dir, tam_name="Cross")
bpy.ops.tam.import_png(directory=png_dir)
back = tam_assets.active_tam(bpy.context)
a, b = tam_assets.tam_from_block(ng), tam_assets.tam_from_block(back)
res["png_roundtrip"] = all(np.array_equal(x, y) for x, y in zip(a.images, b.images, strict=True))
res["png_tones"] = bool(np.allclose(a.tones, b.tones))
bpy.data.node_groups.remove(back)
bpy.ops.wm.save_as_mainfile(filepath=lib)
emit(res)
