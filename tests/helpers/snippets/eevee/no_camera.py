"""Blender snippet of tests/nodes/test_eevee.py (NO_CAMERA), run after scene_prelude, eevee/eevee_prelude."""

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from ..child import bpy, emit
    from ..scene_prelude import (
        add_camera,
        load_tam,
        math,
        scene,
        sys,
    )
    from .eevee_prelude import (
        eevee_group,
        group_nodes,
        hatch,
        setup_eevee,
        white_material,
    )

tam_path = sys.argv[1]
setup_eevee(res=64)
tam = load_tam(tam_path)
bpy.ops.mesh.primitive_cube_add(size=0.5)
ob = bpy.context.object
ob.tam_hatching.tam = tam
white_material(ob)
hatch([ob])
group = group_nodes(ob.data.materials[0])[0].node_tree
res = {}
for frame in (1, 2, 3):
    scene.frame_set(frame)
res["no_camera"] = group.nodes["Footprint"].outputs[0].default_value
# A camera added later is followed by the same drivers.
cam = add_camera(location=(0, -5, 0), rotation=(math.pi / 2, 0, 0), lens=40.0)
bpy.context.view_layer.update()
scene.frame_set(4)
res["camera"] = [group.nodes["Footprint"].outputs[0].default_value, eevee_group.footprint(scene)[0]]
emit(res)
