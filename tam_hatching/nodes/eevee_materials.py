"""Putting the TAM Hatching group into materials and taking it out again; keeping groups current.

Insert: between a material's active EEVEE Material Output and the shader feeding its Surface, a group node
(Shader in, Shader out) and a coordinate node (the object's UV map, or Generated coordinates without one).
The group node remembers the link it replaced (``ORIG_KEY``: node name and socket identifier), so Remove
puts back exactly that link and deletes only the two nodes it added. Objects without a material get a new
one (``CREATED_KEY``), which Remove takes away again.

One group per TAM ("TAM Hatching <TAM name>"), shared by all materials drawn with it; the objects' UV
density (``eevee_group.DENSITY_PROP``) is an object custom property the group reads.

A mesh with neither a UV map nor lapped patches, which the engine draws through patches made on render
(render/lapped_on_render.py, never written to the mesh), gets those same patches written to it as the
``TAM_lapped_*`` attributes the group reads (its UV maps, none, untouched; ``PATCHES_KEY``), so EEVEE draws
the strokes F12 draws; Remove takes them away again.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from typing import Any

import bpy
import numpy as np

from .. import compat
from ..assets import datablocks as assets
from ..core import pack, pack_cache
from ..core.tam import Tam
from ..render import lapped_on_render, unwrap
from ..render.default_tams import scene_default_tam
from ..render.items import tile_vary
from . import eevee_group, tam_images, view_curve

ORIG_KEY = "tam_hatching_replaced"  # on the group node: JSON [from node, from socket identifier]
COORD_KEY = "tam_hatching_coords"  # on the group node: name of the coordinate node added with it
HAD_SOURCE_KEY = "tam_hatching_had_source"  # on a group: made from a carrier (deleted if SOURCE_KEY is None)
NAME_KEY = "tam_hatching_source_name"  # on a group: the TAM's name when it was made
CREATED_KEY = "tam_hatching_created"  # on a material: made by Hatch Materials for an object without one
PATCHES_KEY = unwrap.WRITTEN_FOR_EEVEE  # on a mesh: lapped patches Hatch Materials wrote
NODE_NAME = "TAM Hatching"


@dataclass
class Outcome:
    """What an insert or remove did: materials changed, and messages about the ones left alone."""

    changed: list[str] = field(default_factory=list)
    skipped: list[str] = field(default_factory=list)
    created: list[str] = field(default_factory=list)
    patched: list[str] = field(default_factory=list)  # meshes given the patches made on render
    notes: list[str] = field(default_factory=list)  # why a mesh without a UV map got none


# --- TAMs and groups ------------------------------------------------------------------------------------


def _tam_for(obj: Any, scene: Any) -> tuple[Tam, Any, str, str]:
    """(TAM, carrier or None, name, content key) the object is drawn with (the scene default without one)."""
    carrier = getattr(getattr(obj, "tam_hatching", None), "tam", None)
    tam = assets.tam_from_block(carrier) if carrier is not None else None
    if tam is not None:
        return tam, carrier, carrier.name, str(carrier.get(assets.HASH_KEY, ""))
    tam = scene_default_tam(scene)
    return tam, None, f"(default {scene.tam_hatching.default_style})", pack_cache.tam_content_key(tam)


def _group_images(ng: Any) -> list[Any]:
    by_size: dict[int, Any] = {}
    for node in ng.nodes:
        if (
            node.bl_idname == "ShaderNodeTexImage"
            and node.image is not None
            and not node.name.startswith(eevee_group.LUT_NODE)
        ):
            by_size[node.image.size[1]] = node.image
    return [by_size[k] for k in sorted(by_size, reverse=True)]


def find_group(carrier: Any, name: str) -> Any:
    for ng in bpy.data.node_groups:
        if not eevee_group.is_hatching_group(ng) or ng.library is not None:
            continue
        src = ng.get(eevee_group.SOURCE_KEY)
        if carrier is not None and src == carrier:
            return ng
        if carrier is None and src is None and not ng.get(HAD_SOURCE_KEY) and ng.get(NAME_KEY) == name:
            return ng
    return None


def ensure_group(tam: Tam, carrier: Any, name: str, key: str, scene: Any) -> Any:
    """The hatching group of a TAM, created or brought up to date (images, curves, view transform)."""
    ng = find_group(carrier, name)
    vkey = repr(view_curve.settings_key(scene))
    if ng is not None and ng.get(eevee_group.TAM_HASH_KEY) == key and ng.get(eevee_group.VIEW_KEY) == vkey:
        return ng
    atlases = pack.volume_atlas(tam)
    if ng is None:
        ng = eevee_group.new_group(f"{eevee_group.GROUP_PREFIX} {name}")
        if carrier is not None:
            ng[eevee_group.SOURCE_KEY] = carrier
            ng[HAD_SOURCE_KEY] = True
        ng[NAME_KEY] = name
    images = tam_images.level_images(tam, name, key, atlases, _group_images(ng))
    curve = view_curve.measure(scene)
    lut = None
    if curve.luma_lut is not None:
        old = next((nd.image for nd in ng.nodes if nd.name.startswith(eevee_group.LUT_NODE)), None)
        lut = tam_images.lut_image(curve.luma_lut, old if old is not None and old.library is None else None)
    eevee_group.build(ng, atlases, images, curve, scene, tam.is_color, lut)
    ng[eevee_group.TAM_HASH_KEY] = key
    return ng


def sync(scene: Any, groups: list[Any], view_key: tuple) -> None:
    """Bring groups up to date after a change: a TAM's new content, the scene's view transform, an
    object now drawn with another TAM. A group whose TAM was deleted keeps its images and is left alone.
    """
    vkey = repr(view_key)
    for ng in groups:
        src = ng.get(eevee_group.SOURCE_KEY)
        if src is None and ng.get(HAD_SOURCE_KEY):
            continue
        key = str(src.get(assets.HASH_KEY, "")) if src is not None else ng.get(eevee_group.TAM_HASH_KEY)
        if key == ng.get(eevee_group.TAM_HASH_KEY) and ng.get(eevee_group.VIEW_KEY) == vkey:
            continue
        if src is not None:
            tam = assets.tam_from_block(src)
            if tam is not None:
                ensure_group(tam, src, src.name, key, scene)
        else:
            tam, _carrier, name, key = _tam_for(None, scene)
            if ng.get(NAME_KEY) == name:
                ensure_group(tam, None, name, key, scene)
    # Which TAMs each hatched material's objects are drawn with; a material shared by objects with
    # different TAMs keeps the group it has, if one of them uses it (no switching back and forth).
    wanted: dict[Any, list[Any]] = {}
    for obj in scene.objects:
        carrier = getattr(getattr(obj, "tam_hatching", None), "tam", None)
        if carrier is None or obj.type != "MESH":
            continue
        for slot in obj.material_slots:
            mat = slot.material
            if mat is not None and mat.library is None and hatching_nodes(mat):
                wanted.setdefault(mat, []).append(obj)
    for mat, objects in wanted.items():
        carriers = [o.tam_hatching.tam for o in objects]
        for node in hatching_nodes(mat):
            tree = node.node_tree
            if tree is None or tree.get(eevee_group.SOURCE_KEY) in carriers:
                continue
            tam, carrier, name, key = _tam_for(objects[0], scene)
            node.node_tree = ensure_group(tam, carrier, name, key, scene)


# --- UV density -----------------------------------------------------------------------------------------


def uv_density(obj: Any) -> float:
    """UV units per object unit: sqrt(UV area / surface area) of the mesh (Generated: of its bounding box)."""
    mesh = obj.data
    if getattr(mesh, "loop_triangles", None) is None:
        return 1.0
    mesh.calc_loop_triangles()
    n = len(mesh.loop_triangles)
    if n == 0:
        return 1.0
    tri_loops = np.empty(n * 3, np.int32)
    mesh.loop_triangles.foreach_get("loops", tri_loops)
    tri_verts = np.empty(n * 3, np.int32)
    mesh.loop_triangles.foreach_get("vertices", tri_verts)
    co = np.empty(len(mesh.vertices) * 3, np.float64)
    mesh.vertices.foreach_get("co", co)
    p = co.reshape(-1, 3)[tri_verts].reshape(n, 3, 3)
    area = 0.5 * np.linalg.norm(np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]), axis=1).sum()
    uv_layer = mesh.uv_layers.active if mesh.uv_layers else None
    if uv_layer is None:
        dims = np.maximum(np.asarray(obj.dimensions) / np.maximum(np.abs(np.asarray(obj.scale)), 1e-12), 1e-6)
        return float(1.0 / np.sqrt(dims[0] * dims[1]))
    uv = np.empty(len(mesh.loops) * 2, np.float64)
    uv_layer.data.foreach_get("uv", uv)
    q = uv.reshape(-1, 2)[tri_loops].reshape(n, 3, 2)
    e1, e2 = q[:, 1] - q[:, 0], q[:, 2] - q[:, 0]
    uv_area = 0.5 * np.abs(e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0]).sum()
    if area <= 0.0 or uv_area <= 0.0:
        return 1.0
    return float(np.sqrt(uv_area / area))


def store_density(obj: Any) -> None:
    value = uv_density(obj)
    if abs(float(obj.get(eevee_group.DENSITY_PROP, -1.0)) - value) > 1e-9 * max(value, 1.0):
        obj[eevee_group.DENSITY_PROP] = value


def store_tile_offset(obj: Any) -> None:
    """The engine's per-object tile offset (zero with Break Repetition off), for the group's Attribute."""
    s = getattr(obj, "tam_hatching", None)
    on = s is not None and s.tile_variation
    _, u, v, _ = tile_vary(obj.name, on, s.tile_seed if s is not None else 0)
    old = obj.get(eevee_group.TILE_PROP)
    if (
        old is None
        or len(old) != 3
        or max(abs(float(a) - b) for a, b in zip(old, (u, v, 0.0), strict=True)) > 1e-9
    ):
        obj[eevee_group.TILE_PROP] = (u, v, 0.0)


# --- materials ------------------------------------------------------------------------------------------


def _links(tree: Any) -> list[tuple[str, str, str, str]]:
    return sorted(
        (lk.from_node.name, lk.from_socket.identifier, lk.to_node.name, lk.to_socket.identifier)
        for lk in tree.links
    )


def surface_output(mat: Any) -> Any:
    """The Material Output EEVEE uses, or ValueError saying why there is none to hatch."""
    tree = mat.node_tree
    if tree is None:
        raise ValueError(f"material {mat.name!r} has no node tree")
    # Blender's own choice: an output for EEVEE before one for All, whichever is active.
    out = tree.get_output_node("EEVEE")
    if out is None or out.bl_idname != "ShaderNodeOutputMaterial":
        raise ValueError(f"material {mat.name!r} has no Material Output for EEVEE")
    if not out.inputs["Surface"].is_linked:
        raise ValueError(f"material {mat.name!r}: nothing is connected to the Surface of {out.name!r}")
    return out


def hatching_nodes(mat: Any) -> list[Any]:
    tree = getattr(mat, "node_tree", None)
    if tree is None:
        return []
    return [n for n in tree.nodes if n.bl_idname == "ShaderNodeGroup" and ORIG_KEY in n]


def _srgb_decode(c: float) -> float:
    return c / 12.92 if c <= 0.04045 else ((c + 0.055) / 1.055) ** 2.4


def set_inputs(node: Any, obj: Any, scene: Any) -> None:
    """The group node's inputs from the object's and scene's TAM Hatching settings (as the engine draws)."""
    s = getattr(obj, "tam_hatching", None)
    if s is not None:
        values = {
            "Stroke Scale": s.stroke_scale,
            "Rotation": s.stroke_rotation,
            "Tone Gamma": s.tone_gamma,
            "Tone Contrast": s.tone_contrast,
            "Tone Offset": s.tone_offset,
            "Level Bias": s.lod_bias,
        }
        for name, value in values.items():
            node.inputs[name].default_value = value
    ss = getattr(scene, "tam_hatching", None)
    if ss is not None:
        # The scene's paper and ink are display colours; sockets hold scene-linear ones.
        for name, col in (("Paper", ss.paper_color), ("Ink", ss.ink_color)):
            node.inputs[name].default_value = (*(_srgb_decode(float(c)) for c in col), 1.0)


def insert(mat: Any, group: Any, has_uv: bool, obj: Any = None, scene: Any = None) -> str:
    """Put `group` between the material's surface shader and its output; the note says what was done."""
    if mat.library is not None:
        raise ValueError(
            f"material {mat.name!r} is linked from {mat.library.filepath!r}: make it local first"
        )
    existing = hatching_nodes(mat)
    if existing:
        for node in existing:
            node.node_tree = group  # already hatched: follow the object's current TAM and settings
            if obj is not None:
                set_inputs(node, obj, scene)
        return "updated"
    out = surface_output(mat)
    tree = mat.node_tree
    several = sum(1 for n in tree.nodes if n.bl_idname == "ShaderNodeOutputMaterial") > 1
    link = out.inputs["Surface"].links[0]
    src_node, src_sock = link.from_node, link.from_socket
    node = tree.nodes.new("ShaderNodeGroup")
    node.node_tree = group
    node.name = node.label = NODE_NAME
    node.location = (out.location.x, out.location.y - 220.0)
    coords = tree.nodes.new("ShaderNodeTexCoord")
    coords.name = "TAM Hatching Coordinates"
    coords.location = (node.location.x - 220.0, node.location.y - 120.0)
    node[ORIG_KEY] = json.dumps([src_node.name, src_sock.identifier])
    node[COORD_KEY] = coords.name
    tree.links.new(src_sock, node.inputs["Shader"])
    tree.links.new(coords.outputs["UV" if has_uv else "Generated"], node.inputs["Vector"])
    tree.links.new(node.outputs["Shader"], out.inputs["Surface"])
    if obj is not None:
        set_inputs(node, obj, scene)
    return f"hatched output {out.name!r} (of several)" if several else "hatched"


def remove(mat: Any) -> bool:
    """Take the group out and restore the link it replaced; False when the material had none."""
    nodes = hatching_nodes(mat)
    if not nodes:
        return False
    if mat.library is not None:
        raise ValueError(f"material {mat.name!r} is linked from {mat.library.filepath!r}")
    tree = mat.node_tree
    for node in nodes:
        src_name, src_id = json.loads(node[ORIG_KEY])
        targets = [lk.to_socket for lk in node.outputs["Shader"].links]
        src = tree.nodes.get(src_name)
        sock = next((s for s in src.outputs if s.identifier == src_id), None) if src is not None else None
        coords = tree.nodes.get(str(node.get(COORD_KEY, "")))
        if coords is not None and coords.bl_idname == "ShaderNodeTexCoord":
            tree.nodes.remove(coords)
        tree.nodes.remove(node)
        if sock is not None:
            for to in targets:
                tree.links.new(sock, to)
    return True


def samples_note(scene: Any) -> str | None:
    """Why the hatching would render lighter than its tone, or None: EEVEE averages a pixel's render
    samples in scene-linear light, and under a view transform that shows white only far above 1 (AgX:
    16.6, Filmic) white paper is that bright, so a pixel partly paper averages to nearly white and strokes
    thinner than a pixel fade.  Measured on a 12 m plane under a sphere, sun 4, AgX, 480 x 270: at 8
    samples the group's plane 0.877 and sphere 0.687 against EEVEE's 0.725 and 0.563; at 1 sample 0.722 and
    0.559 (docs/eevee.md).
    """
    samples = int(getattr(scene.eevee, "taa_render_samples", 1))
    white = view_curve.measure(scene).y_max
    if samples <= 1 or white <= 1.5:
        return None
    return (
        f"EEVEE averages its {samples} render samples in scene-linear light, where this view transform "
        f"shows white paper at {white:.1f}: strokes thinner than a pixel fade and the hatching renders "
        "lighter; set Render > Sampling > Render to 1 sample for hatched frames (or use the Standard view "
        "transform, or the TAM Hatching engine)"
    )


def hatch_objects(objects: list[Any], scene: Any) -> Outcome:
    """Hatch every material of the mesh objects (each object gets its TAM's group)."""
    res = Outcome()
    done: dict[str, str] = {}  # material -> the object whose TAM it is drawn with
    for obj in objects:
        if obj.type != "MESH":
            res.skipped.append(f"{obj.name!r} is not a mesh")
            continue
        if obj.library is not None:
            res.skipped.append(f"object {obj.name!r} is linked from a library")
            continue
        tam, carrier, name, key = _tam_for(obj, scene)
        group = ensure_group(tam, carrier, name, key, scene)
        write_patches(obj, scene, res)
        store_density(obj)
        store_tile_offset(obj)
        has_uv = bool(obj.data.uv_layers)
        if not any(slot.material for slot in obj.material_slots):
            mat = bpy.data.materials.new(f"{obj.name} Hatched")
            compat.use_node_tree(mat)
            mat[CREATED_KEY] = True
            if obj.material_slots:
                obj.material_slots[0].material = mat
            else:
                obj.data.materials.append(mat)
            res.created.append(mat.name)
        for slot in obj.material_slots:
            mat = slot.material
            if mat is None:
                continue
            first = done.get(mat.name_full)
            if first is not None:
                nodes = hatching_nodes(mat)
                if nodes and nodes[0].node_tree != group:
                    res.skipped.append(
                        f"material {mat.name!r} is shared with {first!r}, which has another TAM: "
                        f"{obj.name!r} draws with {nodes[0].node_tree.name!r} too"
                    )
                continue
            done[mat.name_full] = obj.name
            try:
                note = insert(mat, group, has_uv, obj, scene)
            except ValueError as exc:
                res.skipped.append(str(exc))
                continue
            res.changed.append(f"{mat.name} ({note})")
    return res


def write_patches(obj: Any, scene: Any, res: Outcome) -> None:
    """Write the lapped patches the engine makes on render to a mesh that would get them there (no UV map,
    no patches, the scene's Lapped Patches on Render on): the same values, from the same caches.  Made from
    the base mesh, whose modifiers then carry them (a Subdivision Surface too, where F12 drew the box
    projection before: both engines now draw these patches).
    """
    mesh = obj.data
    if not lapped_on_render.applies(obj, scene) or mesh.library is not None or len(mesh.polygons) == 0:
        return
    n_tri = len(mesh.loops) - 2 * len(mesh.polygons)
    if n_tri > lapped_on_render.MAX_TRIANGLES:
        res.notes.append(
            f"'{obj.name}' has no UV map and {n_tri} triangles, more than the "
            f"{lapped_on_render.MAX_TRIANGLES} lapped patches are made for on render: EEVEE draws Generated "
            f"coordinates (Unwrap for Hatching makes them, up to {unwrap.MAX_LAPPED_TRIANGLES})"
        )
        return
    if obj.mode == "EDIT":  # the mesh's data is stale until Edit Mode ends, and would be written over
        res.notes.append(
            f"'{obj.name}' is in Edit Mode: no lapped patches written (EEVEE: Generated coordinates)"
        )
        return
    # The base mesh stands for the evaluated one too: no topology to compare, modifiers carry attributes.
    values = lapped_on_render.patches(obj, obj, *lapped_on_render.recipe(obj, scene), res.notes)
    if values is None:
        return
    unwrap.write_lapped(mesh, values)
    mesh[PATCHES_KEY] = True
    res.patched.append(mesh.name)


def unhatch_objects(objects: list[Any]) -> Outcome:
    res = Outcome()
    for obj in objects:
        for i, slot in enumerate(obj.material_slots):
            mat = slot.material
            if mat is None:
                continue
            try:
                if remove(mat):
                    res.changed.append(mat.name)
            except ValueError as exc:
                res.skipped.append(str(exc))
                continue
            if mat.get(CREATED_KEY) and mat.library is None:
                if obj.data.library is None and len(obj.material_slots) == 1 and i == 0:
                    obj.data.materials.clear()
                if mat.users == 0:
                    bpy.data.materials.remove(mat)
        for prop in (eevee_group.DENSITY_PROP, eevee_group.TILE_PROP):
            if prop in obj and obj.library is None:
                del obj[prop]
        mesh = obj.data
        if mesh is not None and mesh.library is None and mesh.get(PATCHES_KEY):
            unwrap.remove_lapped(mesh)  # the patches Hatch Materials wrote: F12 makes them on render again
            mesh.update()
    return res


def material_links(mat: Any) -> list[tuple[str, str, str, str]]:
    """Every link of a material's node tree, sorted (what must come back exactly after Remove)."""
    return _links(mat.node_tree) if mat.node_tree is not None else []
