"""The stroke guide of lapped patches: what steers the direction field (core/direction_field.py) where the
surface is flat or bent both ways, read from an object's TAM settings (``stroke_guide``, ``guide_strength``,
``guide_attribute``): rings about or lines along an object axis, a painted attribute, or the form alone.
"""

from __future__ import annotations

from typing import Any, NamedTuple

import numpy as np

from ..core.direction_field import AXES, axis_guide
from ..core.mesh_geometry import MeshGeometry


class StrokeGuide(NamedTuple):
    """What steers the direction field where the curvature does not (flat and sphere-like parts): an
    object setting's ``stroke_guide`` item, its strength, and the painted attribute's name (ATTRIBUTE).
    """

    kind: str = "AROUND_Z"
    strength: float = 2.0
    attribute: str = ""


DEFAULT_GUIDE = StrokeGuide()


def of_settings(settings: Any) -> StrokeGuide:
    """The guide of an object's TAM settings (``obj.tam_hatching``)."""
    return StrokeGuide(
        str(settings.stroke_guide), float(settings.guide_strength), str(settings.guide_attribute)
    )


def painted_attribute(mesh: Any, name: str) -> np.ndarray:
    """A guide painted on ``mesh`` as the attribute ``name``, per vertex (V, 3) in object space: a vector
    attribute as it is, a colour one as 2 x its displayed value - 1 (mid grey: none; a new colour attribute
    is black, a strong diagonal, until filled grey), per face corner averaged over each vertex's corners
    (opposite vectors cancel). A Mirror copies it unreflected: on the mirrored half a painted direction
    is not the mirror image of the original's (axis guides are). ValueError where there is no such
    attribute of a usable kind.
    """
    attr = mesh.attributes.get(name) if name else None
    if attr is None:
        raise ValueError(f"mesh '{mesh.name}' has no attribute '{name}' for the guide")
    if attr.data_type == "FLOAT_VECTOR":
        values = np.empty(len(attr.data) * 3, np.float64)
        attr.data.foreach_get("vector", values)
        values = values.reshape(-1, 3)
    elif attr.data_type in ("FLOAT_COLOR", "BYTE_COLOR"):
        rgba = np.empty(len(attr.data) * 4, np.float64)
        attr.data.foreach_get("color_srgb", rgba)
        values = 2.0 * rgba.reshape(-1, 4)[:, :3] - 1.0
    else:
        raise ValueError(f"attribute '{name}' is {attr.data_type}: a guide is a vector or colour attribute")
    if attr.domain == "CORNER":
        corner_vert = np.empty(len(mesh.loops), np.int64)
        mesh.loops.foreach_get("vertex_index", corner_vert)
        n_v = len(mesh.vertices)
        sums = np.stack([np.bincount(corner_vert, values[:, k], n_v) for k in range(3)], axis=1)
        values = sums / np.maximum(np.bincount(corner_vert, minlength=n_v), 1)[:, None]
    elif attr.domain != "POINT":
        raise ValueError(
            f"attribute '{name}' is on the {attr.domain} domain: a guide is per vertex or corner"
        )
    if not np.isfinite(values).all():
        raise ValueError(f"attribute '{name}' holds NaN or infinite values")
    return values


def painted(mesh: Any, guide: StrokeGuide) -> np.ndarray | None:
    """The painted guide's vectors where ``guide`` reads one (``painted_attribute``), else None."""
    return painted_attribute(mesh, guide.attribute) if guide.kind == "ATTRIBUTE" else None


def vectors_on(
    geo: MeshGeometry, guide: StrokeGuide, painted: np.ndarray | None, original: np.ndarray
) -> np.ndarray | None:
    """The core's per-vertex guide (``direction_field``'s ``guide``) on ``geo``, the base mesh cut along its
    creases (``original``: each of its vertices' base vertex): an axis guide, the painted vectors, or None.
    """
    if guide.kind == "ATTRIBUTE":
        if painted is None:
            raise ValueError("the guide is a painted attribute, and none was read")
        out: np.ndarray = painted[original]
        return out
    if guide.kind == "NONE":
        return None
    way, _, axis = guide.kind.partition("_")
    if way not in ("AROUND", "ALONG") or axis not in AXES:
        raise ValueError(f"unknown guide {guide.kind!r}")
    return axis_guide(geo, axis, around=way == "AROUND")
