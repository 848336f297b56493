"""Blender snippet of tests/render/test_old_files.py (TOP_VIEW), run after scene_prelude."""

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from ..child import bpy
    from ..scene_prelude import (
        add_camera,
        add_sun,
        compat,
        render_png,
        scene,
        setup_render,
        sys,
    )

out = sys.argv[1]
EEVEE = next(
    e.identifier
    for e in bpy.types.RenderSettings.bl_rna.properties["engine"].enum_items
    if e.identifier.startswith("BLENDER_EEVEE")
)
setup_render(res=int(sys.argv[2]), res_y=int(sys.argv[2]) // 2, tone_from="SCENE")
scene.render.film_transparent = True
scene.eevee.taa_render_samples = 1
add_camera(location=(0.0, 0.0, 6.0), ortho=5.4)
add_sun(energy=3.0)


def low_poly_sphere(x, material):
    """A smooth-shaded low-poly sphere, hatched finer than the comparison's blur."""
    bpy.ops.mesh.primitive_uv_sphere_add(segments=12, ring_count=6, radius=1.2, location=(x, 0.0, 0.0))
    bpy.ops.object.shade_smooth()
    ob = bpy.context.object
    ob.data.materials.append(material)
    ob.tam_hatching.stroke_scale = 8.0
    ob.tam_hatching.lod_bias = -2.0
    return ob


def white_material():
    white = bpy.data.materials.new("white")
    compat.use_node_tree(white)
    white.node_tree.nodes["Principled BSDF"].inputs["Base Color"].default_value = (1.0, 1.0, 1.0, 1.0)
    white.diffuse_color = (1.0, 1.0, 1.0, 1.0)
    return white


def render_both(name):
    scene.render.engine = EEVEE
    ee = render_png(f"{out}/{name}_eevee.png")
    scene.render.engine = "TAM_HATCHING"
    return ee, render_png(f"{out}/{name}_tam.png")
