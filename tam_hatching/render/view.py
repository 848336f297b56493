"""The camera's view and the output size, and the stroke size factor that follows the output height."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from mathutils import Matrix, Vector


@dataclass
class View:
    view: Matrix
    proj: Matrix
    position: tuple[float, float, float]
    direction: tuple[float, float, float]
    perspective: bool

    @property
    def view_proj(self) -> Matrix:
        return self.proj @ self.view


def camera_view(depsgraph: Any, camera: Any, width: int, height: int) -> View:
    """Projection through ``calc_matrix_camera`` (sensor fit, shift, ortho scale, pixel aspect)."""
    r = depsgraph.scene.render
    cam = camera.evaluated_get(depsgraph)
    proj = cam.calc_matrix_camera(
        depsgraph, x=width, y=height, scale_x=r.pixel_aspect_x, scale_y=r.pixel_aspect_y
    )
    mw = cam.matrix_world
    view = mw.inverted()
    d = (mw.to_3x3() @ Vector((0.0, 0.0, -1.0))).normalized()
    persp = not (cam.type == "CAMERA" and cam.data.type == "ORTHO")
    return View(view, proj, tuple(mw.translation), tuple(d), persp)


def camera_screen(depsgraph: Any) -> tuple[View, int, int] | None:
    """(view, width, height) of the scene camera at the output size (supersampled); None: no camera."""
    scene = depsgraph.scene
    if scene.camera is None:
        return None
    ss = int(depsgraph.scene_eval.tam_hatching.supersample)
    width, height = output_size(scene)
    return camera_view(depsgraph, scene.camera, width * ss, height * ss), width * ss, height * ss


STROKE_SIZE_HEIGHT = 480  # pixels: the image height Relative stroke size keeps strokes as drawn at


def stroke_size_factor(settings: Any, height: float) -> float:
    """How many times their own width (strokes: a level's texels; lines: the line width) strokes and lines
    are drawn in an image ``height`` pixels tall: with Relative stroke size height / 480, as Freestyle
    scales its Relative line thickness, so that a larger image is the same drawing, sharper; never less
    than 1 (a stroke narrower than a pixel is grey, not a line).  Absolute and World: 1.
    """
    if getattr(settings, "stroke_size", "RELATIVE") != "RELATIVE":
        return 1.0
    return max(height / STROKE_SIZE_HEIGHT, 1.0)


def output_size(scene: Any) -> tuple[int, int]:
    r = scene.render
    return max(int(r.resolution_x * r.resolution_percentage / 100), 1), max(
        int(r.resolution_y * r.resolution_percentage / 100), 1
    )
