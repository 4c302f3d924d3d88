"""Chamfer chains: the flat bevels a chamfer operation puts on edges, read off the entity graph
and the features.

A *chamfer face* is a plane face with two straight, parallel, convex edges, each on another
plane face (its *supports*), where the two supports' planes meet in a line along those edges
outside the material (the edge the chamfer took off) and the chamfer's normal lies between
theirs; it is narrower than either support, so the sides of a prism are not one another's
chamfers. Its ``distances`` are how far each of its edges lies from that line, in its support's
plane (mm, the smaller first). A chain is a connected set of chamfer faces of one pair of
distances (through any shared edge: bevels that meet at a mitred corner are one chain). Faces of
holes, slots, bosses and pockets are left to those. Lengths are mm, in the part's own frame.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, NamedTuple

import numpy as np

from brepmatch.features import layout
from brepmatch.features import surfaces as S
from brepmatch.loading.graph import CONVEX
from brepmatch.recognition.geometry import FaceFacts, face_facts, length_tol, plane_normals, unit

if TYPE_CHECKING:
    from collections.abc import Collection

    from brepmatch.features.compute import Features
    from brepmatch.loading.graph import EntityGraph

#: a chamfer's edges, and its supports' meeting line, are parallel within this (1 - |cos|);
#: looser than recognition's own parallel test, as the line comes from two planes' normals
ALONG_TOL = 1e-7
#: a chamfer face is narrower than this share of each support's mean width
NARROWER = 0.9


@dataclass(frozen=True)
class ChamferChain:
    """One chain of chamfer faces: its entities, ``distances`` (mm, the smaller first),
    ``length`` (mm, along the edges it bevels) and the faces outside the chain it rests on
    (``supports``)."""

    faces: tuple[int, ...]
    edges: tuple[int, ...]
    vertices: tuple[int, ...]
    distances: tuple[float, float]
    length: float
    supports: tuple[int, ...]

    def describe(self) -> dict[str, Any]:
        """``inspect --json --features``'s form (docs/formats.md), lengths rounded to 1e-9 mm."""
        return {
            "distances": [round(d, 9) for d in self.distances],
            "length": round(self.length, 9),
            "supports": list(self.supports),
            "faces": list(self.faces),
            "edges": list(self.edges),
            "vertices": list(self.vertices),
        }


class _Planes(NamedTuple):
    """What the chamfer test asks of every face and edge, read once: plane faces' outward unit
    normals (zero for other faces), edges' unit directions end to end, faces' areas, edges'
    lengths."""

    normal: np.ndarray
    direction: np.ndarray
    area: np.ndarray
    length: np.ndarray


def _planes(graph: EntityGraph, feats: Features) -> _Planes:
    p = feats.edges.points
    d = unit(p[:, -1] - p[:, 0]) if len(p) else np.zeros((0, 3))
    return _Planes(plane_normals(feats, graph), d, feats.face[:, layout.FACE["area"]][:, 0], feats.edges.curves.length)


def _bevel(
    graph: EntityGraph, feats: Features, f: int, facts: FaceFacts, planes: _Planes, tol: float
) -> tuple[tuple[int, int], tuple[float, float], float] | None:
    """(supports, distances, length along the bevelled edge) of plane face ``f`` when it is a
    chamfer face (see the module), else None."""
    code, nf = feats.surfaces.code, planes.normal[f]
    sides = [
        (g, e)
        for g, e in facts.neighbours[f]
        if code[g] == S.PLANE
        and graph.edge_convexity[e] == CONVEX
        and feats.edges.curves.code[e] == S.LINE
        and float(nf @ planes.normal[g]) > 0.0  # a bevel's normal is within a right angle of each support's
    ]
    for k, (g1, e1) in enumerate(sides):
        d = planes.direction[e1]
        for g2, e2 in sides[k + 1 :]:
            if g2 != g1 and 1.0 - abs(float(d @ planes.direction[e2])) <= ALONG_TOL:
                got = _between(feats, (g1, g2), (e1, e2), nf, planes, tol)
                if got is not None:
                    return got
    return None


def _between(
    feats: Features,
    supports: tuple[int, int],
    edges: tuple[int, int],
    nf: np.ndarray,
    planes: _Planes,
    tol: float,
) -> tuple[tuple[int, int], tuple[float, float], float] | None:
    """The bevel of a chamfer face of normal ``nf`` on ``supports`` along ``edges`` (see
    :func:`_bevel`), or None when the three planes do not make one."""
    (g1, g2), d = supports, planes.direction[edges[0]]
    n1, n2 = planes.normal[g1], planes.normal[g2]
    if abs(float(nf @ d)) > 1e-6:
        return None
    c = float(n1 @ n2)
    # the supports' planes meet along d: n1 x n2 (of length sin, as both are unit) is parallel to it
    meet = float(np.linalg.det(np.stack([n1, n2, d])))
    if 1.0 - c * c < 1e-12 or 1.0 - abs(meet) / np.sqrt(1.0 - c * c) > ALONG_TOL:
        return None
    # nf = a n1 + b n2 with a, b > 0: nf lies between the supports' normals
    a, b = (float(nf @ n1) - c * float(nf @ n2)) / (1 - c * c), (float(nf @ n2) - c * float(nf @ n1)) / (1 - c * c)
    if not (a > 0 and b > 0):
        return None
    p1, p2 = feats.edges.points[edges[0]], feats.edges.points[edges[1]]
    # the line the supports' planes meet in: n1 . x = n1 . p1, n2 . x = n2 . p2, nearest p1
    on = np.linalg.solve(np.stack([n1, n2, d]), [float(n1 @ p1[0]), float(n2 @ p2[0]), float(d @ p1[0])])
    across = lambda v: float(np.linalg.norm(v - (v @ d) * d))  # noqa: E731  (length across the edges)
    width = across(p2[0] - p1[0])
    for g, e in ((g1, edges[0]), (g2, edges[1])):
        if width >= NARROWER * float(planes.area[g]) / max(float(planes.length[e]), tol):
            return None
    dist = (across(p1[0] - on), across(p2[0] - on))
    t = np.r_[p1 @ d, p2 @ d]
    return (g1, g2), (min(dist), max(dist)), float(t.max() - t.min())


def chamfer_chains(
    graph: EntityGraph, feats: Features, taken: Collection[int] = (), facts: FaceFacts | None = None
) -> list[ChamferChain]:
    """Every chamfer chain of a part (see the module), faces in ``taken`` left out; in the order
    of their first face. ``facts``: the part's :class:`~.geometry.FaceFacts`, when the caller has
    them."""
    tol = length_tol(feats)
    facts = facts or face_facts(graph, feats)
    left_out, planes = set(taken), _planes(graph, feats)
    bevels = {
        f: got
        for f in np.flatnonzero(feats.surfaces.code == S.PLANE).tolist()
        if f not in left_out and (got := _bevel(graph, feats, f, facts, planes, tol)) is not None
    }
    parent = {f: f for f in bevels}

    def root(x: int) -> int:
        while parent[x] != x:
            parent[x] = parent[parent[x]]
            x = parent[x]
        return x

    for f, (_, dist, _) in bevels.items():
        for g, _e in facts.neighbours[f]:
            if g in bevels and max(abs(a - b) for a, b in zip(dist, bevels[g][1], strict=True)) <= 2 * tol:
                parent[root(f)] = root(g)
    groups: dict[int, list[int]] = {}
    for f in bevels:
        groups.setdefault(root(f), []).append(f)
    out = []
    for members in sorted(groups.values(), key=min):
        inside = set(members)
        edges = sorted({e for f in members for e in facts.face_edges[f]})
        supports = sorted({g for f in members for g in bevels[f][0] if g not in inside})
        out.append(
            ChamferChain(
                faces=tuple(sorted(members)),
                edges=tuple(edges),
                vertices=tuple(sorted({int(v) for e in edges for v in graph.edge_vertices[e] if v >= 0})),
                distances=tuple(float(np.mean([bevels[f][1][k] for f in members])) for k in (0, 1)),  # type: ignore[arg-type]
                length=sum(bevels[f][2] for f in members),
                supports=tuple(supports),
            )
        )
    return out
