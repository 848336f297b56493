"""Blender snippet of tests/render/test_old_files.py (OLD_OUTPUTS), run after scene_prelude,
old_files/top_view, old_files/two_outputs.
"""

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from ..child import emit
    from ..scene_prelude import (
        render_png,
        scene,
    )
    from .top_view import EEVEE, low_poly_sphere, out, render_both
    from .two_outputs import two_outputs

eevee_outputs = []
for x, target in ((-1.35, "ALL"), (1.35, "CYCLES")):
    m, eevee = two_outputs(f"old_{target}", target)
    low_poly_sphere(x, m)
    eevee_outputs.append((m, eevee))
actives = [
    [n.target for n in m.node_tree.nodes if getattr(n, "is_active_output", False)] for m, _ in eevee_outputs
]
ee, tam = render_both("old_outputs")
# The control: the left sphere as its Cycles output draws it (EEVEE without the EEVEE output).
m, eevee = eevee_outputs[0]
m.node_tree.nodes.remove(eevee)
scene.render.engine = EEVEE
cycles_look = render_png(f"{out}/old_outputs_cycles_look.png")
emit([ee, tam, cycles_look, actives])
