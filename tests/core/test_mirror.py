"""The Mirror modifier's output in numpy (core/mirror.py): the corner order Blender 5.3 gives a 3 x 2 grid
mirrored across X with merging, and mirrored faces' normals mirrored (not turned inside out).
"""

import numpy as np

from tam_hatching.core.mesh_geometry import face_normals
from tam_hatching.core.mirror import mirror_once, reflection

# A 3 x 2 quad grid from x = 0 to 2 (its left column on the mirror plane), as Blender lays it out.
GRID = np.array([(x, y, 0.0) for y in (-1.0, 0.0, 1.0) for x in (0.0, 2 / 3, 4 / 3, 2.0)])
GRID_CORNERS = [0, 1, 5, 4, 1, 2, 6, 5, 2, 3, 7, 6, 4, 5, 9, 8, 5, 6, 10, 9, 6, 7, 11, 10]
# What Blender's Mirror (X, merge 0.001) made of it: 21 vertices, these corners.
MIRRORED_CORNERS = [
    0,
    4,
    15,
    12,
    12,
    15,
    16,
    13,
    13,
    16,
    17,
    14,
    4,
    8,
    18,
    15,
    15,
    18,
    19,
    16,
    16,
    19,
    20,
    17,
]
BLENDER_CORNERS = [*GRID_CORNERS, *MIRRORED_CORNERS]


def test_the_grid_mirrors_as_blender_mirrors_it():
    p, cv, ls = mirror_once(GRID, np.array(GRID_CORNERS), np.arange(0, 24, 4), reflection(0), 0.001)
    assert cv.tolist() == BLENDER_CORNERS
    assert ls.tolist() == list(range(0, 48, 4))
    assert len(p) == 21
    assert np.allclose(p[12:15], [(-2 / 3, -1, 0), (-4 / 3, -1, 0), (-2, -1, 0)])
    # Without merging each vertex gets its copy: the seam's corners no longer shared.
    p2, cv2, _ = mirror_once(GRID, np.array(GRID_CORNERS), np.arange(0, 24, 4), reflection(0), None)
    assert len(p2) == 24 and set(cv2[24:].tolist()) <= set(range(12, 24))


def test_mirrored_faces_face_the_mirrored_way():
    p, cv, ls = mirror_once(GRID, np.array(GRID_CORNERS), np.arange(0, 24, 4), reflection(0), 0.001)
    tri = np.stack([cv[ls], cv[ls + 1], cv[ls + 2]], axis=1)  # each quad's first triangle
    tilted = p + np.column_stack([np.zeros(len(p)), np.zeros(len(p)), 0.1 * np.abs(p[:, 0])])  # a shallow V
    n, _ = face_normals(tilted, tri)
    original, copy = n[:6], n[6:]
    assert np.allclose(copy, original * [-1, 1, 1])  # the reflection of each normal: still outward


def test_a_mirror_object_moves_the_plane():
    frame = np.eye(4)
    frame[0, 3] = 0.5  # the plane at x = 0.5
    p, _, _ = mirror_once(GRID, np.array(GRID_CORNERS), np.arange(0, 24, 4), reflection(0, frame), 0.001)
    assert np.allclose(p[12:16, 0], [1.0, 1 / 3, -1 / 3, -1.0])  # x = 0, 2/3, 4/3, 2 reflected at 0.5
