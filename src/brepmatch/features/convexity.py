"""Edge convexity from the dihedral angle at each edge's midpoint.

For a manifold edge with uses c (on face L) and its mate (on face R), with material normals
n_L, n_R at the midpoint and t the edge tangent in c's direction (loops run with their face
on the left seen from outside), the edge is convex when (n_L × n_R)·t > 0, concave when < 0,
and smooth when the normals differ by less than :data:`SMOOTH_ANGLE`.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from brepmatch.features import surfaces
from brepmatch.kernel import geometry as kg
from brepmatch.loading.graph import CONCAVE, CONVEX, SMOOTH, UNDEFINED, first_two_uses

#: normals closer than this (radians) make a tangent-continuous, "smooth" edge
SMOOTH_ANGLE = np.deg2rad(1.0)


def material_normals(
    faces: list[Any],
    coedge_uses: list[Any],
    surf: kg.SurfaceData,
    face_reversed: np.ndarray,
    face_idx: np.ndarray,
    coedge_idx: np.ndarray,
    points: np.ndarray,
    params: np.ndarray,
) -> np.ndarray:
    """Outward (material) unit normals of faces ``face_idx`` at ``points`` on their boundary.

    Analytic faces are done in numpy from the point; free-form faces through the coedge's
    parameter-space curve at edge parameter ``params``.
    """
    n = surfaces.surface_normals_at(
        surf.code[face_idx], surf.frame[face_idx], surf.radii[face_idx], surf.angle[face_idx], points
    )
    for row in np.flatnonzero(surf.code[face_idx] > surfaces.TORUS):
        f, c = face_idx[row], coedge_idx[row]
        try:
            n[row] = kg.pcurve_point_and_normal(coedge_uses[c], faces[f], float(params[row]))[1]
        except Exception:  # noqa: BLE001 - no pcurve: leave the normal undefined
            n[row] = 0.0
    return np.where(face_reversed[face_idx, None], -n, n)


def edge_convexity(
    faces: list[Any],
    coedge_uses: list[Any],
    surf: kg.SurfaceData,
    face_reversed: np.ndarray,
    coedge_face: np.ndarray,
    coedge_edge: np.ndarray,
    coedge_reversed: np.ndarray,
    mid: np.ndarray,
    mid_tangent: np.ndarray,
    mid_param: np.ndarray,
    degenerate: np.ndarray,
) -> np.ndarray:
    """(E,) convexity codes (see :mod:`brepmatch.loading.graph`)."""
    n_e = len(mid)
    out = np.full(n_e, UNDEFINED, dtype=np.int64)
    uses = np.bincount(coedge_edge, minlength=n_e)
    two = first_two_uses(coedge_edge, n_e)
    first, second = two[:, 0], two[:, 1]

    manifold = np.flatnonzero((uses == 2) & ~degenerate)
    c0, c1 = first[manifold], second[manifold]
    seam = coedge_face[c0] == coedge_face[c1]
    out[manifold[seam]] = SMOOTH
    manifold, c0, c1 = manifold[~seam], c0[~seam], c1[~seam]
    if len(manifold) == 0:
        return out
    p, t = mid[manifold], mid_tangent[manifold]
    n0 = material_normals(faces, coedge_uses, surf, face_reversed, coedge_face[c0], c0, p, mid_param[manifold])
    n1 = material_normals(faces, coedge_uses, surf, face_reversed, coedge_face[c1], c1, p, mid_param[manifold])
    t = np.where(coedge_reversed[c0, None], -t, t)
    cosang = np.clip(np.einsum("ki,ki->k", n0, n1), -1.0, 1.0)
    side = np.einsum("ki,ki->k", np.cross(n0, n1), t)
    known = (np.linalg.norm(n0, axis=1) > 0.5) & (np.linalg.norm(n1, axis=1) > 0.5)
    code = np.where(np.arccos(cosang) < SMOOTH_ANGLE, SMOOTH, np.where(side > 0, CONVEX, CONCAVE))
    out[manifold] = np.where(known, code, UNDEFINED)
    return out
