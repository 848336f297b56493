"""Blender snippet of tests/assets/test_assets.py (USE), run after artist_prelude."""

from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from ..artist_prelude import (
        digest,
        engine_available,
        render,
        select_only,
        setup_render,
        sys,
        tam_assets,
    )
    from ..child import bpy, emit

lib, out = sys.argv[1], sys.argv[2]
bpy.ops.wm.read_homefile(use_empty=False)
res: dict[str, Any] = {}
with bpy.data.libraries.load(lib, assets_only=True) as (src, _dst):
    res["assets_in_library"] = list(src.node_groups)
bpy.data.objects["Cube"].select_set(False)
bpy.ops.mesh.primitive_monkey_add(location=(0, 0, 0))
suzanne = bpy.context.active_object
bpy.data.objects.remove(bpy.data.objects["Cube"])
bpy.context.view_layer.update()
select_only(suzanne)

# Append, as the Asset Browser would: assigned to the selection.
bpy.ops.tam.assign_asset(filepath=lib, asset_name="Cross", import_method="APPEND")
ng = suzanne.tam_hatching.tam
res["appended"] = {
    "name": ng.name,
    "local": ng.library is None,
    "bytes": digest(tam_assets.tam_bytes(ng)),
    "preview": list(ng.preview.image_size) if ng.preview else None,
    "asset": ng.asset_data is not None,
}
# Append with reuse: the identical TAM already here is used again.
n = len(bpy.data.node_groups)
bpy.ops.tam.assign_asset(filepath=lib, asset_name="Cross", import_method="APPEND_REUSE")
res["reused"] = len(bpy.data.node_groups) == n and suzanne.tam_hatching.tam == ng

res["engine"] = engine_available()
setup_render(out + "/suzanne.png", res=64)
render(out + "/suzanne.png")

# Link: the TAM stays in the library; an object linked from there and overridden keeps its TAM, and the
# override may be given another one.
bpy.ops.tam.assign_asset(filepath=lib, asset_name="Cross", import_method="LINK")
linked = suzanne.tam_hatching.tam
res["linked"] = {"library": linked.library is not None, "bytes": digest(tam_assets.tam_bytes(linked))}
with bpy.data.libraries.load(lib, link=True) as (_src, dst):
    dst.collections = ["Props"]
props = dst.collections[0]
inst = bpy.data.objects.new("Props", None)
inst.instance_type, inst.instance_collection = "COLLECTION", props
bpy.context.scene.collection.objects.link(inst)
override = props.override_hierarchy_create(bpy.context.scene, bpy.context.view_layer, reference=inst)
plane = next(o for o in override.all_objects if o.name.startswith("Plane"))
res["override"] = {
    "is_override": plane.override_library is not None,
    "tam": tam_assets.tam_from_block(plane.tam_hatching.tam) is not None,
    "bytes": digest(tam_assets.tam_bytes(plane.tam_hatching.tam)),
}
plane.tam_hatching.tam = ng
res["override"]["reassigned"] = plane.tam_hatching.tam == ng
emit(res)
