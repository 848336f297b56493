"""Blender snippet of tests/render/test_surfaces.py (COMMON), run after scene_prelude."""

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from ..child import bpy
    from ..scene_prelude import (
        compat,
        render_png,
        scene,
        setup_render,
        sys,
    )

out = sys.argv[1]
EEVEE = next(
    e
    for e in ("BLENDER_EEVEE_NEXT", "BLENDER_EEVEE")
    if e in {i.identifier for i in bpy.types.RenderSettings.bl_rna.properties["engine"].enum_items}
)
setup_render(res=96, tones=31, levels=3, tone_from="SCENE")
scene.eevee.taa_render_samples = 1
scene.render.film_transparent = True  # EEVEE's alpha says where a surface is
world = bpy.data.worlds.new("grey")  # a Background of 0.05, as in a new file
scene.world = world


def both(name):
    """(EEVEE png, engine png) of the scene as it is."""
    paths = []
    for engine_id in (EEVEE, "TAM_HATCHING"):
        scene.render.engine = engine_id
        paths.append(render_png(f"{out}/{name}_{engine_id}.png"))
    return paths


def material(name, shader=None):
    m = bpy.data.materials.new(name)
    compat.use_node_tree(m)
    nt = m.node_tree
    if shader is not None:
        nt.nodes.remove(nt.nodes["Principled BSDF"])
        node = nt.nodes.new(shader)
        nt.links.new(node.outputs[0], nt.nodes["Material Output"].inputs["Surface"])
    return m


def add_cube(size, location, mat=None):
    bpy.ops.mesh.primitive_cube_add(size=size, location=location)
    ob = bpy.context.object
    if mat is not None:
        ob.data.materials.append(mat)
    return ob
