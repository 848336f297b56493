"""Blender snippet of tests/render/test_uv_islands.py (ISLANDS), run after scene_prelude."""

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from ..child import bpy, emit
    from ..scene_prelude import (
        add_camera,
        add_sun,
        load_tam,
        math,
        render_png,
        scene,
        setup_render,
        sys,
    )

tam_path, out, h = sys.argv[1], sys.argv[2], int(sys.argv[3])
setup_render(res=2 * h, res_y=h)
tam = load_tam(tam_path)


def grid_island(x0, joined):
    """A 2 x 2 grid of quads over x0..x0+1, y -0.5..0.5, UVs 0..1 across it: one island when the quads
    share their vertices, four (same UVs) when each has its own.
    """
    verts, faces, uvs = [], [], []
    if joined:
        verts = [(x0 + i / 2, j / 2 - 0.5, 0.0) for j in range(3) for i in range(3)]
        for j in range(2):
            for i in range(2):
                faces.append([j * 3 + i, j * 3 + i + 1, (j + 1) * 3 + i + 1, (j + 1) * 3 + i])
        uvs = [(v[0] - x0, v[1] + 0.5) for v in verts]
        return verts, faces, uvs
    for j in range(2):
        for i in range(2):
            base = len(verts)
            for a, b in ((0, 0), (1, 0), (1, 1), (0, 1)):
                verts.append((x0 + (i + a) / 2, (j + b) / 2 - 0.5, 0.0))
            faces.append([base, base + 1, base + 2, base + 3])
    uvs = [(v[0] - x0, v[1] + 0.5) for v in verts]
    return verts, faces, uvs


def make(joined):
    verts, faces, uvs = grid_island(-1.0, joined)
    n = len(verts)
    verts += [(0, -0.5, 0), (1, -0.5, 0), (1, 0.5, 0), (0, 0.5, 0)]  # the second island: one quad
    faces.append([n, n + 1, n + 2, n + 3])
    uvs += [(0, 0), (1, 0), (1, 1), (0, 1)]
    me = bpy.data.meshes.new("islands")
    me.from_pydata(verts, [], faces)
    layer = me.uv_layers.new(name="UVMap")
    for loop in me.loops:
        layer.uv[loop.index].vector = uvs[loop.vertex_index]
    ob = bpy.data.objects.new("islands", me)
    scene.collection.objects.link(ob)
    ob.tam_hatching.tam = tam
    ob.tam_hatching.scheme = "THRESHOLD"
    ob.tam_hatching.stroke_scale = h / 64.0
    return ob


add_camera(location=(0, 0, 4), ortho=2.0)
add_sun(theta=math.acos(0.5))
paths = {}
for joined in (True, False):
    ob = make(joined)
    for on in (False, True):
        ob.tam_hatching.tile_variation = on
        paths[f"{int(joined)}{int(on)}"] = render_png(f"{out}/islands_{int(joined)}{int(on)}.png")
    bpy.data.objects.remove(ob)
emit(paths)
