"""The scene's colour management as a measured curve (one per view setting), for tone and for output.

Blender turns the scene-linear render result into display values through the scene's view transform,
look, exposure, gamma, curves and display device.  ``curve_for(scene)`` measures that on a ramp of neutral
greys with Blender's own colour management (``Image.save_render`` of a float ramp into a 16-bit PNG,
read back), cached per view setting.  The renderer uses it both ways:

- forward (scene-linear -> display): tone is 1 - the display luma EEVEE would show (scene_tone.py);
- inverse (display -> scene-linear): what the engine writes into the render result, so that after
  Blender's transform the saved image holds the paper and ink colours exactly (white paper 255 under
  Standard, AgX, Filmic, with looks and exposure).

Where the transform cannot be inverted (False Color and the like) ``curve.invertible`` is False and
``curve.reason`` says why: the render goes ahead with the nearest inverse, and the panel and log say so.
The maths on the measured values is ``core.display_curve``.
"""

from __future__ import annotations

import os
import tempfile
from typing import Any

import bpy
import numpy as np
import numpy.typing as npt
from PIL import Image

from ..core import display_curve
from ..core.display_curve import DisplayCurve

_CACHE: dict[tuple, DisplayCurve] = {}
_NOTES: dict[tuple, str] = {}


def _curve_points(cm: Any) -> tuple:
    """The points and levels of a curve mapping, as a hashable key."""
    if cm is None:
        return ()
    try:
        curves = (
            (i, tuple((round(p.location[0], 6), round(p.location[1], 6)) for p in c.points))
            for i, c in enumerate(cm.curves)
        )
        return (*curves, tuple(cm.black_level), tuple(cm.white_level))
    except (AttributeError, TypeError):
        return ("unknown",)


def view_key(scene: Any) -> tuple:
    """Everything of a scene's colour management that changes its display transform."""
    v = scene.view_settings
    curves = _curve_points(v.curve_mapping) if v.use_curve_mapping else ()
    return (
        scene.display_settings.display_device,
        v.view_transform,
        v.look,
        round(float(v.exposure), 6),
        round(float(v.gamma), 6),
        curves,
        scene.sequencer_colorspace_settings.name if hasattr(scene, "sequencer_colorspace_settings") else "",
    )


def _measure(scene: Any) -> DisplayCurve:
    """Save a float ramp through the scene's colour management and read the display values back."""
    x = display_curve.sample_points()
    return DisplayCurve(x, _display_luma(scene, np.repeat(x[:, None], 3, axis=1)))


def _display_luma(scene: Any, rgb: np.ndarray) -> np.ndarray:
    """The display luma (Rec. 709 weights of the display values) the scene's colour management shows for
    each (n, 3) scene-linear colour: saved as a one-channel 16-bit PNG, whose grey Blender computes so.
    """
    n = len(rgb)
    img = bpy.data.images.new(".tam_colour_probe", n, 1, float_buffer=True, alpha=False)
    render = scene.render
    ims = render.image_settings
    # Restored in this order: a format is only valid for its media type, a depth and mode for the format.
    names = ("media_type", "file_format", "color_mode", "color_depth", "compression", "color_management")
    saved = {k: getattr(ims, k) for k in names if hasattr(ims, k)}
    dither = render.dither_intensity
    fd, path = tempfile.mkstemp(prefix="tam-colour-", suffix=".png")
    os.close(fd)
    try:
        px = np.ones((n, 4), np.float32)
        px[:, :3] = rgb
        img.pixels.foreach_set(px.ravel())
        if saved.get("media_type", "IMAGE") != "IMAGE":
            ims.media_type = "IMAGE"
        if "color_management" in saved:
            ims.color_management = "FOLLOW_SCENE"
        ims.file_format = "PNG"
        ims.color_mode = "BW"  # one channel (the display luma), which Pillow reads at 16 bits
        ims.color_depth = "16"
        ims.compression = 0
        render.dither_intensity = 0.0
        img.save_render(path, scene=scene)
        with Image.open(path) as im:
            y = np.asarray(im, dtype=np.float64).reshape(-1)[:n] / 65535.0
    finally:
        render.dither_intensity = dither
        for k, v in saved.items():
            if getattr(ims, k) != v:
                try:
                    setattr(ims, k, v)
                except (TypeError, ValueError, AttributeError):  # not valid for the restored format
                    pass
        bpy.data.images.remove(img)
        try:
            os.remove(path)
        except OSError:
            pass
    return y


# The colour lookup: display luma of saturated colours less what the grey curve gives channel by channel
# (AgX mixes the channels: a bright saturated red shows far lighter than its channels' curve says).
_LUTS: dict[tuple, np.ndarray | None] = {}


def luma_correction(scene: Any) -> np.ndarray | None:
    """(N, N, N) float32, indexed [b, g, r] at display_curve.lut_points(): the scene's display luma of
    each colour less the luma of the grey curve applied per channel; None where that is under 0.002
    everywhere (Standard, Filmic and other per-channel transforms) or cannot be measured.  Cached per view
    setting.
    """
    key = view_key(scene)
    if key in _LUTS:
        return _LUTS[key]
    curve = curve_for(scene)
    p = display_curve.lut_points()
    n = display_curve.LUT_N
    b, g, r = np.meshgrid(p, p, p, indexing="ij")
    rgb = np.stack([r.ravel(), g.ravel(), b.ravel()], axis=1)
    try:
        measured = _display_luma(scene, rgb)
    except Exception:  # as curve_for: no writable temp dir, data not writable in this context
        _LUTS[key] = None
        return None
    shown = curve.forward(rgb)
    # Blender's grey of a saved image is the luma before the display clips a channel: where one clips
    # (Standard past 1) the measure says nothing of what is shown, and the curve per channel stands.
    corr = np.where(shown.max(axis=1) < 0.995, measured - shown @ np.array([0.2126, 0.7152, 0.0722]), 0.0)
    corr = corr.reshape(n, n, n).astype(np.float32)
    _LUTS[key] = corr if float(np.abs(corr).max()) >= 0.002 else None
    return _LUTS[key]


def luma_correction_for_drawing(scene: Any) -> np.ndarray | None:
    """``luma_correction`` for a viewport draw, where Blender forbids writing data: the cached one, else
    None now and a measurement from a timer, after which the 3D views redraw (as curve_for_drawing).
    """
    key = view_key(scene)
    if key in _LUTS:
        return _LUTS[key]
    _measure_later(scene, ("lut", key), luma_correction)
    return None


def curve_for(scene: Any) -> DisplayCurve:
    """The scene's measured display curve (cached per view setting); sRGB when measuring fails."""
    key = view_key(scene)
    curve = _CACHE.get(key)
    if curve is None:
        try:
            curve = _measure(scene)
        except Exception as e:  # no writable temp dir, data not writable in this context, ...
            curve = display_curve.standard_curve()
            _NOTES[key] = f"could not measure the view transform ({e}); assuming Standard"
        else:
            if not curve.invertible:
                _NOTES[key] = (
                    f"view transform '{scene.view_settings.view_transform}' cannot be inverted "
                    f"({curve.reason}): paper and ink are approximate"
                )
        _CACHE[key] = curve
    return curve


def cached_curve(scene: Any) -> DisplayCurve | None:
    """The curve if it was measured already (for UI drawing, which may not write data)."""
    return _CACHE.get(view_key(scene))


def note_for(scene: Any) -> str:
    """What is wrong with the scene's transform for hatching ('' when nothing), once it was measured."""
    return _NOTES.get(view_key(scene), "")


NON_INVERTIBLE_VIEWS = ("False Color",)


def ui_note(scene: Any) -> str:
    """The render panel's warning: the measured verdict, or a known non-invertible view before that."""
    note = note_for(scene)
    view = scene.view_settings.view_transform
    if not note and cached_curve(scene) is None and view in NON_INVERTIBLE_VIEWS:
        note = f"'{view}' cannot be inverted: paper and ink are approximate"
    return note


def display_to_scene_linear(rgba: npt.ArrayLike, curve: DisplayCurve, halfs: bool = False) -> np.ndarray:
    """Display RGB -> the scene-linear values that Blender's transform shows as them (alpha kept).

    ``halfs``: the values are exactly float16 (read from a half-float framebuffer): use a lookup table.
    """
    if halfs:
        # The whole array through the table at once (contiguous), then alpha back: 2 ms less a frame.
        src = np.asarray(rgba, dtype=np.float32)
        out = curve.half_table()[src.astype(np.float16).view(np.uint16)]
        out[..., 3:] = src[..., 3:]
        return out
    out = np.array(rgba, dtype=np.float32, copy=True)
    out[..., :3] = curve.inverse(np.clip(out[..., :3], 0.0, 1.0)).astype(np.float32)
    return out


_PENDING: set[tuple] = set()


def _measure_later(scene: Any, pending: tuple, measure_fn: Any) -> None:
    """``measure_fn(scene)`` from a timer (once per ``pending`` key), then redraw the 3D views."""
    if pending in _PENDING:
        return
    _PENDING.add(pending)
    name = scene.name_full

    def measure() -> None:
        _PENDING.discard(pending)
        target = bpy.data.scenes.get(name)
        if target is None:
            return None
        measure_fn(target)
        for window in getattr(bpy.context.window_manager, "windows", ()):
            for area in window.screen.areas:
                if area.type == "VIEW_3D":
                    area.tag_redraw()
        return None

    try:
        bpy.app.timers.register(measure, first_interval=0.0)
    except Exception:  # no timers (e.g. while exiting): stay as drawn
        _PENDING.discard(pending)


def curve_for_drawing(scene: Any) -> DisplayCurve:
    """The curve for a viewport draw or depsgraph update, where Blender forbids writing data: the cached
    one, else 'Standard' now and a measurement from a timer, after which the 3D views redraw.
    """
    curve = cached_curve(scene)
    if curve is not None:
        return curve
    _measure_later(scene, view_key(scene), curve_for)
    return display_curve.standard_curve()
