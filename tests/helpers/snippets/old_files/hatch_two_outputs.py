"""Blender snippet of tests/render/test_old_files.py (HATCH_TWO_OUTPUTS), run after scene_prelude,
old_files/top_view, old_files/two_outputs.
"""

from typing import TYPE_CHECKING

from tam_hatching import jobs

if TYPE_CHECKING:
    from ..child import bpy, emit
    from ..scene_prelude import (
        load_tam,
        sys,
    )
    from .top_view import low_poly_sphere
    from .two_outputs import two_outputs


tam = load_tam(sys.argv[3])
m, eevee = two_outputs("old_ALL", "ALL")
ob = low_poly_sphere(0.0, m)
ob.tam_hatching.tam = tam
cycles = next(n for n in m.node_tree.nodes if n.type == "OUTPUT_MATERIAL" and n.target == "ALL")
cycles_source = cycles.inputs["Surface"].links[0].from_node.name
ob.select_set(True)
bpy.context.view_layer.objects.active = ob
result = sorted(bpy.ops.tam.hatch_materials())
group = [n for n in m.node_tree.nodes if n.bl_idname == "ShaderNodeGroup"]
emit(
    {
        "result": result,
        "reports": list(jobs.REPORTS),
        "hatched": [lk.to_node.target for n in group for lk in n.outputs["Shader"].links],
        "cycles_source": cycles.inputs["Surface"].links[0].from_node.name == cycles_source,
    }
)
