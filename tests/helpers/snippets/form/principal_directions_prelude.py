"""Shared Blender snippet of the form tests (helpers/form.py PRINCIPAL_DIRECTIONS), run after
scene_prelude, form/torus_view_prelude (`cam`, ORTHO) and a snippet that defines `res`, the image size:
principal_directions(ob, step, torus=True) -> (2, n, n) screen angles in degrees (image x right, y down) of
a torus' two principal directions (around the tube, along the ring) per grid pixel (every `step` px) where
the pixel's ray hits it, NaN elsewhere; for another object 0 where it is hit.
"""

from typing import TYPE_CHECKING

from mathutils import Vector

if TYPE_CHECKING:
    from ..scene_prelude import math, np
    from .head import res
    from .torus_view_prelude import ORTHO, cam


def principal_directions(ob, step, torus=True):
    m = cam.matrix_world
    right, up, back = (Vector(m.col[i][:3]).normalized() for i in range(3))
    n = res // step
    out_a = np.full((2, n, n), np.nan)
    inv = ob.matrix_world.inverted()
    for r in range(n):
        for c in range(n):
            x = ((c * step + 0.5) / res - 0.5) * ORTHO
            y = (0.5 - (r * step + 0.5) / res) * ORTHO
            origin = inv @ (Vector(m.col[3][:3]) + right * x + up * y)
            hit, p, _, _ = ob.ray_cast(origin, inv.to_3x3() @ -back)
            if not hit:
                continue
            if not torus:
                out_a[:, r, c] = 0.0
                continue
            phi = math.atan2(p.y, p.x)
            ring = Vector((-math.sin(phi), math.cos(phi), 0.0))
            normal = (p - Vector((math.cos(phi), math.sin(phi), 0.0))).normalized()
            tube = normal.cross(ring)
            for k, t in enumerate((tube, ring)):
                out_a[k, r, c] = math.degrees(math.atan2(-t.dot(up), t.dot(right)))
    return out_a
