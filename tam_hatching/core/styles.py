"""Stroke styles: presets of parameters, and the random candidate strokes each one proposes."""

from __future__ import annotations

from dataclasses import asdict, dataclass, fields, replace
from typing import Any

import numpy as np

SHAPES = ("line", "dot", "arc")
SHADOW_FROM = 0.8  # darkness from which strokes widen toward shadow_width


@dataclass(frozen=True)
class StyleParams:
    shape: str = "line"
    length: tuple[float, float] = (0.35, 0.8)  # tile units (arc length for arcs)
    width: float = 1.2  # texels, where the pressure is 1
    width_jitter: float = 0.08  # relative standard deviation
    taper: float = 0.25  # end width as a fraction of the full width
    taper_length: float = 0.12  # fraction of the stroke over which each end thins
    pressure: tuple[float, ...] = (1.0, 1.0, 0.85)  # width factor along the stroke, start to end
    # Width factor of the darkest tone's strokes: a pen pressed harder in the deep shadows, widening from
    # SHADOW_FROM to this at black. Thin strokes there mostly land on ink (the paper left is the grey
    # edges of earlier strokes) and black takes ever more of them.
    shadow_width: float = 2.5
    angle: float = 45.0  # degrees from the u axis
    angle_jitter: float = 2.5  # degrees, standard deviation; arcs take uniform orientations
    curvature: float = 0.015  # sideways bend at the middle, as a fraction of the length (random sign)
    wobble: float = 0.003  # sideways tremor, as a fraction of the length
    sweep: tuple[float, float] = (60.0, 140.0)  # arcs: degrees of circle covered
    opacity: tuple[float, float] = (1.0, 1.0)
    cross_angle: float | None = None  # second direction, degrees from `angle`
    cross_from: float = 0.5  # darkness from which the second direction is used
    compositing: str = "ink"
    grain: float = 0.0  # chalk: fraction of coverage broken up by the paper's grain
    image: str = ""  # a grey PNG of one mark, stretched along each stroke (empty: solid strokes)

    def __post_init__(self) -> None:
        if self.shape not in SHAPES:
            raise ValueError(f"unknown stroke shape {self.shape!r} (choose from {', '.join(SHAPES)})")
        lo, hi = self.length
        if not (np.isfinite(lo) and np.isfinite(hi)) or lo < 0 or hi < lo or hi > 4:
            raise ValueError(f"length range must satisfy 0 <= min <= max <= 4 tile units, got {self.length}")
        if not np.isfinite(self.width) or self.width <= 0:
            raise ValueError(f"width must be a positive number of texels, got {self.width}")
        if not np.isfinite(self.shadow_width) or not 0.25 <= self.shadow_width <= 8:
            raise ValueError(f"shadow width must be a factor between 0.25 and 8, got {self.shadow_width}")
        if not np.isfinite(self.angle_jitter) or self.angle_jitter < 0:
            raise ValueError(f"angle jitter must be >= 0, got {self.angle_jitter}")
        if not 0 <= self.taper <= 1:
            raise ValueError(f"taper must lie in [0, 1], got {self.taper}")
        if not 0 <= self.taper_length <= 0.5:
            raise ValueError(f"taper length must lie in [0, 0.5] of the stroke, got {self.taper_length}")
        pr = np.asarray(self.pressure, np.float64)
        if (
            pr.ndim != 1
            or not 1 <= len(pr) <= 16
            or not np.all(np.isfinite(pr))
            or pr.min() < 0
            or pr.max() > 4
        ):
            raise ValueError(
                f"pressure must be 1 to 16 values in [0, 4] along the stroke, got {self.pressure}"
            )
        for name in ("curvature", "wobble"):
            v = getattr(self, name)
            if not np.isfinite(v) or not 0 <= v <= 0.5:
                raise ValueError(f"{name} must lie in [0, 0.5] of the stroke length, got {v}")
        if not 0 <= self.opacity[0] <= self.opacity[1] <= 1:
            raise ValueError(f"opacity range must lie in [0, 1], got {self.opacity}")
        if not 0 <= self.grain < 1:
            raise ValueError(f"grain must lie in [0, 1), got {self.grain}")
        if self.compositing not in ("ink", "chalk"):
            raise ValueError(f"unknown compositing {self.compositing!r} (ink or chalk)")
        if self.image and self.shape == "dot":
            raise ValueError("a stroke image is stretched along a path: it needs the line or arc shape")

    def to_json(self) -> dict[str, Any]:
        """Plain JSON types (tuples as lists), so a TAM's parameters survive its file unchanged."""
        return {k: list(v) if isinstance(v, tuple) else v for k, v in asdict(self).items()}

    @staticmethod
    def from_json(data: dict[str, Any]) -> StyleParams:
        known = {f.name for f in fields(StyleParams)}
        kw: dict[str, Any] = {
            k: tuple(v) if isinstance(v, list) else v for k, v in data.items() if k in known
        }
        kw.setdefault("shadow_width", 1.0)  # parameters saved before strokes widened in the shadows
        return StyleParams(**kw)


PRESETS: dict[str, StyleParams] = {
    # Pen hatching as in the paper's figures: long, near-parallel strokes, solid ink with tapered ends.
    "hatch": StyleParams(),
    # The same pen, a second direction from a third of the way to black.
    "crosshatch": StyleParams(cross_angle=90.0, cross_from=0.35),
    "stipple": StyleParams(
        shape="dot",
        length=(0.0, 0.0),
        width=2.6,
        width_jitter=0.2,
        taper=1.0,
        pressure=(1.0,),
        curvature=0.0,
        wobble=0.0,
    ),
    # The paper's bunny: short arcs in every direction, so no front of strokes advances.
    "arcs": StyleParams(
        shape="arc",
        length=(0.05, 0.11),
        width=2.0,
        taper=0.4,
        taper_length=0.3,
        pressure=(1.0,),
        curvature=0.0,
        wobble=0.01,
    ),
    # Chalk and charcoal, as the paper's hand: one direction in the highlights, cross-hatching only in
    # the shading, broad grainy strokes whose overlaps do not darken.
    "chalk": StyleParams(
        length=(0.18, 0.38),
        width=2.6,
        width_jitter=0.15,
        taper=0.45,
        taper_length=0.3,
        pressure=(0.8, 1.0, 0.9),
        angle=60.0,
        angle_jitter=8.0,
        curvature=0.03,
        wobble=0.004,
        opacity=(0.75, 1.0),
        cross_angle=75.0,
        cross_from=0.5,
        compositing="chalk",
        grain=0.45,
    ),
}
STYLES = tuple(PRESETS)


def parse_pressure(text: str) -> tuple[float, ...]:
    """A pressure curve from text: comma-separated width factors, start to end."""
    try:
        values = tuple(float(v) for v in text.replace(";", ",").split(",") if v.strip())
    except ValueError:
        raise ValueError(f"pressure must be comma-separated numbers, got {text!r}") from None
    if not values:
        raise ValueError("pressure needs at least one number")
    return values


def format_pressure(values: tuple[float, ...]) -> str:
    return ", ".join(f"{v:g}" for v in values)


def style_params(style: str, **overrides: Any) -> StyleParams:
    if style not in PRESETS:
        raise ValueError(f"unknown style {style!r} (choose from {', '.join(STYLES)})")
    overrides = {k: v for k, v in overrides.items() if v is not None}
    unknown = set(overrides) - {f.name for f in fields(StyleParams)}
    if unknown:
        raise ValueError(f"unknown style parameter(s): {', '.join(sorted(unknown))}")
    return replace(PRESETS[style], **overrides)


@dataclass(frozen=True)
class Candidates:
    """N candidate strokes of M points each, as arrays (tile units; widths in texels)."""

    points: np.ndarray  # (N, M, 2)
    widths: np.ndarray  # (N, M)
    opacity: np.ndarray  # (N, M)


_LINE_POINTS = 9  # polyline points of a line or arc: enough for its bend and tremor


def width_profile(p: StyleParams, m: int) -> np.ndarray:
    """(m,) width factor along a stroke: the pressure curve times the tapered ends."""
    s = np.linspace(0.0, 1.0, m)
    pressure = (
        np.interp(s, np.linspace(0.0, 1.0, len(p.pressure)), p.pressure)
        if len(p.pressure) > 1
        else (np.full(m, p.pressure[0]))
    )
    if p.taper_length > 0:
        e = np.clip(np.minimum(s, 1.0 - s) / p.taper_length, 0.0, 1.0)
        end = p.taper + (1.0 - p.taper) * e * (2.0 - e)  # eases into the full width
    else:
        end = np.ones(m)
    return pressure * end


def propose(
    p: StyleParams,
    rng: np.random.Generator,
    n: int,
    tone: float,
    centre: np.ndarray | None = None,
    length_scale: float = 1.0,
    groups: int = 1,
) -> Candidates:
    """Draw n random candidate strokes for a column of the given darkness (around `centre`, (n, 2) tile
    points, when given; uniformly random otherwise), lengths scaled by `length_scale`; in `groups` runs
    of n / groups that each pick their direction (see below).
    """
    if groups < 1 or n % groups:
        raise ValueError(f"{n} candidates do not split into {groups} groups")
    centre = rng.random((n, 2)) if centre is None else centre
    length = rng.uniform(p.length[0], p.length[1], n) * length_scale
    pen = shadow_factor(p, tone) * p.width
    width = pen * np.clip(1.0 + p.width_jitter * rng.standard_normal(n), 0.3, 3.0)
    opacity = rng.uniform(p.opacity[0], p.opacity[1], n)
    if p.compositing == "chalk":
        opacity += (1.0 - opacity) * tone  # heavier pressure in the shadows, as with real chalk
    if p.shape == "dot":
        return Candidates(centre[:, None, :], width[:, None], opacity[:, None])

    m = _LINE_POINTS
    s = np.linspace(-1.0, 1.0, m)[None, :]
    if p.shape == "arc":
        theta = np.radians(rng.uniform(0.0, 360.0, n))
        sweep = np.radians(rng.uniform(p.sweep[0], p.sweep[1], n))
        radius = length / sweep
        phi = theta[:, None] + 0.5 * sweep[:, None] * s
        pts = centre[:, None, :] + radius[:, None, None] * np.stack([np.cos(phi), np.sin(phi)], axis=-1)
        tangent = np.stack([-np.sin(phi), np.cos(phi)], axis=-1)
        normal = np.stack([-tangent[..., 1], tangent[..., 0]], axis=-1)
    else:
        # One direction for each group: a cross stroke scored against parallel ones would always lose
        # (it crosses more ink), and the second direction would never appear.
        angle = np.full(groups, p.angle)
        if p.cross_angle is not None and tone >= p.cross_from:
            angle += p.cross_angle * (rng.random(groups) < 0.5)
        theta = np.radians(np.repeat(angle, n // groups) + p.angle_jitter * rng.standard_normal(n))
        d = np.stack([np.cos(theta), np.sin(theta)], axis=-1)
        normal = np.broadcast_to(np.stack([-d[:, 1], d[:, 0]], axis=-1)[:, None, :], (n, m, 2))
        bend = (p.curvature * length * rng.uniform(-1.0, 1.0, n))[:, None] * (1.0 - s * s)
        pts = centre[:, None, :] + d[:, None, :] * (0.5 * length)[:, None, None] * s[..., None]
        pts = pts + normal * bend[..., None]
    if p.wobble > 0:
        # A hand's tremor: two slow waves of random phase, zero at the ends so the taper stays put.
        cycles = rng.uniform(1.0, 2.5, (n, 2))
        phase = rng.uniform(0.0, 2 * np.pi, (n, 2))
        u = (s + 1.0)[..., None] * 0.5
        wave = np.sin(2 * np.pi * cycles[:, None, :] * u + phase[:, None, :]).sum(axis=-1) / 2
        wave *= np.sin(np.pi * u[..., 0])
        pts = pts + normal * (p.wobble * length[:, None] * wave)[..., None]
    profile = width_profile(p, m)
    return Candidates(pts, width[:, None] * profile[None, :], np.repeat(opacity[:, None], m, axis=1))


def shadow_factor(p: StyleParams, tone: float) -> float:
    """Width factor of strokes made for a tone (see StyleParams.shadow_width)."""
    ramp = min(max((tone - SHADOW_FROM) / (1.0 - SHADOW_FROM), 0.0), 1.0)
    return 1.0 + (p.shadow_width - 1.0) * ramp


def stroke_grain(p: StyleParams, tone: float) -> float:
    """Grain of strokes made for a tone: pressure fills the paper's tooth as the tone darkens."""
    return p.grain * (1.0 - tone)
