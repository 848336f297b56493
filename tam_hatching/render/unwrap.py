"""Unwrap for Hatching: a parameterization of its own for the strokes, in one of two kinds.

- Lapped patches (the default, after Praun et al. 2001): a direction field over the mesh
  (core/direction_field.py) and small overlapping patches laid along it (core/lapped.py), so strokes run
  with the form.  Written to the base mesh as the face-corner attributes ``LAPPED_ATTRIBUTES``
  (mesh_batches.py: per slot u, v and weight), so armatures, lattices and shape keys carry them; the
  engine draws them in preference to any UV map.  Coordinates are in object units (the stroke scale then
  gives tiles per object unit, as with box projection), laid so the TAM's own stroke angle follows the field.
- Smart UV Project: the selected meshes get (or have remade) the UV map ``UV_NAME``, islands averaged to
  one texel density and packed, so stroke size is the same everywhere on the surface, and the objects'
  TAM settings name that map.  Blender's own unwrap writes into the active map, so it is switched for the
  unwrap and back.  The lapped attributes, if any, are removed (they would take precedence).

Either way existing UV maps are left as they were, and so are which map is active and which renders.
Without any UV map or lapped patches the engine keeps falling back to box projection, and the object
panel says so.
"""

from __future__ import annotations

import functools
import math
import time
from typing import Any, NamedTuple

import bpy
import numpy as np

from ..assets.datablocks import get_tam_for_object
from ..core.direction_field import direction_field
from ..core.lapped import lapped_patches
from ..core.mesh_geometry import MeshGeometry, split_creases
from ..core.styles import style_params
from . import stroke_guide
from .mesh_batches import LAPPED_ATTRIBUTES
from .stroke_guide import DEFAULT_GUIDE, StrokeGuide

UV_NAME = "TAM Hatching UV"
# Lapped patches take about 0.05 ms of CPU a triangle (51k in 2.5 s and 63k in 3.5 s on a 2-core machine,
# with the refinement; without it 63k took 1.4 s, 300k 11 s and 1M about 100 s): above this the operator
# refuses rather than freeze Blender for minutes.
MAX_LAPPED_TRIANGLES = 300_000
LAPPED_BLEND = 0.15
# Patches do not grow across hard edges (of a flat-shaded face, or marked sharp) sharper than this: a patch
# wrapped over a cube's edge or corner lays its coordinates along paths on two or three faces, and its
# strokes fan out over each face. Smooth-shaded edges, however sharp, the patches cross (Suzanne's brows).
CREASE_ANGLE = math.radians(60.0)
# Seeds LAPPED_SPACING tiles apart, each patch's coordinates refined by LAPPED_ITERATIONS least-squares steps
# after the tree integration (core/lapped.py): on the torus and Suzanne of tests/render/test_lapped.py,
# orientation disorder 0.028 and 0.167 (default guide), against 0.035 and 0.24 at 3 tiles unrefined (20 steps:
# 0.026 and 0.159, for 0.6-0.9 s more at 50k triangles).
LAPPED_SPACING = 4.0
LAPPED_ITERATIONS = 10


UNCHANGED = " (nothing was changed)"


class UnwrapError(ValueError):
    pass


def unwrap_targets(objects: list[Any], max_triangles: int | None = None) -> list[Any]:
    """The selected objects to unwrap, or UnwrapError saying why none may be (all or nothing);
    ``max_triangles``: the most triangles a mesh may have.
    """
    if not objects:
        raise UnwrapError("Select the mesh objects to unwrap for hatching")
    for obj in objects:
        if obj.type != "MESH" or obj.data is None:
            raise UnwrapError(f"'{obj.name}' is not a mesh: only meshes can be unwrapped{UNCHANGED}")
        mesh = obj.data
        if obj.library is not None or mesh.library is not None or not getattr(mesh, "is_editable", True):
            raise UnwrapError(
                f"'{obj.name}' uses a linked mesh ('{mesh.name}'): make it local to unwrap it{UNCHANGED}"
            )
        if len(mesh.polygons) == 0:
            raise UnwrapError(f"'{obj.name}' has no faces to unwrap{UNCHANGED}")
        if max_triangles is not None:
            mesh.calc_loop_triangles()
            n = len(mesh.loop_triangles)
            if n > max_triangles:
                raise UnwrapError(
                    f"'{obj.name}' has {n} triangles: lapped patches take at most {max_triangles} (about "
                    f"{max_triangles // 10_000} s); use the Smart UV Project method{UNCHANGED}"
                )
    return objects


# Selection state the unwrap changes (it selects everything): mesh and UV selection attributes, whose names
# differ between Blender versions (4.5 keeps UV selection per map, 5.x per mesh).
_SELECTION_PREFIXES = (".select_", ".uv_select", ".vs.", ".es.", ".pn.")


def _selection(mesh: Any) -> dict[str, np.ndarray]:
    out = {}
    for attr in mesh.attributes:
        if attr.name.startswith(_SELECTION_PREFIXES) and attr.data_type == "BOOLEAN":
            values = np.zeros(len(attr.data), dtype=bool)
            attr.data.foreach_get("value", values)
            out[attr.name] = values
    return out


def _restore_selection(mesh: Any, saved: dict[str, np.ndarray]) -> None:
    for attr in list(mesh.attributes):
        if attr.name in saved:
            attr.data.foreach_set("value", saved[attr.name])
        elif attr.name.startswith(_SELECTION_PREFIXES) and attr.data_type == "BOOLEAN":
            mesh.attributes.remove(attr)


def _meshes(objects: list[Any]) -> dict[int, tuple[Any, Any]]:
    """Each distinct mesh of ``objects`` with the first object using it."""
    out: dict[int, tuple[Any, Any]] = {}
    for obj in objects:
        out.setdefault(obj.data.as_pointer(), (obj.data, obj))
    return out


def stroke_angle(obj: Any, scene: Any) -> float:
    """The direction of the TAM's strokes in its tile (radians from u), the one the field maps onto: its
    style's angle (a drawn TAM without one: along u).
    """
    tam = get_tam_for_object(obj)
    if tam is not None:
        angle = float(tam.params.get("angle", 0.0))
    else:
        angle = _style_angle(scene.tam_hatching.default_style)
    return math.radians(angle)


@functools.cache
def _style_angle(style: str) -> float:
    """A style preset's stroke angle (degrees): read for every mesh drawn through patches made on render,
    every frame (0.09 s a frame at 2,000 objects when each read built the style's parameters).
    """
    return float(style_params(style).angle)


def _split_faces(polygons: np.ndarray, face_patch: np.ndarray) -> int:
    """Polygons whose triangles got different slots: n-gons wider than a patch, which no single patch holds
    whole.  Their corners are shared by their triangles and hold one triangle's slots, so the others
    interpolate mixed patches there (strokes break up).
    """
    _, first, inverse = np.unique(polygons, return_index=True, return_inverse=True)
    differs = (face_patch != face_patch[first][inverse.reshape(-1)]).any(axis=1)
    return len(np.unique(polygons[differs]))


def hard_flags(mesh: Any) -> tuple[np.ndarray, np.ndarray]:
    """Per polygon whether it is flat-shaded, per edge whether it is marked sharp (bool arrays)."""
    flat = np.empty(len(mesh.polygons), bool)
    mesh.polygons.foreach_get("use_smooth", flat)
    sharp = np.empty(len(mesh.edges), bool)
    mesh.edges.foreach_get("use_edge_sharp", sharp)
    return ~flat, sharp


def base_arrays(
    mesh: Any, rest: np.ndarray | None = None
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """What lapped patches are made from, read from a mesh: vertex positions (V, 3) float64, triangles'
    vertices and loops (T, 3) int64, each triangle's polygon (T,), and per triangle edge (corner k to
    k + 1) whether a crease may cut it (T, 3): its polygon is flat-shaded or the edge is marked sharp.
    ``rest``: positions (V, 3) to take instead of the mesh's own (a deformed mesh's rest shape).
    """
    mesh.calc_loop_triangles()
    n_tri = len(mesh.loop_triangles)
    co = np.empty(len(mesh.vertices) * 3, np.float64)
    if rest is None:
        mesh.vertices.foreach_get("co", co)
    else:
        co[:] = np.asarray(rest, np.float64).ravel()
    tri_verts = np.empty(n_tri * 3, np.int64)
    mesh.loop_triangles.foreach_get("vertices", tri_verts)
    tri_loops = np.empty(n_tri * 3, np.int64)
    mesh.loop_triangles.foreach_get("loops", tri_loops)
    polygons = np.empty(n_tri, np.int64)
    mesh.loop_triangles.foreach_get("polygon_index", polygons)
    tri_verts = tri_verts.reshape(-1, 3)
    flat, sharp = hard_flags(mesh)
    hard = np.repeat(flat[polygons][:, None], 3, axis=1)
    if sharp.any():
        ev = np.empty(len(mesh.edges) * 2, np.int64)
        mesh.edges.foreach_get("vertices", ev)
        ev = np.sort(ev.reshape(-1, 2), axis=1)
        n_v = len(mesh.vertices)
        edge_key = ev[:, 0] * n_v + ev[:, 1]
        order = np.argsort(edge_key)
        a, b = tri_verts, tri_verts[:, [1, 2, 0]]
        key = np.minimum(a, b) * n_v + np.maximum(a, b)
        pos = np.minimum(np.searchsorted(edge_key[order], key), len(order) - 1)
        found = edge_key[order][pos] == key  # not: an n-gon's inner triangulation edges
        hard |= found & sharp[order][pos]
    return co.reshape(-1, 3), tri_verts, tri_loops.reshape(-1, 3), polygons, hard


def lapped_values(
    arrays: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray],
    n_loops: int,
    tiles_per_unit: float,
    stroke_angle: float,
    guide: StrokeGuide = DEFAULT_GUIDE,
    painted: np.ndarray | None = None,
) -> tuple[np.ndarray, int, int]:
    """The LAPPED_ATTRIBUTES values (slots, corners, 3) of a mesh's ``base_arrays``, the patch count and
    the count of faces wider than a patch (``_split_faces``); ValueError (from the core) where its geometry
    cannot be used. ``painted``: the ATTRIBUTE guide's vectors per base vertex (``stroke_guide.painted``).
    """
    co, tri_verts, tri_loops, polygons, hard = arrays
    positions, triangles, original = split_creases(co, tri_verts, CREASE_ANGLE, hard)
    geo = MeshGeometry.of(positions, triangles)
    vectors = stroke_guide.vectors_on(geo, guide, painted, original)
    field = direction_field(geo, vectors, guide_weight=guide.strength)
    # A narrower soft border than the core's default (0.15 of the radius, against 0.3): about as wide as
    # the shader's tile patches blend (TILE_BAND), and half the surface less in two patches' overlap,
    # where two stroke patterns at half the tone each read as broken strokes.
    lp = lapped_patches(
        geo,
        field,
        tiles_per_unit,
        stroke_angle=stroke_angle,
        slots=len(LAPPED_ATTRIBUTES),
        polygons=polygons,
        blend=LAPPED_BLEND,
        spacing=min(LAPPED_SPACING / tiles_per_unit, geo.diagonal),
        iterations=LAPPED_ITERATIONS,
    )
    out = np.zeros((len(LAPPED_ATTRIBUTES), n_loops, 3), np.float32)
    # Coordinates in object units: the stroke scale turns them into tiles (stroke_xform in the shader).
    out[:, tri_loops, :2] = np.moveaxis(lp.corner_uv, 2, 0) / tiles_per_unit
    out[:, tri_loops, 2] = np.moveaxis(lp.corner_weight, 2, 0)
    return out, len(lp.seeds), _split_faces(polygons, lp.face_patch)


def lapped_arrays(
    mesh: Any, tiles_per_unit: float, stroke_angle: float, guide: StrokeGuide
) -> tuple[np.ndarray, int, int]:
    """``lapped_values`` of a base mesh (read only)."""
    painted = stroke_guide.painted(mesh, guide)
    return lapped_values(base_arrays(mesh), len(mesh.loops), tiles_per_unit, stroke_angle, guide, painted)


# On a mesh: its lapped patches were written by Hatch Materials (EEVEE), which Remove Hatching takes away;
# patches of the operator's own, written over them, or removed, drop the mark.
WRITTEN_FOR_EEVEE = "tam_hatching_lapped_for_eevee"


def write_lapped(mesh: Any, values: np.ndarray) -> None:
    if WRITTEN_FOR_EEVEE in mesh:
        del mesh[WRITTEN_FOR_EEVEE]
    for name, v in zip(LAPPED_ATTRIBUTES, values, strict=True):
        attr = mesh.attributes.get(name)
        if attr is not None and (attr.domain != "CORNER" or attr.data_type != "FLOAT_VECTOR"):
            mesh.attributes.remove(attr)
            attr = None
        if attr is None:
            attr = mesh.attributes.new(name, "FLOAT_VECTOR", "CORNER")
        attr.data.foreach_set("vector", v.reshape(-1))
    mesh.update()


def remove_lapped(mesh: Any) -> None:
    if WRITTEN_FOR_EEVEE in mesh:
        del mesh[WRITTEN_FOR_EEVEE]
    for name in LAPPED_ATTRIBUTES:
        attr = mesh.attributes.get(name)
        if attr is not None:
            mesh.attributes.remove(attr)


class LappedSummary(NamedTuple):
    meshes: int
    triangles: int
    patches: int
    split_faces: int  # faces wider than a patch (_split_faces)


def unwrap_lapped(context: Any, objects: list[Any]) -> LappedSummary:
    """Lapped patches for ``objects`` (checked by ``unwrap_targets``): every mesh is computed before any is
    written, so an error leaves all as they were.
    """
    results = []
    for mesh, obj in _meshes(objects).values():
        try:
            values, patches, split = lapped_arrays(
                mesh,
                obj.tam_hatching.stroke_scale,
                stroke_angle(obj, context.scene),
                stroke_guide.of_settings(obj.tam_hatching),
            )
        except ValueError as exc:
            raise UnwrapError(f"'{obj.name}': {exc}{UNCHANGED}") from exc
        results.append((mesh, values, patches, split))
    for mesh, values, _, _ in results:
        write_lapped(mesh, values)
    return LappedSummary(
        len(results),
        sum(len(r[0].loop_triangles) for r in results),
        sum(r[2] for r in results),
        sum(r[3] for r in results),
    )


def unwrap_for_hatching(context: Any, objects: list[Any], angle_limit: float, margin: float) -> int:
    """Unwrap ``objects`` (checked by ``unwrap_targets``) into UV_NAME; returns the number of meshes."""
    meshes = [mesh for mesh, _ in _meshes(objects).values()]
    saved = []
    for mesh in meshes:
        layers = mesh.uv_layers
        active = layers.active.name if layers.active is not None else None
        render = next((layer.name for layer in layers if layer.active_render), None)
        layer = layers.get(UV_NAME) or layers.new(name=UV_NAME, do_init=False)
        layers.active = layer
        saved.append((mesh, active, render, _selection(mesh)))

    view_layer = context.view_layer
    previous_active = view_layer.objects.active
    previous_selected = list(context.selected_objects)
    for obj in previous_selected:
        if obj not in objects:
            obj.select_set(False)
    view_layer.objects.active = objects[0]
    try:
        bpy.ops.object.mode_set(mode="EDIT")
        bpy.ops.mesh.select_all(action="SELECT")
        bpy.ops.uv.smart_project(angle_limit=angle_limit, island_margin=margin, scale_to_bounds=False)
        bpy.ops.uv.select_all(action="SELECT")
        bpy.ops.uv.average_islands_scale()
        bpy.ops.uv.pack_islands(margin=margin)
    finally:
        bpy.ops.object.mode_set(mode="OBJECT")
        for obj in previous_selected:
            obj.select_set(True)
        view_layer.objects.active = previous_active

    for mesh, active, render, selection in saved:
        layers = mesh.uv_layers
        if active is not None:
            layers.active = layers[active]
        if render is not None:
            layers[render].active_render = True
        _restore_selection(mesh, selection)
        remove_lapped(mesh)
        mesh.update()
    for obj in objects:
        obj.tam_hatching.uv_map = UV_NAME
    return len(meshes)


class TAM_OT_unwrap_for_hatching(bpy.types.Operator):
    bl_idname = "tam.unwrap_for_hatching"
    bl_label = "Unwrap for Hatching"
    bl_description = (
        "Give the selected meshes a parameterization of their own for the strokes: lapped patches along "
        f"the form, or a UV map ('{UV_NAME}') by Smart UV Project. Other UV maps are left alone"
    )
    bl_options = {"REGISTER", "UNDO"}

    method: bpy.props.EnumProperty(  # type: ignore[valid-type]
        name="Method",
        items=[
            (
                "LAPPED",
                "Lapped Patches",
                "Small overlapping patches laid along the surface's curvature, so strokes follow the form "
                f"(face-corner attributes; up to {MAX_LAPPED_TRIANGLES} triangles)",
            ),
            (
                "SMART_UV",
                "Smart UV Project",
                f"A UV map ('{UV_NAME}'): Smart UV Project, islands at one texel density, packed",
            ),
        ],
        default="LAPPED",
    )

    angle_limit: bpy.props.FloatProperty(  # type: ignore[valid-type]
        name="Angle Limit",
        subtype="ANGLE",
        default=math.radians(66.0),
        min=math.radians(1.0),
        max=math.radians(89.0),
        description="Faces bent more than this from their neighbours start a new island",
    )
    margin: bpy.props.FloatProperty(  # type: ignore[valid-type]
        name="Island Margin",
        default=0.02,
        min=0.0,
        max=0.2,
        description="Space between islands, in UV units",
    )

    def draw(self, context: Any) -> None:
        layout = self.layout
        layout.use_property_split = True
        layout.prop(self, "method")
        if self.method == "SMART_UV":  # the lapped method has no use for them
            layout.prop(self, "angle_limit")
            layout.prop(self, "margin")

    @classmethod
    def poll(cls, context: Any) -> bool:
        if context.mode != "OBJECT":
            cls.poll_message_set("Switch to Object Mode to unwrap for hatching")
            return False
        return True

    def execute(self, context: Any) -> set[str]:
        lapped = self.method == "LAPPED"
        try:
            objects = unwrap_targets(list(context.selected_objects), MAX_LAPPED_TRIANGLES if lapped else None)
            if lapped:
                t0 = time.perf_counter()
                done = unwrap_lapped(context, objects)
        except UnwrapError as exc:
            self.report({"ERROR"}, str(exc))
            return {"CANCELLED"}
        if lapped:
            n = done.meshes
            self.report(
                {"INFO"},
                f"Lapped patches on {n} mesh{'es' if n != 1 else ''}: {done.triangles} triangles, "
                f"{done.patches} patches, {time.perf_counter() - t0:.1f} s",
            )
            if done.split_faces:
                self.report(
                    {"WARNING"},
                    f"{done.split_faces} faces are wider than a patch (large n-gons): strokes break up on "
                    "them; triangulate or subdivide those faces and unwrap again",
                )
            return {"FINISHED"}
        n = unwrap_for_hatching(context, objects, self.angle_limit, self.margin)
        self.report({"INFO"}, f"Unwrapped {n} mesh{'es' if n != 1 else ''} into '{UV_NAME}'")
        return {"FINISHED"}


def menu_object(self: Any, context: Any) -> None:
    self.layout.separator()
    self.layout.operator(TAM_OT_unwrap_for_hatching.bl_idname, icon="UV")


def add_menu() -> None:
    bpy.types.VIEW3D_MT_object.append(menu_object)


def remove_menu() -> None:
    bpy.types.VIEW3D_MT_object.remove(menu_object)


CLASSES = (TAM_OT_unwrap_for_hatching,)
