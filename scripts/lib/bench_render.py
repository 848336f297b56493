"""Render cost of the TAM engine against Workbench and EEVEE on the same scene (figures printed only).

What users render: the demo scene (Suzanne box-projected, the globe with its modulation map, a sun with
shadows, a fill light; lines on) at 640x480 with each scheme, and with Suzanne at about 250k triangles,
per frame in one process; then farm mode, whole processes rendering one frame; each against Workbench
and EEVEE on the same scene, interleaved. Then GPU texture memory per scheme against the paper's figures,
and the viewport's cost per redraw (Rendered mode and the Solid-mode preview) without pixel read-back;
last, frame time against the number of objects (``scripts/bench render objects`` runs only that).
"""

from __future__ import annotations

import os
import platform
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from _blender import enable_addon

REPEATS = 6  # even: TAM and Workbench follow EEVEE equally often
FARM_REPEATS = 3
REDRAWS = 20


def _finish(off) -> None:
    """Wait for the queued draws: gpu.state has no finish/flush, but reading pixels back is synchronous
    (glReadPixels waits for the draws into that framebuffer), and one pixel costs next to nothing.
    """
    import gpu

    with off.bind():
        gpu.state.active_framebuffer_get().read_color(0, 0, 1, 1, 4, 0, "UBYTE")


def _time_redraws(prepare, draw) -> tuple[float, float]:
    """(cold first draw, mean warm redraw) in ms.  ``prepare()`` builds the cache, outside any bound
    framebuffer (as Blender's view_update / our depsgraph handler do); ``draw()`` is one redraw and
    returns the GPUOffScreen it drew into.
    """
    t0 = time.perf_counter()
    prepare()
    _finish(draw())
    cold = time.perf_counter() - t0
    _finish(draw())  # warm-up
    t0 = time.perf_counter()
    for _ in range(REDRAWS):
        off = draw()
    _finish(off)  # once, after the loop: the loop itself reads nothing back
    return cold * 1e3, (time.perf_counter() - t0) / REDRAWS * 1e3


def _viewport_figures(bpy, scene, suzanne) -> None:
    import gpu

    from tam_hatching.assets import datablocks as tam_assets
    from tam_hatching.render import gpu_textures, pipeline, solid_overlay
    from tam_hatching.render import rendered_viewport as viewport

    size = 512
    suzanne.modifiers["Subdivision"].levels = suzanne.modifiers["Subdivision"].render_levels = 2
    scene.render.resolution_x = scene.render.resolution_y = size
    dg = bpy.context.evaluated_depsgraph_get()
    view = pipeline.camera_view(dg, scene.camera, size, size)
    print(
        f"\nViewport, Suzanne 15.7k tris, {size}x{size}: ms per redraw without read-back "
        f"(mean of {REDRAWS} after one warm-up)"
    )
    print(
        "  cold = first draw of a new cache: mesh arrays, batches, shadow map, TAM textures "
        "(shaders already compiled by the renders above)"
    )

    gpu_textures.clear_cache()
    state = viewport.ViewState()
    cold, warm = _time_redraws(
        lambda: viewport.update_state(state, dg, first=True),
        lambda: viewport.draw_view(state, dg, view, size, size),
    )
    state.free()
    print(f"  {'Rendered mode (draw_view)':34s}{warm:8.1f} ms   cold {cold:8.1f} ms")

    # The Solid-mode preview draws objects with a TAM of their own: give Suzanne the scene's default one.
    s = scene.tam_hatching
    tam = pipeline.default_tam(
        s.default_style, s.default_tones, s.default_size, s.default_levels, s.default_seed
    )
    suzanne.tam_hatching.tam = tam_assets.store_tam(tam, "Bench TAM")
    dg = bpy.context.evaluated_depsgraph_get()
    gpu_textures.clear_cache()
    preview = solid_overlay.PreviewState()
    target = gpu.types.GPUOffScreen(size, size)  # stands in for Blender's overlay framebuffer

    def solid():
        with target.bind():
            gpu.state.active_framebuffer_get().clear(color=(1.0, 1.0, 1.0, 1.0), depth=1.0)
            solid_overlay.draw_preview(preview, dg, view.view, view.proj, size, size)
        return target

    cold, warm = _time_redraws(lambda: solid_overlay.refresh(preview, dg), solid)
    preview.cache.free()
    target.free()
    print(
        f"  {'Solid preview (draw_preview)':34s}{warm:8.1f} ms   cold {cold:8.1f} ms "
        "(clears the target; cold decodes the TAM carrier)"
    )


ENGINES = (("TAM", "TAM_HATCHING"), ("Workbench", "BLENDER_WORKBENCH"), ("EEVEE", "BLENDER_EEVEE"))

# A farm task: a fresh process opens the file and renders one frame (the add-on enabled, as installed).
FARM_CHILD = r"""
import sys, time
t0 = time.perf_counter()
sys.path.insert(0, sys.argv[1])
from _blender import enable_addon
import bpy
enable_addon()
bpy.ops.wm.open_mainfile(filepath=sys.argv[2], load_ui=False)
scene = bpy.context.scene
scene.render.engine = sys.argv[3]
scene.frame_set(int(sys.argv[4]))
scene.render.filepath = sys.argv[5]
bpy.ops.render.render(write_still=True)
"""


def _frame_seconds(bpy, scene, engine: str, frame: int) -> tuple[float, float]:
    """(wall-clock, CPU) seconds of one frame.  CPU time counts this process's threads (llvmpipe's
    rasterizer threads too), so it moves less than wall-clock time with other processes' load.
    """
    scene.render.engine = engine
    scene.frame_set(frame)
    t0, c0 = time.perf_counter(), time.process_time()
    bpy.ops.render.render()
    return time.perf_counter() - t0, time.process_time() - c0


def _per_frame(bpy, scene, label: str) -> None:
    """Frames of the animation, the three engines interleaved frame by frame (other processes' load falls
    on all three alike); medians.  The frame after an EEVEE render runs slower (on llvmpipe here, TAM
    after EEVEE 0.20 s against 0.16 s after Workbench): EEVEE goes first, then TAM and Workbench take
    turns at following it.
    """
    for _name, engine in ENGINES:
        _frame_seconds(bpy, scene, engine, scene.frame_start)  # warm-up: shaders, textures, caches
    times: dict[str, list[tuple[float, float]]] = {name: [] for name, _e in ENGINES}
    for i in range(REPEATS):
        frame = scene.frame_start + (i * 7) % max(scene.frame_end - scene.frame_start + 1, 1)
        tam, workbench, eevee = ENGINES
        for name, engine in (eevee, tam, workbench) if i % 2 == 0 else (eevee, workbench, tam):
            times[name].append(_frame_seconds(bpy, scene, engine, frame))
    tam, wb, ev = (statistics.median(t[0] for t in times[name]) for name, _e in ENGINES)
    cpu_tam, cpu_wb = (statistics.median(t[1] for t in times[name]) for name in ("TAM", "Workbench"))
    print(
        f"{label:44s}{tam:8.3f}{wb:11.3f}{ev:8.3f}{tam / wb:8.2f}{tam / ev:10.2f}{cpu_tam / cpu_wb:12.2f}",
        flush=True,
    )


def _farm(blend: Path, out: Path, frame: int, cache: Path | None = None) -> dict[str, list[float]]:
    """Seconds of whole 1-frame processes per engine, interleaved."""
    env = dict(os.environ)
    if cache is not None:
        env["TAM_HATCHING_CACHE"] = str(cache)
    times: dict[str, list[float]] = {name: [] for name, _e in ENGINES}
    for i in range(FARM_REPEATS if cache is None else 1):
        for name, engine in ENGINES if cache is None else ENGINES[:1]:
            t0 = time.perf_counter()
            subprocess.run(
                [
                    sys.executable,
                    "-c",
                    FARM_CHILD,
                    str(Path(__file__).parent),
                    str(blend),
                    engine,
                    str(frame),
                    str(out / f"{name}_{i}.png"),
                ],
                check=True,
                env=env,
                stdout=subprocess.DEVNULL,
                stderr=subprocess.DEVNULL,
            )
            times[name].append(time.perf_counter() - t0)
    return times


def _eevee_group_figures(bpy, scene, suzanne) -> None:
    """EEVEE with the TAM Hatching node group in the materials against plain EEVEE, same scene: the
    meshes swap between a plain material and a hatched copy of it, frame by frame (A B A B ...), so
    that the load of a shared machine falls on both alike.
    """
    from tam_hatching.nodes import eevee_group, eevee_materials

    suzanne.modifiers["Subdivision"].levels = suzanne.modifiers["Subdivision"].render_levels = 2
    scene.render.resolution_x = scene.render.resolution_y = 512
    scene.render.engine = eevee_group.EEVEE_ENGINE
    meshes = [o for o in scene.objects if o.type == "MESH"]
    plain, hatched = [], []
    for ob in meshes:
        mat = bpy.data.materials.new(f"{ob.name} plain")
        ob.data.materials.clear()
        ob.data.materials.append(mat)
        plain.append(mat)
        hatched.append(mat.copy())
        ob.material_slots[0].material = hatched[-1]
    eevee_materials.hatch_objects(meshes, scene)

    def frame(mats) -> float:
        for ob, mat in zip(meshes, mats, strict=True):
            ob.material_slots[0].material = mat
        t0 = time.perf_counter()
        bpy.ops.render.render()
        return time.perf_counter() - t0

    frame(plain), frame(hatched)  # warm-up: shader compilation
    t_plain = t_hatched = 0.0
    for _ in range(REPEATS):
        t_plain += frame(plain)
        t_hatched += frame(hatched)
    t_plain, t_hatched = t_plain / REPEATS, t_hatched / REPEATS
    print(
        f"\nEEVEE node group, Suzanne 15.7k tris, 512x512, 1 sample, frames alternating: "
        f"{t_hatched:.3f} s a frame with the group, {t_plain:.3f} s plain: {t_hatched / t_plain:.2f}x "
        f"(aim at most 1.3x)"
    )


OBJECT_COUNTS = (10, 300, 2000)
OBJECT_REPEATS = 3


def _cubes_scene(bpy, count: int):
    """The current scene emptied and filled with ``count`` linked-duplicate cubes (one mesh) in a grid,
    one sun and a camera that frames them all, 960x540.
    """
    scene = bpy.context.scene
    for ob in list(bpy.data.objects):
        bpy.data.objects.remove(ob)
    scene.render.engine = "TAM_HATCHING"
    scene.render.resolution_x, scene.render.resolution_y = 960, 540
    scene.render.resolution_percentage = 100
    scene.view_settings.view_transform = "Standard"
    mesh = bpy.data.meshes.get("bench cube")
    if mesh is None:
        import bmesh

        mesh = bpy.data.meshes.new("bench cube")
        bm = bmesh.new()
        bmesh.ops.create_cube(bm, size=1.0)
        bm.to_mesh(mesh)
        bm.free()
    cols = max(round((count * 16 / 9) ** 0.5), 1)
    rows = -(-count // cols)
    for i in range(count):
        ob = bpy.data.objects.new(f"cube {i}", mesh)
        r, c = divmod(i, cols)
        ob.location = (1.6 * (c - (cols - 1) / 2), 1.6 * (r - (rows - 1) / 2), 0.0)
        ob.rotation_euler = (0.3 * (i % 7), 0.2 * (i % 5), 0.1 * (i % 11))
        scene.collection.objects.link(ob)
    sun = bpy.data.objects.new("sun", bpy.data.lights.new("sun", "SUN"))
    sun.rotation_euler = (0.6, 0.3, 0.8)
    scene.collection.objects.link(sun)
    cam_data = bpy.data.cameras.new("camera")
    cam_data.type = "ORTHO"
    cam_data.ortho_scale = 1.6 * max(cols, rows * 16 / 9) + 2.0
    cam = bpy.data.objects.new("camera", cam_data)
    cam.location = (0.0, 0.0, 20.0)
    scene.collection.objects.link(cam)
    scene.camera = cam
    return scene


def _object_counts(bpy) -> None:
    """Frame time against the number of objects: linked-duplicate cubes, TAM beside Workbench in this
    process, interleaved; medians of OBJECT_REPEATS frames after a warm-up.
    """
    print(f"\nObjects: linked-duplicate cubes, one sun, 960x540; seconds, median of {OBJECT_REPEATS} frames")
    print(f"{'cubes':>8s}{'TAM':>8s}{'Workbench':>11s}{'TAM/WB':>8s}")
    engines = (("TAM", "TAM_HATCHING"), ("Workbench", "BLENDER_WORKBENCH"))
    for count in OBJECT_COUNTS:
        scene = _cubes_scene(bpy, count)
        times: dict[str, list[float]] = {name: [] for name, _e in engines}
        for _name, engine in engines:
            _frame_seconds(bpy, scene, engine, 1)  # warm-up
        for i in range(OBJECT_REPEATS):
            for name, engine in engines if i % 2 == 0 else engines[::-1]:
                times[name].append(_frame_seconds(bpy, scene, engine, 1)[0])
        tam, wb = (statistics.median(times[name]) for name, _e in engines)
        print(f"{count:8d}{tam:8.3f}{wb:11.3f}{tam / wb:8.2f}", flush=True)
    print("goal: TAM at most 0.6x Workbench at 2,000 objects")


def main() -> int:
    import bpy

    enable_addon()
    from tam_hatching import demo_scene

    if sys.argv[1:] == ["objects"]:
        _object_counts(bpy)
        return 0

    print(
        f"machine: {platform.machine()}, {os.cpu_count()} cores; GPU: Blender's OpenGL context "
        f"(llvmpipe where there is no GPU). The machine may be shared: every figure below is a median of "
        f"runs interleaved with the other engines, so read the ratios."
    )
    print(
        f"\nPer frame, in one process: seconds, median of {REPEATS} frames of the animation after a warm-up"
    )
    print(
        f"{'scene (640x480)':44s}{'TAM':>8s}{'Workbench':>11s}{'EEVEE':>8s}{'TAM/WB':>8s}{'TAM/EEVEE':>10s}"
        f"{'TAM/WB CPU':>12s}"
    )
    scene = demo_scene.build(frames=48, resolution=(640, 480))
    scene.eevee.taa_render_samples = 1
    scene.tam_hatching.use_lines = True
    objects = [o for o in scene.objects if o.type == "MESH"]
    made = {o.name: o.tam_hatching.scheme for o in objects}
    tmp = Path(tempfile.mkdtemp(prefix="tam-bench-"))
    try:
        blend = tmp / "demo.blend"
        bpy.ops.wm.save_as_mainfile(filepath=str(blend), copy=True)
        _per_frame(bpy, scene, "demo: volume + threshold/modulation, lines")
        for scheme in ("VOLUME", "THRESHOLD", "BLEND6"):
            for o in objects:
                o.tam_hatching.scheme = scheme
            _per_frame(bpy, scene, f"demo: both {scheme.lower()}, modulation, lines")
        for o in objects:
            o.tam_hatching.scheme = made[o.name]
        sub = bpy.data.objects["Suzanne"].modifiers["Subdivision"]
        sub.levels = sub.render_levels = 4
        _per_frame(bpy, scene, "demo, Suzanne 248k tris (252k in all)")
        sub.levels = sub.render_levels = 2
        scene.tam_hatching.stroke_size = "WORLD"
        _per_frame(bpy, scene, "demo, World stroke size (no octaves)")
        scene.tam_hatching.stroke_size = "RELATIVE"
        ground = [o for o in objects if o.name in ("Floor", "Backdrop")]
        for o in ground:
            o.hide_render = True
        _per_frame(bpy, scene, "demo without floor and backdrop")
        for o in ground:
            o.hide_render = False
        print("goal: TAM at most 0.5x Workbench per frame on the demo")

        print(
            f"\nFarm mode: whole processes that open demo.blend, render frame 24 (median of {FARM_REPEATS})"
        )
        farm = _farm(blend, tmp, 24)
        med = {name: statistics.median(t) for name, t in farm.items()}
        wb, ev = med["Workbench"], med["EEVEE"]
        for name, t in med.items():
            print(f"  {name:10s}{t:8.2f} s   {t / wb:5.2f}x Workbench   {t / ev:5.2f}x EEVEE")
        cold = _farm(blend, tmp, 24, cache=tmp / "empty-cache")["TAM"][0]
        print(f"  {'TAM, built-in TAM cache empty (first task on a machine)':s}: {cold:.2f} s")
        print("goal: a 1-frame TAM process at most 1.5x Workbench's")
    finally:
        shutil.rmtree(tmp, ignore_errors=True)

    # The memory and viewport figures: Suzanne alone, 512x512.
    bpy.data.objects.remove(bpy.data.objects["Globe"])
    scene.tam_hatching.use_lines = False
    suzanne = bpy.data.objects["Suzanne"]
    scene.render.resolution_x = scene.render.resolution_y = 512
    from tam_hatching.core import measure
    from tam_hatching.render import gpu_textures, pipeline

    tam = pipeline.scene_default_tam(scene)
    scene.render.engine = "TAM_HATCHING"
    bpy.ops.render.render()  # a GPU context is there after a render
    sizes = "/".join(map(str, tam.sizes))
    print(f"\nGPU texture memory, the scene's default TAM ({len(tam.tones)} tones, {sizes}):")
    for scheme in ("VOLUME", "THRESHOLD", "BLEND6"):
        tex = gpu_textures.build_textures(tam, scheme)
        print(f"  {scheme:10s}{tex.gpu_bytes / 1e6:8.2f} MB")
    p = measure.PAPER_BYTES
    print(
        f"  paper (2002): volume {p['volume'] / 1e6:.1f} MB "
        f"({p['volume with alpha'] / 1e6:.1f} with alpha), "
        f"thresholds {p['thresholds'] / 1e6:.1f} MB, six-tone {p['six-tone'] / 1e6:.1f} MB"
    )

    _viewport_figures(bpy, scene, suzanne)
    _eevee_group_figures(bpy, scene, suzanne)
    _object_counts(bpy)
    return 0


if __name__ == "__main__":
    sys.exit(main())
