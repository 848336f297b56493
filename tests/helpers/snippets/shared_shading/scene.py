"""Blender snippet of tests/render/test_shared_shading.py (SCENE), run after scene_prelude."""

from typing import TYPE_CHECKING

from tam_hatching.render import items as items_mod
from tam_hatching.render import surfaces

if TYPE_CHECKING:
    from ..child import bpy, emit
    from ..scene_prelude import (
        add_camera,
        add_sun,
        aim_sun,
        compat,
        load_tam,
        np,
        pipeline,
        render_png,
        scene,
        setup_render,
        sys,
    )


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
surfaces.SurfaceCache.object_slots = lambda self, obj, mats=None: self._by_slots.setdefault(  # type: ignore[method-assign]
    tuple(m.as_pointer() if m is not None else 0 for m in surfaces.slot_materials(obj)), real_slots(self, obj)
)
stale_slots_wrong = wrong_shadings()
surfaces.SurfaceCache.object_slots = real_slots  # type: ignore[method-assign]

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
emit(
    {
        "shared_wrong": shared_wrong,
        "stale_wrong": stale_wrong,
        "stale_slots_wrong": stale_slots_wrong,
        "draws": draws,
        "solo": solo,
    }
)
