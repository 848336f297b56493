"""Lights and shadow planning: each shadow-casting light's views over the scene's bounds, their tiles in
one atlas, the frame's lights (FrameLights) and the size a sun's map needs for the camera.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from mathutils import Matrix

from . import scene_tone, shaders
from .display import cached_standard_curve
from .items import DrawItem, world_bounds
from .view import View


def _look_at(eye: np.ndarray, target: np.ndarray) -> Matrix:
    f = target - eye
    f = f / max(np.linalg.norm(f), 1e-12)
    up = np.array([0.0, 0.0, 1.0]) if abs(f[2]) < 0.99 else np.array([0.0, 1.0, 0.0])
    s = np.cross(f, up)
    s /= np.linalg.norm(s)
    u = np.cross(s, f)
    m = np.identity(4)
    m[0, :3], m[1, :3], m[2, :3] = s, u, -f
    m[:3, 3] = -m[:3, :3] @ eye
    return Matrix(m.tolist())


def _ortho(half: float, near: float, far: float) -> Matrix:
    m = np.identity(4)
    m[0, 0] = m[1, 1] = 1.0 / half
    m[2, 2] = -2.0 / (far - near)
    m[2, 3] = -(far + near) / (far - near)
    return Matrix(m.tolist())


def _perspective(fov: float, near: float, far: float) -> Matrix:
    f = 1.0 / math.tan(fov / 2.0)
    m = np.zeros((4, 4))
    m[0, 0] = m[1, 1] = f
    m[2, 2] = (far + near) / (near - far)
    m[2, 3] = 2.0 * far * near / (near - far)
    m[3, 2] = -1.0
    return Matrix(m.tolist())


CUBE_AXES = ((1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0), (0, 0, 1), (0, 0, -1))  # lib_tone.glsl's order
SINGLE_VIEW_CONE = math.radians(150.0)  # wider spot cones get a cube map, like point lights


@dataclass
class ShadowView:
    view: Matrix  # world -> the light's view (rigid)
    proj: Matrix  # an _ortho or _perspective matrix
    size: int  # tile size in texels

    @property
    def view_proj(self) -> Matrix:
        return self.proj @ self.view

    @property
    def proj_params(self) -> tuple[float, float, float, float]:
        """depth_vert's shadow_proj: xy scale, depth row, 1 / far for a perspective view (0: ortho)."""
        p = self.proj
        perspective = abs(p[3][2]) > 0.5
        far = p[2][3] / (p[2][2] + 1.0) if perspective else 0.0  # from (far + near) / (near - far) etc.
        return (p[0][0], p[2][2], p[2][3], 1.0 / far if perspective else 0.0)


@dataclass
class LightShadow:
    """A light's shadow views (one, or six cube faces) and what the shader needs to compare depths."""

    views: list[ShadowView]
    texel: float  # world units (per unit of distance for perspective views)
    inv_range: float  # 1 / depth range of the stored linear depth


def _radial_views(
    eye: np.ndarray, dirs: Iterable[Any], fov: float, far: float, size: int
) -> list[ShadowView]:
    proj = _perspective(fov, max(far * 1e-3, 1e-4), far)
    return [ShadowView(_look_at(eye, eye + np.asarray(d, float)), proj, size) for d in dirs]


def shadow_views(
    light: scene_tone.SceneLight, bounds: tuple[np.ndarray, np.ndarray], size: int
) -> LightShadow | None:
    """Shadow views of a light over the scene's bounds: orthographic for a sun, perspective for a spot,
    a cube of six (each ``size // 2``) for point and area lights and spots wider than 150 degrees.
    """
    lo, hi = bounds
    center = (lo + hi) / 2.0
    radius = max(float(np.linalg.norm(hi - lo)) / 2.0, 1e-4)
    if light.type == "SUN":
        d = np.asarray(light.direction)
        eye = center - d * radius * 2.0
        near, far = radius * 0.5, radius * 3.5
        view = ShadowView(_look_at(eye, center), _ortho(radius, near, far), size)
        return LightShadow([view], 2.0 * radius / size, 1.0 / (far - near))
    eye = np.asarray(light.position, dtype=np.float64)
    corners = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])])
    far = float(np.linalg.norm(corners - eye, axis=1).max()) * 1.01 + 1e-3
    half_cone = math.acos(max(min(light.spot_cos, 1.0), -1.0))
    if light.type == "SPOT" and 2.0 * half_cone <= SINGLE_VIEW_CONE:
        fov = 2.0 * half_cone + 6.0 * 2.0 / size  # a few texels of margin for PCF
        views = _radial_views(eye, [light.direction], fov, far, size)
        return LightShadow(views, 2.0 * math.tan(fov / 2.0) / size, 1.0 / far)
    face = max(size // 2, 8)
    # Slightly wider than 90 degrees: the normal offset and PCF stay inside the face's tile.
    fov = 2.0 * math.atan(1.0 + 6.0 / face)
    views = _radial_views(eye, CUBE_AXES, fov, far, face)
    return LightShadow(views, 2.0 * math.tan(fov / 2.0) / face, 1.0 / far)


def _to_tile(rect: tuple[float, float, float, float]) -> Matrix:
    """Clip space -> atlas coordinates: xy into the tile ``rect`` (uv), z to [0, 1]."""
    x0, y0, x1, y1 = rect
    m = np.identity(4)
    m[0, 0], m[0, 3] = 0.5 * (x1 - x0), 0.5 * (x1 + x0)
    m[1, 1], m[1, 3] = 0.5 * (y1 - y0), 0.5 * (y1 + y0)
    m[2, 2] = m[2, 3] = 0.5
    return Matrix(m.tolist())


@dataclass
class ShadowAtlas:
    """Every shadow view of the frame as tiles of one texture: columns per light, cube faces 3 x 2."""

    views: list[ShadowView]
    pixel_rects: list[tuple[int, int, int, int]]  # x, y, w, h
    width: int
    height: int
    data: shaders.ShadowData
    # Per view, the light's shadow linking (scene_tone.LightLinks; None: every caster).
    blockers: list[Any] = field(default_factory=list)


def plan_atlas(shadows: dict[int, LightShadow], n_lights: int, size: int) -> ShadowAtlas:
    """Lay out the views (light index -> LightShadow, in light order) in an atlas at most 3 x size wide;
    larger sets of maps are all scaled down by powers of two.
    """

    def block(ls: LightShadow) -> tuple[int, int]:
        t = ls.views[0].size
        return (3 * t, 2 * t) if len(ls.views) == 6 else (t, t)

    total = sum(block(ls)[0] for ls in shadows.values())
    scale = 1
    while total // scale > 3 * size and scale < 64:
        scale *= 2
    views: list[ShadowView] = []
    rects: list[tuple[int, int, int, int]] = []
    x = 0
    rows = np.tile(np.array([-1.0, 0.0, 0.0, 1.0], np.float32), (n_lights, 1))
    for i, ls in shadows.items():
        rows[i] = (len(views), len(ls.views), ls.texel * scale, ls.inv_range)
        for k, v in enumerate(ls.views):
            t = max(v.size // scale, 4)
            col, row = (k % 3, k // 3) if len(ls.views) == 6 else (0, 0)
            views.append(v)
            rects.append((x + col * t, row * t, t, t))
        x += block(ls)[0] // scale
    width = max(x, 1)
    height = max((r[1] + r[3] for r in rects), default=1)
    uv_rects = np.array([(px, py, px + w, py + h) for px, py, w, h in rects], float)
    uv_rects /= (width, height, width, height)
    mats = [np.asarray(_to_tile(tuple(r)) @ v.view_proj) for v, r in zip(views, uv_rects, strict=True)]
    data = shaders.ShadowData(rows, np.array(mats), uv_rects, (1.0 / width, 1.0 / height))
    return ShadowAtlas(views, rects, width, height, data)


@dataclass
class FrameLights:
    """The scene's lights for a frame and their shadow atlas (drawn by ``prepare_lights``)."""

    lights: list[scene_tone.SceneLight]
    atlas: ShadowAtlas | None = None
    shadow: Any = None  # (R32F linear depth texture, depth buffer)
    mode: str = "SIMPLE"  # tone model: SCENE or SIMPLE
    world: Any = None  # scene_shading.WorldLight (scene model)
    curve: Any = None  # the scene's display curve (core.display_curve.DisplayCurve)
    luma_lut: Any = None  # (N, N, N) colour correction of the display luma (color_management), or None
    notes: list[str] = field(default_factory=list)  # what was approximated, for the log

    @property
    def shadow_texture(self) -> Any:
        return self.shadow[0] if self.shadow is not None else None

    @property
    def shown_curve(self) -> Any:
        """The display curve the frame is shown through: the scene's, else the 'Standard' view's."""
        return self.curve if self.curve is not None else cached_standard_curve()

    def free(self) -> None:
        self.shadow = None  # GPU textures are freed with their last reference


def lights_inside(lights: list[scene_tone.SceneLight], items: list[DrawItem]) -> list[str]:
    """Notes on point-like lights inside a mesh's bounding box: they light only the faces that face them
    (EEVEE would also shadow them by the rest of the mesh).
    """
    points = [li for li in lights if li.type != "SUN"]
    if not points:
        return []
    boxes = [b for b in (world_bounds([it]) for it in items) if b is not None]
    notes = []
    for li in points:
        p = np.asarray(li.position)
        if any(np.all(p > lo) and np.all(p < hi) for lo, hi in boxes):
            notes.append(f"light '{li.name}' is inside a mesh's bounds: it lights the faces that face it")
    return notes


def sun_shadow_size(size: int, bounds: tuple[np.ndarray, np.ndarray], screen: tuple[View, int, int]) -> int:
    """The tile size of a sun's shadow map for a frame: the scene's Shadow Map Size, or less where a
    texel would still be no larger than a pixel on the nearest receiver: the next power of two above
    that.  ``screen``: the camera's view and the frame's size in pixels.

    A sun's map covers the scene's bounding sphere whatever the camera sees, so a distant camera gets
    texels a fraction of a pixel: on the demo (640x480) a 2048 map has 2.4 to 3.5 texels per pixel on the
    nearest surface; the 1024 one it gets changes 0.03-0.14 % of the pixels (six-tone, lit per vertex,
    0.2-0.4 %), on the edges of cast shadows (3 x 3 PCF of larger texels).
    """
    view, width, height = screen
    lo, hi = bounds
    corners = np.array(
        [[x, y, z, 1.0] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])]
    )
    proj = np.asarray(view.proj)
    scale = max(abs(proj[0, 0]) * width, abs(proj[1, 1]) * height) / 2.0  # pixels per unit at depth 1
    if view.perspective:
        depth = float(-(corners @ np.asarray(view.view).T)[:, 2].max())  # nearest point of the bounds
        if depth <= 1e-6 * max(float(np.linalg.norm(hi - lo)), 1e-6):
            return size  # the camera is among the receivers
        pixel = depth / scale
    else:
        pixel = 1.0 / scale
    texels = max(float(np.linalg.norm(hi - lo)), 1e-4) / pixel  # shadow_views: the map spans the diameter
    return int(min(size, max(2 ** math.ceil(math.log2(max(texels, 1.0))), 64)))
