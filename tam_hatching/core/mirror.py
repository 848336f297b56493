"""A mesh's topology and rest positions as Blender's Mirror modifier makes them, in numpy, so that values
per face corner made on the mirrored whole (lapped patches) can be drawn on a mirrored mesh that a later
modifier deforms (an Armature), whose rest shape Blender does not hand over.

Blender's order, per mirrored axis in turn (X, Y, Z), each on the result of the last: the vertices as they
were, then the mirrored copy of each vertex not merged (one closer than the merge distance to its mirror
image is merged into itself); the faces as they were, then each face's mirrored copy with its corners in
reverse order from its first (so its normal keeps pointing out); a merged vertex moves to the midpoint of
itself and its image. The caller compares the result with the drawn mesh's topology, and keeps to other
means where they differ (a bisect; a Mirror of an old file, which merges in the legacy order; a newer
Blender).
"""

from __future__ import annotations

import numpy as np


def mirror_once(
    positions: np.ndarray,
    corner_vert: np.ndarray,
    loop_start: np.ndarray,
    plane: np.ndarray,
    merge: float | None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """One axis of the mirror: ``positions`` (V, 3) float64, ``corner_vert`` (L,) each corner's vertex,
    ``loop_start`` (P,) each face's first corner; ``plane`` the 4 x 4 reflection (in the mesh's space);
    ``merge`` the merge distance (None: no merging). Returns the three arrays of the result.
    """
    p = np.asarray(positions, np.float64)
    n_v, n_l = len(p), len(corner_vert)
    image = p @ plane[:3, :3].T + plane[:3, 3]
    merged = np.linalg.norm(image - p, axis=1) < merge if merge is not None else np.zeros(n_v, bool)
    # Each vertex's mirror image: itself where merged, else the next new vertex.
    new_index = np.where(merged, np.arange(n_v), n_v + np.cumsum(~merged) - 1)
    ls = np.asarray(loop_start, np.int64)
    counts = np.diff(np.append(ls, n_l))
    # A mirrored face's corner k reads its original's corner (n - k) mod n: the first stays, the rest reverse.
    face_of = np.repeat(np.arange(len(ls)), counts)
    k = np.arange(n_l) - ls[face_of]
    source = ls[face_of] + (counts[face_of] - k) % counts[face_of]
    cv = np.asarray(corner_vert, np.int64)
    # A merged vertex moves to the midpoint of itself and its image, onto the plane, as Blender's does.
    p = np.where(merged[:, None], 0.5 * (p + image), p)
    return (
        np.concatenate([p, image[~merged]]),
        np.concatenate([cv, new_index[cv[source]]]),
        np.concatenate([ls, ls + n_l]),
    )


def reflection(axis: int, frame: np.ndarray | None = None) -> np.ndarray:
    """The 4 x 4 reflection across the plane normal to ``axis`` (0, 1, 2) through the origin of ``frame``
    (the mirror object's matrix in the mesh's space; None: the mesh's own origin and axes).
    """
    flip = np.eye(4)
    flip[axis, axis] = -1.0
    if frame is None:
        return flip
    m = np.asarray(frame, np.float64)
    out: np.ndarray = m @ flip @ np.linalg.inv(m)
    return out
