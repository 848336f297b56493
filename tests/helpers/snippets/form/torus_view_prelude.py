"""Shared Blender snippet of the form tests (helpers/form.py TORUS_VIEW, with principal_directions_prelude
after it), run after scene_prelude and a snippet that defines `tam`, a TAM data-block: the form tests'
view, an orthographic camera `cam` of ortho scale ORTHO 45 degrees down at a torus, and add_torus(), a
smooth-shaded torus with the TAM and stroke scale 4, its UV map removed (keep_uvs: left).
"""

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from ..child import bpy
    from ..scene_prelude import add_camera, math
    from .head import tam

ORTHO = 3.0
cam = add_camera(location=(0, -4.5, 4.5), rotation=(math.pi / 4, 0, 0), ortho=ORTHO)


def add_torus(keep_uvs=False):
    bpy.ops.mesh.primitive_torus_add(major_segments=96, minor_segments=32)
    torus = bpy.context.object
    bpy.ops.object.shade_smooth()
    if not keep_uvs:
        torus.data.uv_layers.remove(torus.data.uv_layers[0])
    torus.tam_hatching.tam = tam
    torus.tam_hatching.stroke_scale = 4.0
    return torus
