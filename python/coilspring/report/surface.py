"""The wire surface of a TET10 mesh as triangles, for the report's shaded pictures.

Boundary faces are the corner-node faces that belong to one tetrahedron only; each quadratic
face (3 corners, 3 mid-edge nodes) is drawn as 4 flat triangles through its mid-edge nodes,
so the round wire looks round at the mesh's own resolution.
"""
from __future__ import annotations

import numpy as np

# TET10 faces (node order of VTK_QUADRATIC_TETRA / C3D10: corners 0-3, then edges 01, 12, 02,
# 03, 13, 23): corners (a, b, c) and the mid-edge nodes of ab, bc, ca.
_FACES = np.array([[0, 1, 2, 4, 5, 6], [0, 1, 3, 4, 8, 7], [1, 2, 3, 5, 9, 8], [0, 2, 3, 6, 9, 7]])


def surface_triangles(elements) -> np.ndarray:
    """T x 3 node indices of the boundary of a TET10 mesh (E x 10), 4 per quadratic face."""
    el = np.asarray(elements, dtype=np.int64)
    if el.ndim != 2 or el.shape[1] != 10:
        raise ValueError("elements: must be E x 10 (TET10)")
    faces = el[:, _FACES].reshape(-1, 6)                   # 4 E faces
    key = np.sort(faces[:, :3], axis=1)
    _, inverse, counts = np.unique(key, axis=0, return_inverse=True, return_counts=True)
    outer = faces[counts[np.ravel(inverse)] == 1]
    a, b, c, ab, bc, ca = outer.T
    return np.concatenate([np.c_[a, ab, ca], np.c_[ab, b, bc], np.c_[ca, bc, c], np.c_[ab, bc, ca]])


def shading(vertices: np.ndarray, light=(0.4, -0.6, 0.7)) -> np.ndarray:
    """Lambert factor in [0.35, 1] per triangle (T x 3 x 3 vertex coordinates), two-sided."""
    n = np.cross(vertices[:, 1] - vertices[:, 0], vertices[:, 2] - vertices[:, 0])
    n /= np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-300)
    l = np.asarray(light, dtype=float) / np.linalg.norm(light)
    return 0.35 + 0.65 * np.abs(n @ l)
