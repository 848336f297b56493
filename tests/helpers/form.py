"""Measures of strokes that follow the form, shared by the lapped-patch tests of the engine and the EEVEE
group: the strokes' local direction from the darkness' structure tensor, the angle to a surface's
principal directions on a grid of pixels, the orientation disorder, and the snippet that ray-casts those
directions from Blender.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from helpers import meshes
from helpers.render_scene import blur

# Snippet code (after SCENE_PRELUDE, with `cam` the orthographic camera of ortho scale ORTHO and `res`
# the image size): principal_directions(ob, step, torus=True) -> (2, n, n) screen angles in degrees
# (image x right, y down) of a torus' two principal directions (around the tube, along the ring) per
# grid pixel (every `step` px) where the pixel's ray hits it, NaN elsewhere; for another object 0 where
# it is hit.
PRINCIPAL_DIRECTIONS = r"""
from mathutils import Vector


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
"""

# Snippet code (after SCENE_PRELUDE, with `tam` a TAM data-block): the form tests' view, an orthographic
# camera `cam` of ortho scale ORTHO 45 degrees down at a torus, and add_torus(), a smooth-shaded torus with
# the TAM and stroke scale 4, its UV map removed (keep_uvs: left), for principal_directions (appended).
TORUS_VIEW = (
    r"""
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
"""
    + PRINCIPAL_DIRECTIONS
)

# Snippet code (after SCENE_PRELUDE; argv: TAM path, output folder, size in px, tube_file's file): the
# deformation tests' scene, an orthographic front view of 100 px per metre and a tube `cyl` (radius 0.5,
# height 2, no UV map, its x from -0.65 to 0.35 m) bound with weight 1 to the bone of `rig` (pose bone
# `pose`), with a shape key `key` that moves it 0.3 m along x (value 0).
RIGGED_TUBE = r"""
import json
tam_path, out, res = sys.argv[1], sys.argv[2], int(sys.argv[3])
tube = json.loads(open(sys.argv[4]).read())
setup_render(res=res)
tam = load_tam(tam_path)
add_camera(location=(0, -5, 0), rotation=(math.pi / 2, 0, 0), ortho=res / 100.0)  # 100 px per metre
add_sun(theta=math.radians(60), phi=math.radians(-40))
mesh = bpy.data.meshes.new("tube")
mesh.from_pydata([tuple(p) for p in tube["positions"]], [], [tuple(t) for t in tube["triangles"]])
mesh.shade_smooth()
cyl = bpy.data.objects.new("tube", mesh)
scene.collection.objects.link(cyl)
cyl.location.x = -0.15
cyl.tam_hatching.tam = tam
cyl.tam_hatching.stroke_scale = 2.0
arm_data = bpy.data.armatures.new("rig")
rig = bpy.data.objects.new("rig", arm_data)
scene.collection.objects.link(rig)
bpy.context.view_layer.objects.active = rig
bpy.ops.object.mode_set(mode="EDIT")
bone = arm_data.edit_bones.new("bone")
bone.head, bone.tail = (0, 0, -1), (0, 0, 1)
bpy.ops.object.mode_set(mode="OBJECT")
cyl.vertex_groups.new(name="bone").add(list(range(len(mesh.vertices))), 1.0, "REPLACE")
cyl.modifiers.new("rig", "ARMATURE").object = rig
pose = rig.pose.bones["bone"]
cyl.shape_key_add(name="Basis")
key = cyl.shape_key_add(name="moved")
for point in key.data:
    point.co.x += 0.3
key.value = 0.0
"""


def tube_file(folder: Path) -> Path:
    """The RIGGED_TUBE snippet's tube (helpers.meshes.cylinder) as a JSON file in ``folder``."""
    p, t = meshes.cylinder(radius=0.5, height=2.0, nu=64, nv=40)[:2]
    path = folder / "tube.json"
    path.write_text(json.dumps({"positions": p.tolist(), "triangles": t.tolist()}))
    return path


def tube_inside(res: int, shift: float = 0.3) -> np.ndarray:
    """Pixels of a RIGGED_TUBE frame inside the tube at rest and moved ``shift`` m along x, 4 px from
    its outline (rows: z from the top, columns: x).
    """
    px = (np.arange(res) + 0.5 - res / 2) / 100.0
    inside_x = (px > -0.65 + shift + 0.04) & (px < 0.35 - 0.04)
    return (np.abs(px) < 1.0 - 0.04)[:, None] & inside_x[None, :]


def tensor(d: np.ndarray, sigma: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The darkness' structure tensor (Jxx, Jxy, Jyy) averaged over a Gaussian of sigma px."""
    gy, gx = np.gradient(d)
    return blur(gx * gx, sigma), blur(gx * gy, sigma), blur(gy * gy, sigma)


def stroke_angles(d: np.ndarray, sigma: float = 2.0) -> np.ndarray:
    """The strokes' local direction per pixel, degrees (image x right, y down): the structure tensor's weak
    axis, across the darkness' gradient.
    """
    jxx, jxy, jyy = tensor(d, sigma)
    return np.degrees(0.5 * np.arctan2(2 * jxy, jxx - jyy)) + 90.0


def disorder_map(d: np.ndarray, sigma: float = 4.0, spread: float = 6.0) -> np.ndarray:
    """1 - coherence of the doubled-angle stroke field (the structure tensor's direction at `sigma` px,
    as unit vectors) averaged over `spread` px, per pixel.
    """
    jxx, jxy, jyy = tensor(d, sigma)
    z = (jxx - jyy) + 2j * jxy
    z = z / np.maximum(np.abs(z), 1e-12)
    z = blur(z.real, spread) + 1j * blur(z.imag, spread)
    return 1.0 - np.abs(z)


def stroke_end_maps(d: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Per pixel: |darkness gradient| along the local stroke direction (large where strokes end) and across
    it (large on every stroke's sides); their ratio over a region counts its stroke ends against its strokes.
    """
    gy, gx = np.gradient(blur(d, 0.7))
    jxx, jxy, jyy = tensor(d, 3.0)
    a = 0.5 * np.arctan2(2 * jxy, jxx - jyy) + np.pi / 2
    return np.abs(gx * np.cos(a) + gy * np.sin(a)), np.abs(gy * np.cos(a) - gx * np.sin(a))


def hatched(d: np.ndarray, spread: float = 6.0) -> np.ndarray:
    """Pixels where strokes show: neither paper nor solid ink around them."""
    m = blur(d, spread)
    return (m > 0.08) & (m < 0.8) & (blur((d > 0.02).astype(float), spread) > 0.05)


def interior(hit: np.ndarray, cells: int = 4) -> np.ndarray:
    """Grid cells whose neighbours within `cells` are all on the surface (away from outlines, whose edge
    against the background is no stroke).
    """
    out = hit.copy()
    for dy in range(-cells, cells + 1):
        for dx in range(-cells, cells + 1):
            out &= np.roll(np.roll(hit, dy, axis=0), dx, axis=1)
    return out


def grid(a: np.ndarray, step: int, shape: tuple[int, ...]) -> np.ndarray:
    """Every `step`-th pixel (from step // 2), cut to the grid's shape."""
    return a[step // 2 :: step, step // 2 :: step][: shape[0], : shape[1]]


def angle_error(d: np.ndarray, directions: np.ndarray, mask: np.ndarray, step: int) -> np.ndarray:
    """Per grid pixel in mask: the angle between the strokes and the nearer of the two principal
    directions (degrees, 0 to 90).
    """
    a = grid(stroke_angles(d), step, mask.shape)
    diff = np.abs((a[None] - directions + 90.0) % 180.0 - 90.0)
    return diff.min(axis=0)[mask]
