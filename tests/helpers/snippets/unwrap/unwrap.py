"""Blender snippet of tests/render/test_unwrap.py (UNWRAP), run after scene_prelude."""

from typing import TYPE_CHECKING

from bpy_extras import mesh_utils

from tam_hatching.render.unwrap import UV_NAME

if TYPE_CHECKING:
    from ..child import bpy, emit
    from ..scene_prelude import (
        add_camera,
        add_sun,
        math,
        np,
        render_png,
        scene,
        setup_render,
        sys,
    )

out = sys.argv[1]
setup_render(res=96, tones=31, levels=3)
add_camera(location=(0, -4, 0), rotation=(math.pi / 2, 0, 0))
add_sun(theta=math.radians(60), energy=1.0)


def uv_state(mesh):
    """Every UV map's coordinates as bytes, and which map is active and which renders."""
    state = {}
    for layer in mesh.uv_layers:
        uv = np.empty(len(mesh.loops) * 2, np.float32)
        layer.uv.foreach_get("vector", uv)
        state[layer.name] = [uv.tobytes().hex(), layer.active, layer.active_render]
    return state


def density(mesh):
    """Per UV island of the hatching map: (UV area / surface area, surface area)."""
    layers = mesh.uv_layers
    active = layers.active
    layers.active = layers[UV_NAME]
    islands = mesh_utils.mesh_linked_uv_islands(mesh)
    layers.active = active
    uv = np.empty(len(mesh.loops) * 2, np.float32)
    layers[UV_NAME].uv.foreach_get("vector", uv)
    uv = uv.reshape(-1, 2)
    rows = []
    for island in islands:
        uv_area = area = 0.0
        for index in island:
            poly = mesh.polygons[index]
            q = uv[list(poly.loop_indices)]
            x, y = q[:, 0], q[:, 1]
            uv_area += 0.5 * abs(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))
            area += poly.area
        rows.append([float(uv_area / area), float(area)])
    return rows, [float(uv.min()), float(uv.max())]


def unwrap():
    try:
        return sorted(bpy.ops.tam.unwrap_for_hatching(method="SMART_UV"))
    except RuntimeError as e:  # an operator's error report
        return str(e)


res = {}
bpy.ops.mesh.primitive_monkey_add()
monkey = bpy.context.object
monkey.data.uv_layers.new(name="Extra")
monkey.data.uv_layers.active = monkey.data.uv_layers["Extra"]  # active Extra, rendering UVMap
bpy.ops.mesh.primitive_cylinder_add(location=(3, 0, 0))
cylinder = bpy.context.object
cylinder.data.uv_layers.remove(cylinder.data.uv_layers[0])  # no UV map at all
cam_data = bpy.data.cameras.new("other")
camera_ob = bpy.data.objects.new("other camera", cam_data)
scene.collection.objects.link(camera_ob)

# Bad input first: nothing selected, a camera among the meshes, a linked mesh.
before = {ob.name: uv_state(ob.data) for ob in (monkey, cylinder)}
bpy.ops.object.select_all(action="DESELECT")
res["nothing"] = unwrap()
monkey.select_set(True)
camera_ob.select_set(True)
res["camera"] = unwrap()
bpy.ops.object.select_all(action="DESELECT")
bpy.ops.mesh.primitive_cube_add(location=(0, 5, 0))
library_ob = bpy.context.object
library_ob.name = "library cube"
library_path = f"{out}/library.blend"
bpy.data.libraries.write(library_path, {library_ob})
bpy.data.objects.remove(library_ob)
with bpy.data.libraries.load(library_path, link=True) as (data_from, data_to):
    data_to.objects = ["library cube"]
linked = data_to.objects[0]
scene.collection.objects.link(linked)
bpy.ops.object.select_all(action="DESELECT")
linked.select_set(True)
monkey.select_set(True)
res["linked"] = unwrap()
res["unchanged_after_bad_input"] = before == {ob.name: uv_state(ob.data) for ob in (monkey, cylinder)}
res["linked_layers"] = [layer.name for layer in linked.data.uv_layers]
scene.collection.objects.unlink(linked)

# The monkey alone for the renders: before, and after the unwrap.
cylinder.hide_render = True
monkey.tam_hatching.stroke_scale = 4.0
res["png_before"] = render_png(f"{out}/before.png")
bpy.ops.object.select_all(action="DESELECT")
monkey.select_set(True)
cylinder.select_set(True)
bpy.context.view_layer.objects.active = cylinder
res["unwrap"] = unwrap()
res["after"] = {ob.name: uv_state(ob.data) for ob in (monkey, cylinder)}
res["before"] = before
res["settings"] = [ob.tam_hatching.uv_map for ob in (monkey, cylinder)]
res["density"] = {ob.name: density(ob.data) for ob in (monkey, cylinder)}
res["selected"] = sorted(ob.name for ob in bpy.context.selected_objects)
res["active"] = bpy.context.view_layer.objects.active.name
res["png_after"] = render_png(f"{out}/after.png")


def scale_uvs(layer, k):
    uv = np.empty(len(monkey.data.loops) * 2, np.float32)
    layer.uv.foreach_get("vector", uv)
    layer.uv.foreach_set("vector", uv * k)
    monkey.data.update()


scale_uvs(monkey.data.uv_layers["UVMap"], 3.0)  # the map the render used before
res["png_old_map_scaled"] = render_png(f"{out}/old_map_scaled.png")
scale_uvs(monkey.data.uv_layers[UV_NAME], 3.0)
res["png_new_map_scaled"] = render_png(f"{out}/new_map_scaled.png")
emit(res)
