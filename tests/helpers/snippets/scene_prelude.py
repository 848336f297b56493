"""Prelude of the render tests' Blender snippets (helpers/render_scene.py SCENE_PRELUDE): run in a child
Blender before each snippet, which uses what it imports and defines. It enables the add-on from the checkout
and defines helpers to build small scenes.
"""

import math
import sys

import bpy
import numpy as np

import tam_hatching
from tam_hatching import compat
from tam_hatching.assets import datablocks as tam_assets
from tam_hatching.core import tamfile
from tam_hatching.render import pipeline

tam_hatching.register()
bpy.ops.wm.read_homefile(use_empty=True)
scene = bpy.context.scene


def setup_render(res=128, res_y=None, tones=63, size=128, levels=3, tone_from="SIMPLE"):
    """Simple N.L tone by default: these tests set tone targets in its units (sun strength 1 = full light)."""
    scene.render.engine = "TAM_HATCHING"
    scene.render.resolution_x = res
    scene.render.resolution_y = res if res_y is None else res_y
    scene.render.resolution_percentage = 100
    scene.view_settings.view_transform = "Standard"
    scene.view_settings.look = "None"
    scene.render.dither_intensity = 0.0
    scene.render.image_settings.file_format = "PNG"
    scene.render.image_settings.color_mode = "RGBA"
    s = scene.tam_hatching
    s.default_tones, s.default_size, s.default_levels = tones, size, levels
    s.use_shadows = False
    s.tone_from = tone_from


def load_tam(path, name="test"):
    return tam_assets.store_tam(tamfile.load(path), name)


def add_camera(location=(0, 0, 4), rotation=(0, 0, 0), ortho=None, lens=50.0):
    data = bpy.data.cameras.new("cam")
    data.lens = lens
    data.sensor_fit = "HORIZONTAL"
    if ortho is not None:
        data.type = "ORTHO"
        data.ortho_scale = ortho
    cam = bpy.data.objects.new("cam", data)
    cam.location, cam.rotation_euler = location, rotation
    scene.collection.objects.link(cam)
    scene.camera = cam
    return cam


def add_sun(theta=0.0, phi=0.0, energy=1.0):
    """A sun whose light makes angle theta with +Z (tilted toward +Y, then turned by phi about Z)."""
    data = bpy.data.lights.new("sun", type="SUN")
    data.energy = energy
    sun = bpy.data.objects.new("sun", data)
    sun.rotation_euler = (theta, 0.0, phi)
    scene.collection.objects.link(sun)
    return sun


def aim_sun(sun, direction):
    """Point a light so that it shines along `direction` (world)."""
    from mathutils import Vector

    sun.rotation_euler = Vector(direction).normalized().to_track_quat("-Z", "Y").to_euler()
    return sun


def add_plane(size=2.0, location=(0, 0, 0), tam=None, scheme="VOLUME", scale=1.0):
    bpy.ops.mesh.primitive_plane_add(size=size, location=location)
    ob = bpy.context.object
    ob.tam_hatching.scheme = scheme
    ob.tam_hatching.stroke_scale = scale
    if tam is not None:
        ob.tam_hatching.tam = tam
    return ob


def add_bone_rig(ob):
    """An armature of one bone from (0, 0, -1) to (0, 0, 1), every vertex of ``ob`` bound to it with weight
    1 by an Armature modifier (after the others); returns the pose bone (its local x is the world x).
    """
    arm_data = bpy.data.armatures.new("rig")
    rig = bpy.data.objects.new("rig", arm_data)
    scene.collection.objects.link(rig)
    bpy.context.view_layer.objects.active = rig
    bpy.ops.object.mode_set(mode="EDIT")
    bone = arm_data.edit_bones.new("bone")
    bone.head, bone.tail = (0, 0, -1), (0, 0, 1)
    bpy.ops.object.mode_set(mode="OBJECT")
    ob.vertex_groups.new(name="bone").add(list(range(len(ob.data.vertices))), 1.0, "REPLACE")
    ob.modifiers.new("rig", "ARMATURE").object = rig
    return rig.pose.bones["bone"]


def render_png(path):
    scene.render.filepath = str(path)
    bpy.ops.render.render(write_still=True)
    return str(path)


def darkness_of(path):
    from PIL import Image

    img = np.asarray(Image.open(path).convert("RGB"), dtype=np.float64) / 255.0
    return 1.0 - img.mean(axis=2)
