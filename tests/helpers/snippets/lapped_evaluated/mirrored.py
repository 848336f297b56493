"""Blender snippet of tests/render/test_lapped_evaluated.py (MIRRORED), run after tori_prelude (two tori,
one the Mirror's copy of the other), subdivided once: first drawn as they are (patches made on the
evaluated mesh), then with an Armature modifier added (a stack that may move the mesh: the box
projection), last the right one alone without modifiers (patches made on the base mesh).
"""

from typing import TYPE_CHECKING

from tam_hatching.render.lapped_on_render import still_modifiers

if TYPE_CHECKING:
    from ..child import bpy, emit
    from ..scene_prelude import render_png
    from .tori_prelude import mesh, out, torus

subsurf = torus.modifiers.new("subsurf", "SUBSURF")
subsurf.levels = subsurf.render_levels = 1
attributes = sorted(a.name for a in mesh.attributes)
r = {}
print("-- mirrored", flush=True)
r["mirrored"] = render_png(f"{out}/mirrored.png")
r["again"] = render_png(f"{out}/again.png")
r["unchanged"] = sorted(a.name for a in mesh.attributes) == attributes and len(mesh.uv_layers) == 0
armature = torus.modifiers.new("armature", "ARMATURE")
print("-- moving", flush=True)
r["moving"] = render_png(f"{out}/moving.png")
torus.modifiers.remove(armature)
torus.modifiers.remove(torus.modifiers["mirror"])
torus.modifiers.remove(torus.modifiers["subsurf"])
print("-- plain", flush=True)
r["plain"] = render_png(f"{out}/plain.png")  # one torus, no modifiers: patches made on the base mesh
# Which stacks count as still: a Subdivision Surface alone; not one with a mirror object (it may move),
# an armature parent, or a modifier animated in an NLA strip.
subsurf = torus.modifiers.new("subsurf", "SUBSURF")
r["still: subsurf"] = still_modifiers(torus)
mirror = torus.modifiers.new("mirror", "MIRROR")
mirror.mirror_object = bpy.data.objects.new("plane", None)
r["still: mirror object"] = still_modifiers(torus)
torus.modifiers.remove(mirror)
torus.parent = bpy.data.objects.new("rig", bpy.data.armatures.new("rig"))
torus.parent_type = "ARMATURE"
r["still: armature parent"] = still_modifiers(torus)
torus.parent = None
subsurf.keyframe_insert("levels", frame=1)
track = torus.animation_data.nla_tracks.new()
track.strips.new("levels", 1, torus.animation_data.action)
torus.animation_data.action = None
r["still: animated in a strip"] = still_modifiers(torus)
emit(r)
