"""Geometry of the lattice's quadrilateral faces at the current node positions:
centres, unit normals and areas (m, m²).

For a quad with corners p0…p3 in cyclic order the vector area is
``a = ½ (p2 − p0) × (p3 − p1)`` (the cross product of the diagonals): exact for
a planar quad, and for a warped one the area of its mean plane.  The lattice
orders ``face_nodes`` counter-clockwise seen from outside, so ``a`` points
outward.  The centre is the mean of the four corners.  Optics
(:mod:`structure.optics`), shape control and the surface forces of the orbit
layer (:mod:`orbit.surface`) all take their faces from here.
"""

from __future__ import annotations

import numpy as np

from .errors import InvalidInput

#: Corner orders of a quad: ``"cyclic"`` (0-1-2-3 around the face, as the lattice's
#: ``face_nodes``) and ``"tensor"`` ((0,0) (1,0) (0,1) (1,1): the cyclic face 0-1-3-2).
CORNER_ORDERS = ("cyclic", "tensor")


def face_corners(node_xyz, face_nodes) -> np.ndarray:
    """Corner positions (f, 4, 3) of the faces ``face_nodes`` (f, 4) at nodes ``node_xyz`` (n, 3)."""
    x = np.asarray(node_xyz, dtype=float)
    f = np.asarray(face_nodes)
    if x.ndim != 2 or x.shape[1] != 3:
        raise InvalidInput(f"node positions must have shape (n, 3), got {x.shape}")
    if f.ndim != 2 or f.shape[1] != 4:
        raise InvalidInput(f"face nodes must have shape (f, 4), got {f.shape}")
    return x[f]


def face_centres(node_xyz, face_nodes) -> np.ndarray:
    """Centres (f, 3), m, of quadrilateral faces: the mean of their 4 corners.

    >>> face_centres([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], [[0, 1, 2, 3]])
    array([[0.5, 0.5, 0. ]])
    """
    return face_corners(node_xyz, face_nodes).mean(axis=1)


def face_vector_areas(node_xyz, face_nodes, corner_order: str = "cyclic") -> np.ndarray:
    """Vector areas (f, 3), m², ``½ (p2 − p0) × (p3 − p1)`` (cyclic corners; for
    ``"tensor"`` corners ``½ (p3 − p0) × (p2 − p1)``), outward for lattice faces."""
    q = face_corners(node_xyz, face_nodes)
    if corner_order == "cyclic":
        return 0.5 * np.cross(q[:, 2] - q[:, 0], q[:, 3] - q[:, 1])
    if corner_order == "tensor":
        return 0.5 * np.cross(q[:, 3] - q[:, 0], q[:, 2] - q[:, 1])
    raise InvalidInput(f"corner_order must be one of {', '.join(CORNER_ORDERS)}; "
                       f"got {corner_order!r}")


def face_normals(node_xyz, face_nodes, *, corner_order: str = "cyclic", towards=None) -> np.ndarray:
    """Unit normals (f, 3) of quadrilateral faces: the direction of their vector area.

    ``towards`` (3,) or (f, 3), if given, flips each normal to have a
    non-negative component along it (e.g. +z for a dish facing +z).  A
    degenerate face (collinear diagonals) raises InvalidInput.

    >>> face_normals([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], [[0, 1, 2, 3]])
    array([[0., 0., 1.]])
    """
    a = face_vector_areas(node_xyz, face_nodes, corner_order)
    norm = np.linalg.norm(a, axis=1)
    if np.any(norm <= 0.0):
        raise InvalidInput("degenerate face (collinear diagonals)")
    n = a / norm[:, None]
    if towards is not None:
        t = np.broadcast_to(np.asarray(towards, dtype=float), n.shape)
        n = np.where((np.einsum("ij,ij->i", n, t) < 0.0)[:, None], -n, n)
    return n


def face_geometry(node_xyz, face_nodes):
    """Centres (f, 3) m, outward unit normals (f, 3) and areas (f,) m² of lattice faces.

    >>> c, n, a = face_geometry([[0, 0, 0], [2, 0, 0], [2, 2, 0], [0, 2, 0]], [[0, 1, 2, 3]])
    >>> c.tolist(), n.tolist(), a.tolist()
    ([[1.0, 1.0, 0.0]], [[0.0, 0.0, 1.0]], [4.0])
    """
    a = face_vector_areas(node_xyz, face_nodes)
    area = np.linalg.norm(a, axis=1)
    return face_centres(node_xyz, face_nodes), a / area[:, None], area
