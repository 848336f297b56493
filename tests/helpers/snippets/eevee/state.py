"""Blender snippet of tests/nodes/test_eevee.py (ROUNDTRIP and RELOAD), run after scene_prelude,
eevee/eevee_prelude: state(plane), what the hatching left in the file.
"""

import hashlib
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from ..child import bpy
    from .eevee_prelude import (
        eevee_group,
        eevee_materials,
        links_of,
        tam_images,
    )


def state(plane):
    images = {}
    for img in bpy.data.images:
        if img.get(tam_images.HASH_KEY):
            packed = hashlib.sha256(bytes(img.packed_file.data)).hexdigest() if img.packed_file else None
            images[img.name] = [hashlib.sha256(tam_images.image_pixels(img).tobytes()).hexdigest(), packed]
    mats = {mat.name: links_of(mat) for mat in bpy.data.materials}
    groups = {
        g.name: [list(x) for x in eevee_materials._links(g)]
        for g in bpy.data.node_groups
        if eevee_group.is_hatching_group(g)
    }
    return {"materials": mats, "images": images, "groups": groups, "plane_slots": len(plane.material_slots)}
