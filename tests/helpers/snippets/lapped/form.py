"""Blender snippet of tests/render/test_lapped.py (FORM), run after scene_prelude, lapped/form_head,
form/torus_view_prelude and form/principal_directions_prelude.
"""

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from ..child import bpy, emit
    from ..form.principal_directions_prelude import principal_directions
    from ..form.torus_view_prelude import add_torus
    from ..scene_prelude import add_sun, math, np, render_png, scene, sys
    from .form_head import out, tam

add_sun(theta=math.radians(50), phi=math.radians(30))


def unwrap(ob, method):
    bpy.ops.object.select_all(action="DESELECT")
    ob.select_set(True)
    bpy.context.view_layer.objects.active = ob
    return sorted(bpy.ops.tam.unwrap_for_hatching(method=method))


def uv_scale(ob, k):
    # The Smart UV map packs into the unit square: a stroke scale giving as many tiles per object unit.
    mesh = ob.data
    mesh.calc_loop_triangles()
    uv = np.empty(len(mesh.loops) * 2, np.float32)
    mesh.uv_layers["TAM Hatching UV"].uv.foreach_get("vector", uv)
    uv = uv.reshape(-1, 2)
    area = uv_area = 0.0
    for tri in mesh.loop_triangles:
        a, b, c = (uv[i] for i in tri.loops)
        uv_area += 0.5 * abs((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]))
        area += tri.area
    return k * math.sqrt(area / uv_area)


res_out = {}
torus = add_torus()
res_out["directions"] = principal_directions(torus, int(sys.argv[4])).tolist()
res_out["torus lapped unwrap"] = unwrap(torus, "LAPPED")
res_out["torus lapped"] = render_png(f"{out}/torus_lapped.png")
res_out["torus smart unwrap"] = unwrap(torus, "SMART_UV")
res_out["torus lapped attributes after smart"] = [a.name for a in torus.data.attributes if "lapped" in a.name]
torus.tam_hatching.stroke_scale = uv_scale(torus, 4.0)
res_out["torus smart"] = render_png(f"{out}/torus_smart.png")
torus.data.uv_layers.remove(torus.data.uv_layers[0])
torus.tam_hatching.stroke_scale = 4.0
scene.tam_hatching.lapped_on_render = False  # the box projection, not patches made on render
res_out["torus box"] = render_png(f"{out}/torus_box.png")
torus.hide_render = True

bpy.ops.mesh.primitive_monkey_add(rotation=(-math.pi / 4, 0, 0))  # facing the camera
monkey = bpy.context.object
subsurf = monkey.modifiers.new("subsurf", "SUBSURF")
subsurf.levels = subsurf.render_levels = 2
bpy.ops.object.shade_smooth()
monkey.data.uv_layers.remove(monkey.data.uv_layers[0])
monkey.tam_hatching.tam = tam
monkey.tam_hatching.stroke_scale = 4.0
bpy.context.view_layer.update()
res_out["monkey hits"] = principal_directions(monkey, int(sys.argv[4]), torus=False)[0].tolist()
res_out["monkey lapped unwrap"] = unwrap(monkey, "LAPPED")
res_out["monkey lapped"] = render_png(f"{out}/monkey_lapped.png")
monkey.tam_hatching.stroke_guide = "NONE"  # the curvature alone (the control of the default guide)
res_out["monkey form only unwrap"] = unwrap(monkey, "LAPPED")
res_out["monkey form only"] = render_png(f"{out}/monkey_form_only.png")
res_out["monkey smart unwrap"] = unwrap(monkey, "SMART_UV")
monkey.tam_hatching.stroke_scale = uv_scale(monkey, 4.0)
res_out["monkey smart"] = render_png(f"{out}/monkey_smart.png")
emit(res_out)
