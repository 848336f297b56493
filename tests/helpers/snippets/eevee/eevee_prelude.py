"""Blender snippet of tests/nodes/test_eevee.py (EEVEE_PRELUDE), run after scene_prelude."""

from typing import TYPE_CHECKING

from tam_hatching import jobs
from tam_hatching.nodes import eevee_group, eevee_materials, eevee_operators, tam_images

if TYPE_CHECKING:
    from ..child import bpy, emit
    from ..scene_prelude import (
        add_camera,
        add_plane,
        add_sun,
        aim_sun,
        compat,
        darkness_of,
        load_tam,
        math,
        np,
        pipeline,
        render_png,
        scene,
        setup_render,
        sys,
        tam_assets,
        tam_hatching,
        tamfile,
    )


def setup_eevee(res=128, view="Standard"):
    setup_render(res=res, tone_from="SCENE")  # the engine's tone as EEVEE's light and shade
    scene.render.engine = eevee_group.EEVEE_ENGINE
    scene.eevee.taa_render_samples = 1
    scene.view_settings.view_transform = view
    scene.render.film_transparent = True


def node_material(name):
    m = bpy.data.materials.new(name)
    compat.use_node_tree(m)
    return m


def white_material(ob, name=None, color=(0.8, 0.8, 0.8, 1.0)):
    m = node_material(name or ob.name)
    bsdf = m.node_tree.nodes["Principled BSDF"]
    bsdf.inputs["Base Color"].default_value = color
    bsdf.inputs["Roughness"].default_value = 1.0
    ob.data.materials.append(m)
    return m


def hatch(objects):
    res = eevee_materials.hatch_objects(objects, scene)
    assert res.changed, res
    return res


def group_nodes(mat):
    return eevee_materials.hatching_nodes(mat)


def links_of(mat):
    return [list(x) for x in eevee_materials.material_links(mat)]
