"""Pockets: a closed depression with a flat floor, read off the entity graph and the features.

A pocket's *floor* is a plane all of whose edges are concave (every side of it rises into a
wall); its *walls* are the faces reached from the floor across concave and smooth edges (side
walls, the fillets in their corners) up to the *rim*, where every edge onto the rest of the part
is convex. A depression that opens to a side of the part (a step, a slot through the side) has
a floor edge that is not concave and is no pocket. ``axis`` points from the opening into the
material (against the floor's outward normal), ``position`` is the floor's centroid, ``depth``
the rim's height above the floor, ``length`` and ``width`` the floor's extents along its
principal directions (``direction`` is the length's), ``corner_radius`` the radius of the
walls' corner fillets when they are all one (0 without). Where several planes of one depression
are floors (a floor in two planes meeting in a valley), the largest is its floor, and no face is
in two pockets. Lengths are mm, in the part's own frame.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from brepmatch.features import layout
from brepmatch.features import surfaces as S
from brepmatch.loading.graph import CONCAVE, CONVEX, SMOOTH
from brepmatch.recognition.geometry import FaceFacts, face_facts, length_tol, listed, plane_normal, unit

if TYPE_CHECKING:
    from collections.abc import Collection

    from brepmatch.features.compute import Features
    from brepmatch.loading.graph import EntityGraph


#: floor areas this close (a share of the larger) are equal: the first in the part is the floor
AREA_RTOL = 1e-6


@dataclass(frozen=True)
class Pocket:
    """One pocket: its entities and parameters (see the module)."""

    faces: tuple[int, ...]
    edges: tuple[int, ...]
    vertices: tuple[int, ...]
    floor: int
    axis: np.ndarray
    direction: np.ndarray
    position: np.ndarray
    depth: float
    length: float
    width: float
    corner_radius: float

    def describe(self) -> dict[str, Any]:
        """``inspect --json --features``'s form (docs/formats.md), lengths rounded to 1e-9 mm."""
        return {
            "floor": self.floor,
            "depth": round(self.depth, 9),
            "length": round(self.length, 9),
            "width": round(self.width, 9),
            "corner_radius": round(self.corner_radius, 9),
            "axis": listed(self.axis, 12),
            "direction": listed(self.direction, 12),
            "position": listed(self.position),
            "faces": list(self.faces),
            "edges": list(self.edges),
            "vertices": list(self.vertices),
        }


def pockets(
    graph: EntityGraph, feats: Features, taken: Collection[int] = (), facts: FaceFacts | None = None
) -> list[Pocket]:
    """Every pocket of a part (see the module), faces in ``taken`` (holes, slots, bosses) left
    out as floors and walls; in the order of their floor. ``facts``: the part's
    :class:`~.geometry.FaceFacts`, when the caller has them."""
    left_out = set(taken)
    facts = facts or face_facts(graph, feats)
    near, face_edges = facts.neighbours, facts.face_edges
    regions: dict[frozenset[int], list[int]] = {}
    conv = graph.edge_convexity
    for floor in np.flatnonzero(feats.surfaces.code == S.PLANE).tolist():
        if floor in left_out or not near[floor] or any(conv[e] != CONCAVE for _, e in near[floor]):
            continue
        walls: set[int] = set()
        todo = [g for g, _ in near[floor]]
        while todo:
            w = todo.pop()
            if w in walls or w == floor:
                continue
            walls.add(w)
            todo += [g for g, e in near[w] if conv[e] in (CONCAVE, SMOOTH) and g not in walls and g != floor]
        rim = [(w, g, e) for w in walls for g, e in near[w] if g != floor and g not in walls]
        if walls & left_out or not rim or any(conv[e] != CONVEX for _, _, e in rim):
            continue
        regions.setdefault(frozenset({floor, *walls}), []).append(floor)
    return _one_floor_each(graph, feats, regions, face_edges)


def _one_floor_each(
    graph: EntityGraph, feats: Features, regions: dict[frozenset[int], list[int]], face_edges: list[list[int]]
) -> list[Pocket]:
    """One pocket per depression: of the floors that lead to one set of faces (a floor in two
    planes, a valley between them), the largest (the first in the part among equals); a set
    that shares a face with a larger floor's is left out, so no face is in two pockets. In the
    order of their floor."""
    area = feats.face[:, layout.FACE["area"]][:, 0]

    def largest(floors: list[int]) -> int:
        top = max(float(area[f]) for f in floors)
        return min(f for f in floors if float(area[f]) >= top * (1.0 - AREA_RTOL))

    best = {faces: largest(floors) for faces, floors in regions.items()}
    held: set[int] = set()
    found = []
    for faces, floor in sorted(best.items(), key=lambda kv: (-float(area[kv[1]]), kv[1])):
        if faces & held:
            continue
        held |= faces
        found.append(_pocket(graph, feats, floor, sorted(faces - {floor}), face_edges))
    return sorted(found, key=lambda p: p.floor)


def _pocket(graph: EntityGraph, feats: Features, floor: int, walls: list[int], face_edges: list[list[int]]) -> Pocket:
    s, pts = feats.surfaces, feats.edges.points
    members = sorted({floor, *walls})
    edges = sorted({e for f in members for e in face_edges[f]})
    vertices = sorted({int(v) for e in edges for v in graph.edge_vertices[e] if v >= 0})
    n = plane_normal(feats, graph, floor)
    centroid = feats.face[floor, layout.FACE["centroid"]].astype(float)
    wall_pts = pts[[e for w in walls for e in face_edges[w]]].reshape(-1, 3)
    outline = pts[face_edges[floor]].reshape(-1, 3) - centroid
    flat = outline - (outline @ n)[:, None] * n
    _, _, vt = np.linalg.svd(flat, full_matrices=False)
    d1 = unit(vt[0] - (vt[0] @ n) * n)
    tol = length_tol(feats)
    lead = next((float(x) for x in flat @ d1 if abs(x) > tol), 1.0)  # a sign that turns with the part
    d1 = d1 if lead > 0 else -d1
    d2 = np.cross(n, d1)
    extent = [float(np.ptp(flat @ d)) for d in (d1, d2)]
    corners = [
        float(s.radii[w, 0])
        for w in walls
        if s.code[w] == S.CYLINDER and 1 - abs(float(unit(s.frame[w, 3]) @ n)) <= 1e-9
    ]
    corner = corners[0] if corners and max(corners) - min(corners) <= 2 * tol else 0.0
    return Pocket(
        faces=tuple(members),
        edges=tuple(edges),
        vertices=tuple(vertices),
        floor=floor,
        axis=-n,
        direction=d1,
        position=centroid,
        depth=float(((wall_pts - centroid) @ n).max()),
        length=extent[0],
        width=extent[1],
        corner_radius=corner,
    )
