"""Prelude of the artist tests' Blender snippets (helpers/artist.py ARTIST_PRELUDE): run in a child Blender
before each snippet, which uses what it imports and defines.
"""

import hashlib
import json
import sys
import time

import addon_utils
import bpy
import numpy as np


def _raise(exc):
    raise exc


addon_utils.enable("tam_hatching", default_set=True, handle_error=_raise)
PKG = "tam_hatching"
import tam_hatching.authoring.canvas as gpen  # noqa: E402
from tam_hatching import jobs  # noqa: E402
from tam_hatching.assets import datablocks as tam_assets  # noqa: E402
from tam_hatching.core import bake, builtins, measure, tamfile  # noqa: E402


def srgb(c):
    """Scene-linear to display values, as the bake turns material colours into ink."""
    c = np.clip(np.asarray(c, float), 0, 1)
    return np.where(c <= 0.0031308, c * 12.92, 1.055 * c ** (1 / 2.4) - 0.055)


def gp_material(name, rgba):
    mat = bpy.data.materials.new(name)
    bpy.data.materials.create_gpencil_data(mat)
    mat.grease_pencil.color = rgba
    return mat


def draw(obj, strokes, layer="Strokes"):
    """Put strokes into the layer's first drawing, replacing what is there. Each stroke is a dict:
    uv (n, 2) tile coordinates (local x, z), radius (n,), opacity (n,), material (slot index).
    """
    d = obj.data.layers[layer].frames[0].drawing
    if len(d.strokes):
        d.remove_strokes()
    counts = [len(s["uv"]) for s in strokes]
    d.add_strokes(counts)
    uv = np.concatenate([np.asarray(s["uv"], np.float64) for s in strokes])
    pos = np.zeros((len(uv), 3), np.float32)
    pos[:, 0], pos[:, 2] = uv[:, 0], uv[:, 1]
    d.attributes["position"].data.foreach_set("vector", pos.ravel())
    for name, domain, values in (
        ("radius", "POINT", np.concatenate([np.asarray(s["radius"], np.float32) for s in strokes])),
        ("opacity", "POINT", np.concatenate([np.asarray(s["opacity"], np.float32) for s in strokes])),
    ):
        if d.attributes.get(name) is None:
            d.attributes.new(name, "FLOAT", domain)
        d.attributes[name].data.foreach_set("value", values)  # fetched again: new attributes move data
    mats = np.array([s.get("material", 0) for s in strokes], np.int32)
    if d.attributes.get("material_index") is None:
        d.attributes.new("material_index", "INT", "CURVE")
    d.attributes["material_index"].data.foreach_set("value", mats)
    d.tag_positions_changed()
    return d


def hatching(
    n, seed=0, angle=45.0, length=(0.15, 0.3), radius=0.006, points=8, material=0, origin=(0.0, 0.0)
):
    """N hand-like strokes: jittered direction, slight bow, pressure rising and falling along the stroke."""
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n):
        c = rng.random(2) + np.asarray(origin)
        a = np.radians(angle + rng.normal(0, 6))
        d = np.array([np.cos(a), np.sin(a)])
        nrm = np.array([-d[1], d[0]])
        L = rng.uniform(*length)
        t = np.linspace(-0.5, 0.5, points)
        bow = rng.uniform(-0.03, 0.03) * L * (1 - 4 * t * t)
        uv = c + t[:, None] * L * d + bow[:, None] * nrm
        pressure = rng.uniform(0.5, 1.0) * (0.45 + 0.55 * np.sin(np.pi * (t + 0.5)))
        out.append(
            {
                "uv": uv,
                "radius": radius * pressure,
                "opacity": np.full(points, rng.uniform(0.6, 1.0)),
                "material": material,
            }
        )
    return out


def new_canvas():
    bpy.ops.tam.new_canvas()
    return bpy.context.view_layer.objects.active


def select_only(*objs, active=None):
    for o in bpy.context.view_layer.objects:
        o.select_set(False)
    for o in objs:
        o.select_set(True)
    bpy.context.view_layer.objects.active = active or (objs[0] if objs else None)


def digest(data):
    return hashlib.sha256(bytes(data)).hexdigest()


def setup_render(path, res=64, default_size=32):
    scene = bpy.context.scene
    scene.render.engine = "TAM_HATCHING"
    scene.render.resolution_x = scene.render.resolution_y = res
    scene.render.resolution_percentage = 100
    scene.view_settings.view_transform = "Standard"
    scene.view_settings.look = "None"
    scene.render.dither_intensity = 0.0
    scene.render.image_settings.file_format = "PNG"
    scene.render.filepath = path
    s = scene.tam_hatching
    # Objects without a TAM use the built-in style: keep it small so a test does not generate a big one.
    s.default_tones, s.default_size, s.default_levels = 8, default_size, 1
    if hasattr(s, "use_shadows"):
        s.use_shadows = False


def render(path):
    bpy.context.scene.render.filepath = path
    bpy.ops.render.render(write_still=True)
    return path


def engine_available():
    render = bpy.context.scene.render
    old = render.engine
    try:
        render.engine = "TAM_HATCHING"
    except TypeError:  # not registered (yet)
        return False
    render.engine = old
    return True
