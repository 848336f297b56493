"""Blender snippet of tests/render/test_scene_tone.py (EEVEE_PRELUDE), run after scene_prelude."""

import os
from typing import TYPE_CHECKING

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

out = sys.argv[1]
RES = int(sys.argv[2])
LOD_BIAS = float(sys.argv[4])
EEVEE = next(
    e.identifier
    for e in bpy.types.RenderSettings.bl_rna.properties["engine"].enum_items
    if e.identifier.startswith("BLENDER_EEVEE")
)


def new_scene(view="Standard", exposure=0.0, world=None):
    """An empty scene set up for both engines: camera, Standard/AgX view, film transparent."""
    global scene
    bpy.ops.wm.read_homefile(use_empty=True)
    scene = bpy.context.scene
    setup_render(res=RES, tone_from="SCENE")
    scene.tam_hatching.use_shadows = True
    scene.view_settings.view_transform = view
    scene.view_settings.exposure = exposure
    scene.render.film_transparent = True
    scene.eevee.taa_render_samples = 1
    if world is not None:
        w = bpy.data.worlds.new("world")
        w.color = world[:3]
        scene.world = w
        compat.use_node_tree(w)
        bg = w.node_tree.nodes["Background"]
        bg.inputs[0].default_value = (*world[:3], 1.0)
        bg.inputs[1].default_value = world[3] if len(world) > 3 else 1.0
    add_camera(location=(0.0, -6.0, 2.6), rotation=(math.radians(72), 0.0, 0.0))
    return scene


def diffuse(name, color, principled=False):
    m = bpy.data.materials.new(name)
    compat.use_node_tree(m)
    nt = m.node_tree
    nt.nodes.clear()
    out_node = nt.nodes.new("ShaderNodeOutputMaterial")
    if principled:
        b = nt.nodes.new("ShaderNodeBsdfPrincipled")
    else:
        b = nt.nodes.new("ShaderNodeBsdfDiffuse")
    b.inputs[0].default_value = (*color, 1.0)
    nt.links.new(b.outputs[0], out_node.inputs["Surface"])
    m.diffuse_color = (*color, 1.0)
    return m, b


def hatch_finely(ob):
    """Strokes finer than the blur, so that the comparison sees tone rather than single strokes."""
    ob.tam_hatching.stroke_scale = 8.0
    ob.tam_hatching.lod_bias = LOD_BIAS


def sphere_on_floor(sphere_mat=None, floor_mat=None):
    bpy.ops.mesh.primitive_uv_sphere_add(segments=48, ring_count=24, radius=1.0, location=(0, 0, 1))
    bpy.ops.object.shade_smooth()
    s = bpy.context.object
    bpy.ops.mesh.primitive_plane_add(size=8.0)
    f = bpy.context.object
    for ob, m in ((s, sphere_mat), (f, floor_mat)):
        if m is not None:
            ob.data.materials.append(m)
        hatch_finely(ob)
    return s, f


def light(kind, location=(0, 0, 0), direction=None, **kw):
    data = bpy.data.lights.new(kind.lower(), kind)
    for k, v in kw.items():
        setattr(data, k, v)
    ob = bpy.data.objects.new(kind.lower(), data)
    ob.location = location
    scene.collection.objects.link(ob)
    if direction is not None:
        aim_sun(ob, direction)
    return ob


def render_pair(name):
    scene.render.engine = EEVEE
    ee = render_png(f"{out}/{name}_eevee.png")
    scene.render.engine = "TAM_HATCHING"
    tam = render_png(f"{out}/{name}_tam.png")
    return [name, ee, tam]


def render_objects(name):
    """Which object each pixel shows: Workbench's flat object colours, object k (from 1) as the bits of k
    in red, green and blue, without anti-aliasing; the scene's settings come back as they were.
    """
    d, v = scene.display, scene.view_settings
    kept = (
        scene.render.engine,
        d.render_aa,
        d.shading.light,
        d.shading.color_type,
        v.view_transform,
        v.look,
        v.exposure,
    )
    meshes = [ob for ob in scene.objects if ob.type == "MESH"]
    colours = [ob.color[:] for ob in meshes]
    for k, ob in enumerate(meshes, start=1):
        ob.color = (k & 1, (k >> 1) & 1, (k >> 2) & 1, 1.0)
    scene.render.engine = "BLENDER_WORKBENCH"
    d.render_aa, d.shading.light, d.shading.color_type = "OFF", "FLAT", "OBJECT"
    v.view_transform, v.look, v.exposure = "Standard", "None", 0.0
    path = render_png(f"{out}/{name}_objects.png")
    (
        scene.render.engine,
        d.render_aa,
        d.shading.light,
        d.shading.color_type,
        v.view_transform,
        v.look,
        v.exposure,
    ) = kept
    for ob, c in zip(meshes, colours, strict=False):
        ob.color = c
    return path
