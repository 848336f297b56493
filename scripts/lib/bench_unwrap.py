"""Unwrap for Hatching in Blender: the lapped method's time at about 50k faces (against Smart UV Project),
and the render frame time of the lapped patches against a UV map on the same mesh (figures printed only).
"""

from __future__ import annotations

import math
import os
import platform
import statistics
import sys
import time

import numpy as np
from _blender import enable_addon

FRAMES = 6  # per path, interleaved
GOAL_SECONDS = 3.0  # the lapped unwrap of about 50k faces
GOAL_RATIO = 1.3  # the lapped frame against the UV map's


def _timed(fn):
    w, c = time.perf_counter(), time.process_time()
    out = fn()
    return out, time.perf_counter() - w, time.process_time() - c


def _against(value: float, goal: float) -> str:
    return f"met ({value / goal:.2f} of it)" if value <= goal else f"missed ({value / goal:.2f}x it)"


def _unwrap(bpy, ob, method: str) -> tuple[float, float]:
    bpy.ops.object.select_all(action="DESELECT")
    ob.select_set(True)
    bpy.context.view_layer.objects.active = ob
    _, wall, cpu = _timed(lambda: bpy.ops.tam.unwrap_for_hatching(method=method))
    return wall, cpu


def _uv_scale(mesh, k: float, uv_name: str) -> float:
    """The stroke scale giving as many tiles per object unit on the Smart UV map (packed into the unit
    square) as k does on the lapped patches: k times the root of surface area over UV area.
    """
    n_tri, n_loop = len(mesh.loop_triangles), len(mesh.loops)
    loops = np.empty(n_tri * 3, np.int64)
    mesh.loop_triangles.foreach_get("loops", loops)
    area = np.empty(n_tri, np.float64)
    mesh.loop_triangles.foreach_get("area", area)
    uv = np.empty(n_loop * 2, np.float64)
    mesh.uv_layers[uv_name].uv.foreach_get("vector", uv)
    a, b, c = np.moveaxis(uv.reshape(-1, 2)[loops.reshape(-1, 3)], 1, 0)
    uv_area = 0.5 * np.abs((b - a)[:, 0] * (c - a)[:, 1] - (b - a)[:, 1] * (c - a)[:, 0])
    return k * math.sqrt(area.sum() / uv_area.sum())


def _frame(bpy, objects: list, shown) -> float:
    """Seconds of one render with only ``shown`` of ``objects`` visible."""
    for o in objects:
        o.hide_render = o is not shown
    t0 = time.perf_counter()
    bpy.ops.render.render()
    return time.perf_counter() - t0


def _meshes(bpy) -> list:
    """A torus of 51,200 triangles and Suzanne subdivided three times (31,488 quads, 62,976 triangles)."""
    bpy.ops.mesh.primitive_torus_add(major_segments=256, minor_segments=100)
    torus = bpy.context.object
    bpy.ops.mesh.primitive_monkey_add(location=(4, 0, 0))
    monkey = bpy.context.object
    sub = monkey.modifiers.new("subsurf", "SUBSURF")
    sub.levels = 3
    bpy.ops.object.modifier_apply(modifier=sub.name)
    out = []
    for ob in (torus, monkey):
        bpy.ops.object.select_all(action="DESELECT")
        ob.select_set(True)
        bpy.context.view_layer.objects.active = ob
        bpy.ops.object.shade_smooth()
        ob.data.uv_layers.remove(ob.data.uv_layers[0])
        ob.tam_hatching.stroke_scale = 4.0
        out.append(ob)
    return out


def main() -> int:
    import bpy

    enable_addon()
    from tam_hatching.render.unwrap import UV_NAME

    bpy.ops.wm.read_homefile(use_empty=True)
    scene = bpy.context.scene
    print(f"machine: {platform.machine()}, {os.cpu_count()} cores; Blender {bpy.app.version_string}")
    print(f"load average at start: {os.getloadavg()[0]:.1f} (a shared machine: wall times grow with it)")
    print(f"goal: the lapped unwrap of about 50k faces in {GOAL_SECONDS:g} s or less; seconds as wall/CPU\n")
    print(f"{'mesh':10s}{'faces':>7s}{'tris':>7s}{'lapped':>12s}{'Smart UV':>12s}  lapped against the goal")
    meshes = _meshes(bpy)
    for ob in meshes:
        mesh = ob.data
        mesh.calc_loop_triangles()
        lap = _unwrap(bpy, ob, "LAPPED")
        copy = ob.copy()
        copy.data = mesh.copy()
        scene.collection.objects.link(copy)
        smart = _unwrap(bpy, copy, "SMART_UV")  # removes the copy's lapped attributes
        copy.data.calc_loop_triangles()
        copy.tam_hatching.stroke_scale = _uv_scale(copy.data, ob.tam_hatching.stroke_scale, UV_NAME)
        print(
            f"{ob.name:10s}{len(mesh.polygons):7d}{len(mesh.loop_triangles):7d}"
            f"{lap[0]:7.2f}/{lap[1]:4.2f}{smart[0]:7.2f}/{smart[1]:4.2f}  {_against(lap[0], GOAL_SECONDS)}"
        )
        ob["uv twin"] = copy.name

    # Frame time: each mesh alone, drawn through its lapped patches and (the copy) through the Smart UV map.
    scene.render.engine = "TAM_HATCHING"
    scene.render.resolution_x, scene.render.resolution_y = 640, 480
    cam = bpy.data.objects.new("cam", bpy.data.cameras.new("cam"))
    scene.collection.objects.link(cam)
    scene.camera = cam
    sun = bpy.data.objects.new("sun", bpy.data.lights.new("sun", "SUN"))
    sun.rotation_euler = (math.radians(50), 0.0, math.radians(30))
    scene.collection.objects.link(sun)
    print(f"\nrender frame, 640x480, one sun: seconds, median of {FRAMES} interleaved after a warm-up")
    print(
        f"goal: the lapped frame at most {GOAL_RATIO:g}x the UV map's (the UV map at as many tiles per unit)"
    )
    print(f"{'mesh':10s}{'lapped':>9s}{'UV map':>9s}{'ratio':>7s}  against the goal")
    everything = [o for o in scene.objects if o.type == "MESH"]
    for ob in meshes:
        twin = bpy.data.objects[ob["uv twin"]]
        cam.location = ob.location + type(ob.location)((0.0, -4.5, 4.5))
        cam.rotation_euler = (math.pi / 4, 0.0, 0.0)

        twin.location = ob.location

        _frame(bpy, everything, ob), _frame(bpy, everything, twin)  # warm-up: shaders, textures, arrays
        lapped, uv = [], []
        for i in range(FRAMES):
            for shown, times in ((ob, lapped), (twin, uv)) if i % 2 == 0 else ((twin, uv), (ob, lapped)):
                times.append(_frame(bpy, everything, shown))
        a, b = statistics.median(lapped), statistics.median(uv)
        print(f"{ob.name:10s}{a:9.3f}{b:9.3f}{a / b:7.2f}  {_against(a / b, GOAL_RATIO)}")
    print(f"\nload average at end: {os.getloadavg()[0]:.1f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
