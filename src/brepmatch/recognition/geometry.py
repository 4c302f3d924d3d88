"""What the recognisers ask of a part's sampled geometry: tolerances, lines, and which way a
curved face turns against its material. Numpy over :class:`~brepmatch.features.compute.Features`."""

from __future__ import annotations

from typing import TYPE_CHECKING, NamedTuple

import numpy as np

from brepmatch.features import surfaces as S

if TYPE_CHECKING:
    from brepmatch.features.compute import Features
    from brepmatch.loading.graph import EntityGraph

#: lengths this close, as a share of the part's box diagonal, are the same (axes on one line,
#: equal radii); recognised analytic geometry is exact to about 1e-9 of it, free-form recognised
#: as analytic to 1e-5
LENGTH_RTOL = 1e-5
#: unit directions this close (1 - |cos|) are parallel
PARALLEL_TOL = 1e-9
#: a face turns away from its material (convex, external) when the mean cosine of its material
#: normal with the direction away from its spine is above this, towards it (concave) below minus this
TURN = 0.5


def unit(v: np.ndarray) -> np.ndarray:
    """``v`` (..., 3) scaled to unit length; zero vectors stay zero."""
    n = np.linalg.norm(v, axis=-1, keepdims=True)
    return np.divide(v, n, out=np.zeros_like(v), where=n > 1e-300)


def length_tol(feats: Features) -> float:
    """Lengths closer than this (mm) are the same: ``LENGTH_RTOL`` of the part's box diagonal."""
    box = feats.bbox()
    return LENGTH_RTOL * max(float(np.linalg.norm(box[3:] - box[:3])), 1e-9)


def on_line(points: np.ndarray, loc: np.ndarray, axis: np.ndarray, tol: float) -> np.ndarray:
    """Which points (n, 3) lie within ``tol`` of the line through ``loc`` along unit ``axis``."""
    d = points - loc
    return np.linalg.norm(d - (d @ axis)[:, None] * axis, axis=1) <= tol


def same_cylinder(feats: Features, f: int, g: int, tol: float) -> bool:
    """Cylinder faces ``f`` and ``g`` have one axis line and one radius (``tol`` mm)."""
    s = feats.surfaces
    zf, zg = unit(s.frame[f, 3]), unit(s.frame[g, 3])
    if 1 - abs(float(zf @ zg)) > PARALLEL_TOL or abs(s.radii[f, 0] - s.radii[g, 0]) > 2 * tol:
        return False
    return bool(on_line(s.frame[g, 0][None], s.frame[f, 0], zf, tol)[0])


def samples(feats: Features, f: int) -> tuple[np.ndarray, np.ndarray]:
    """The points and material normals (outward) of face ``f``'s grid samples inside the face.
    The grid is single precision: good for signs and coverage, not for sizes (those come from the
    surfaces' and curves' own double-precision parameters and the edges' samples)."""
    grid = feats.face_grid[f].astype(float)
    inside = grid[..., 6] > 0.5
    return grid[inside][:, :3], grid[inside][:, 3:6]


def plane_normal(feats: Features, graph: EntityGraph, f: int) -> np.ndarray:
    """The unit normal of plane face ``f`` pointing out of the material (the surface's own
    x × y, turned for a reversed face)."""
    return _outward(feats.surfaces.frame[f], graph.face_reversed[f])


def plane_normals(feats: Features, graph: EntityGraph) -> np.ndarray:
    """(F, 3): :func:`plane_normal` of every plane face, zero for the other faces."""
    n = _outward(feats.surfaces.frame, graph.face_reversed)
    return n * (feats.surfaces.code == S.PLANE)[:, None]


def _outward(frame: np.ndarray, reversed_: np.ndarray) -> np.ndarray:
    """Unit x × y of frames (..., 4, 3), negated where ``reversed_``."""
    n = unit(np.cross(frame[..., 1, :], frame[..., 2, :]))
    return np.where(np.asarray(reversed_)[..., None], -n, n)


def turn(feats: Features, faces: np.ndarray) -> np.ndarray:
    """Per face (cylinders, cones, tori, spheres), the mean cosine between its material normal
    and the direction away from its spine (the axis; a torus's tube centre circle; a sphere's
    centre): about +1 for a convex face (a shaft, a round), -1 for a concave one (a bore, a
    fillet), 0 for faces of other surfaces or without samples."""
    s = feats.surfaces
    out = np.zeros(len(faces))
    for k, f in enumerate(np.asarray(faces).tolist()):
        code = int(s.code[f])
        if code not in (S.CYLINDER, S.CONE, S.TORUS, S.SPHERE):
            continue
        p, n = samples(feats, f)
        if not len(p):
            continue
        loc, z = s.frame[f, 0], unit(s.frame[f, 3])
        d = p - loc
        if code == S.SPHERE:
            away = unit(d)
        else:
            radial = unit(d - (d @ z)[:, None] * z)
            away = radial if code != S.TORUS else unit(d - float(s.radii[f, 0]) * radial)
        out[k] = float(np.einsum("ij,ij->i", n, away).mean())
    return out


def widest_gap_deg(points: np.ndarray, loc: np.ndarray, axis: np.ndarray) -> float:
    """The widest angle (degrees) about the line (``loc``, unit ``axis``) holding none of the
    points: 360 for no point, small for points all round it. Frame-free."""
    if not len(points):
        return 360.0
    e1 = unit(np.cross(axis, np.eye(3)[int(np.argmin(np.abs(axis)))]))
    e2 = np.cross(axis, e1)
    d = points - loc
    ang = np.sort(np.degrees(np.arctan2(d @ e2, d @ e1)))
    return float(np.diff(np.r_[ang, ang[:1] + 360.0]).max())


def listed(v: np.ndarray, digits: int = 9) -> list[float]:
    """A vector as the ``describe`` forms write it: rounded, no negative zero."""
    return [round(float(x), digits) + 0.0 for x in v]


class FaceFacts(NamedTuple):
    """What every recogniser asks of a part, read once per part: per face its edges (in the
    graph's order) and its neighbours across each edge (itself left out), per edge its faces,
    and per face its :func:`turn`."""

    face_edges: list[list[int]]
    neighbours: list[list[tuple[int, int]]]
    edge_faces: np.ndarray
    turns: np.ndarray


def face_facts(graph: EntityGraph, feats: Features) -> FaceFacts:
    """The :class:`FaceFacts` of a part."""
    face_edges: list[list[int]] = [[] for _ in range(graph.n_faces)]
    for f, e in graph.face_edges().tolist():
        face_edges[f].append(e)
    neighbours: list[list[tuple[int, int]]] = [[] for _ in range(graph.n_faces)]
    for f, g, e in graph.face_adjacency.tolist():
        if f != g:
            neighbours[f].append((g, e))
    return FaceFacts(face_edges, neighbours, graph.edge_faces(), turn(feats, np.arange(graph.n_faces)))
