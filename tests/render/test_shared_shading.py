"""Objects of one frame share a shading where their materials and settings read the same, and only then.

``items.shared_shading`` reads the materials of the objects with the same slot materials (and the same
Tone from Material and modulation image settings) once a frame, and the drawer keys their ObjectData by
that one shading (``drawer._group_key``); objects of the same materials and flags share one tuple of slot
surfaces (``surfaces.SurfaceCache``).  Linked-duplicate cubes, some with their own (object-linked)
material, one with Tone from Material off, one casting no shadow: each item's shading and slot surfaces
must equal those read for its object alone, and each cube's pixels in the frame of all of them must equal
its pixels drawn alone.  The controls: a shading memo keyed by nothing but the settings (every object
served the first one's shading), and a slot memo keyed by the materials alone, are seen to fail the first
check.
"""

from __future__ import annotations

import pytest

from helpers.blender import run_bpy
from helpers.render_scene import SCENE_PRELUDE, tam_file

pytestmark = pytest.mark.blender

SCENE = (
    SCENE_PRELUDE
    + r"""
from tam_hatching.render import items as items_mod
from tam_hatching.render import surfaces

tam_path = sys.argv[1]
setup_render(res=256, res_y=96, tone_from="SCENE")
tam = load_tam(tam_path, "shared")


def material(name, rgb):
    mat = bpy.data.materials.new(name)
    compat.use_node_tree(mat)
    mat.node_tree.nodes["Principled BSDF"].inputs["Base Color"].default_value = (*rgb, 1.0)
    mat.diffuse_color = (*rgb, 1.0)
    return mat


grey, red = material("grey", (0.5, 0.5, 0.5)), material("red", (0.8, 0.1, 0.1))
blue = material("blue", (0.1, 0.2, 0.8))
bpy.ops.mesh.primitive_cube_add(size=1.0)
mesh = bpy.context.object.data
bpy.data.objects.remove(bpy.context.object)
mesh.materials.append(grey)
own = {2: red, 3: blue, 4: red, 6: grey}
cubes = []
for i in range(8):
    ob = bpy.data.objects.new(f"cube {i}", mesh)
    ob.location = (2.0 * (i - 3.5), 0.0, 0.0)
    ob.rotation_euler = (0.4, 0.3, 0.2)
    ob.tam_hatching.tam = tam
    scene.collection.objects.link(ob)
    if i in own:
        ob.material_slots[0].link = "OBJECT"
        ob.material_slots[0].material = own[i]
    cubes.append(ob)
cubes[5].tam_hatching.use_material_tone = False
cubes[7].visible_shadow = False  # its own slot surfaces (no shadows drawn here: its pixels are the same)
add_camera(location=(0.0, 0.0, 20.0), ortho=17.0)
aim_sun(add_sun(), (0.4, 0.3, -1.0))
render_png(bpy.app.tempdir + "warm.png")


def wrong_shadings():
    dg = bpy.context.evaluated_depsgraph_get()
    wrong = []
    for it in items_mod.collect_items(dg):
        ob = bpy.data.objects[it.name].evaluated_get(dg)
        if it.slot_surfaces != surfaces.SurfaceCache().object_slots(ob):
            wrong.append(it.name)
            continue
        alone = items_mod.object_shading(ob, ob.tam_hatching)
        for name in ("slot_albedo", "slot_add", "slot_emission", "slot_lamp_share"):
            a, b = getattr(it.shading, name), getattr(alone, name)
            if (a is None) != (b is None) or (a is not None and not np.array_equal(a, b)):
                wrong.append(it.name)
                break
    return sorted(wrong)


def frame():
    return pipeline.render_image(bpy.context.evaluated_depsgraph_get())


shared_wrong = wrong_shadings()
real = items_mod.shared_shading
items_mod.shared_shading = lambda memo, obj, s, override=None, mats=None: memo.setdefault(
    (s.use_material_tone, s.modulation_image is not None), items_mod.object_shading(obj, s, override)
)
stale_wrong = wrong_shadings()
items_mod.shared_shading = real
# The same for the slot surfaces: a memo keyed by the materials alone.
real_slots = surfaces.SurfaceCache.object_slots
surfaces.SurfaceCache.object_slots = lambda self, obj, mats=None: self._by_slots.setdefault(
    tuple(m.as_pointer() if m is not None else 0 for m in surfaces.slot_materials(obj)), real_slots(self, obj)
)
stale_slots_wrong = wrong_shadings()
surfaces.SurfaceCache.object_slots = real_slots

paper = np.array([*scene.tam_hatching.paper_color, 1.0], np.float32)
full = frame()
draws = pipeline._RENDER_DRAWER.hatch_draws
solo = []
for k, cube in enumerate(cubes):
    for ob in cubes:
        ob.hide_viewport = ob is not cube
    alone = frame()
    mask = np.any(alone != paper, axis=-1)
    solo.append([k, int(mask.sum()), int((full[mask] != alone[mask]).any(axis=-1).sum())])
emit({
    "shared_wrong": shared_wrong,
    "stale_wrong": stale_wrong,
    "stale_slots_wrong": stale_slots_wrong,
    "draws": draws,
    "solo": solo,
})
"""
)


def test_objects_share_a_shading_only_where_their_materials_read_alike(tmp_path_factory, blender_user_dirs):
    tam = tam_file(tmp_path_factory)
    r = run_bpy(SCENE, args=[str(tam)], user_dirs=blender_user_dirs).result
    assert r["shared_wrong"] == []
    # The control: served the first object's shading, the cubes of other materials read wrong.
    assert r["stale_wrong"] == ["cube 2", "cube 3", "cube 4"]
    # Slot surfaces served by materials alone: cube 7's, without shadows, read wrong.
    assert r["stale_slots_wrong"] == ["cube 7"]
    for k, area, wrong in r["solo"]:
        assert area > 50, f"cube {k} alone covers {area} pixels"
        assert wrong == 0, f"cube {k}: {wrong} of its {area} pixels differ from the frame of it alone"
    # grey (0, 1, 6, 7: mesh or object slot, the same material), red (2, 4), blue (3), no material tone (5)
    assert r["draws"] == 4
