"""TAMs as assets: marked, with a preview, appended and linked from a library file, rendered with.

Also the built-in TAMs (generated once, then read from the user cache) and PNG export and import.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from helpers.artist import ARTIST_PRELUDE, read_png
from helpers.blender import REPO_ROOT, UserDirs, run_bpy

pytestmark = pytest.mark.blender

LIBRARY = (
    ARTIST_PRELUDE
    + r"""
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
"""
)

USE = (
    ARTIST_PRELUDE
    + r"""
lib, out = sys.argv[1], sys.argv[2]
bpy.ops.wm.read_homefile(use_empty=False)
res = {}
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
res["appended"] = {"name": ng.name, "local": ng.library is None, "bytes": digest(tam_assets.tam_bytes(ng)),
                   "preview": list(ng.preview.image_size) if ng.preview else None,
                   "asset": ng.asset_data is not None}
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
res["override"] = {"is_override": plane.override_library is not None,
                   "tam": tam_assets.tam_from_block(plane.tam_hatching.tam) is not None,
                   "bytes": digest(tam_assets.tam_bytes(plane.tam_hatching.tam))}
plane.tam_hatching.tam = ng
res["override"]["reassigned"] = plane.tam_hatching.tam == ng
emit(res)
"""
)


@pytest.mark.slow
def test_tam_asset_library_round_trip(tmp_path: Path, blender_user_dirs: UserDirs) -> None:
    lib, out, png = tmp_path / "library.blend", tmp_path / "out", tmp_path / "png"
    out.mkdir()
    made = run_bpy(LIBRARY, args=[str(lib), str(png)], user_dirs=blender_user_dirs).result
    assert made["generated"] is True and made["asset"] is True
    assert {"TAM", "crosshatch", "grey"} <= set(made["tags"])
    assert "crosshatch" in made["description"] and "8 tones" in made["description"]
    assert made["preview_size"] == [256, 256] and made["icon_size"] == [32, 32]
    light, dark = made["ramp"]
    assert light > dark + 0.3, made["ramp"]
    assert made["png_roundtrip"] is True and made["png_tones"] is True
    assert (png / "L64_T000.png").is_file() and (png / "sheet.png").is_file() and (png / "tam.json").is_file()

    used = run_bpy(USE, args=[str(lib), str(out)], user_dirs=blender_user_dirs).result
    assert used["assets_in_library"] == ["Cross"]
    app = used["appended"]
    assert app["local"] is True and app["bytes"] == made["bytes"] and app["preview"] == [256, 256]
    assert used["reused"] is True
    assert used["linked"] == {"library": True, "bytes": made["bytes"]}
    assert used["override"] == {"is_override": True, "tam": True, "bytes": made["bytes"], "reassigned": True}
    assert used["engine"] is True
    img = read_png(out / "suzanne.png")
    ink = img[..., :3].min(axis=2) < 100
    assert 20 < ink.sum() < ink.size // 2  # hatching on Suzanne, paper around her


BUILTINS = (
    ARTIST_PRELUDE
    + r"""
bpy.ops.wm.read_homefile(use_empty=True)
res = {"cache": str(tam_assets.cache_dir())}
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
"""
)


def test_builtin_tams_are_cached_in_the_user_folder(blender_user_dirs: UserDirs) -> None:
    own_cache = {"TAM_HATCHING_CACHE": ""}  # not the run's shared cache (conftest.py): the user folder
    first = run_bpy(BUILTINS, user_dirs=blender_user_dirs, env=own_cache).result
    cache = Path(first["cache"])
    # From a checkout there is no extension user folder: Blender's user data folder holds the cache,
    # never the add-on's own folder.
    assert cache.is_relative_to(blender_user_dirs.root), cache
    assert first["name"] == "TAM Colour Stipple"
    assert first["info"]["color"] is True and first["info"]["tones"] == 4
    assert first["info"]["file_bytes"] == first["stored_bytes"] > 0  # the sidebar: what it adds to a .blend
    assert len(first["files"]) == 1 and first["files"][0].startswith("color_stipple-t4-s32-")
    assert first["reused"] is True and "from the cache" in first["report"]
    # A second Blender finds it in the cache.
    again = run_bpy(BUILTINS, user_dirs=blender_user_dirs, env=own_cache).result
    assert again["files"] == first["files"]
    assert again["info"] == first["info"]
    assert "from the cache" in again["first_report"] and "from the cache" not in first["first_report"]
    repo_tams = list((REPO_ROOT / "tam_hatching").rglob("*.tam"))
    assert repo_tams == []
    assert again["written"] == first["written"]
