"""Bosses: a cylinder standing on a face of the part, read off the entity graph and the features.

A boss is a convex cylinder that goes all round its axis (faces of one axis line and radius
joined, a boss cut by a seam is one) whose edges at one end of its extent are concave (its
*base*: it stands on a face, or on a fillet round its foot) and at the other end are not (its
top); with its *cap*, the planes across the axis at the top whose edges are all circles on the
axis (a cap with a hole in it included). A cylinder concave at both ends (a rod between two
walls) or at neither (a shaft, a disc's rim) is no boss. ``axis`` points from the base out,
``position`` is the base's centre, ``height`` the cylinder's extent along the axis. Lengths
are mm, in the part's own frame.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from brepmatch.features import surfaces as S
from brepmatch.loading.graph import CONCAVE
from brepmatch.recognition.geometry import (
    PARALLEL_TOL,
    TURN,
    FaceFacts,
    face_facts,
    length_tol,
    listed,
    on_line,
    same_cylinder,
    samples,
    unit,
    widest_gap_deg,
)

if TYPE_CHECKING:
    from collections.abc import Collection

    from brepmatch.features.compute import Features
    from brepmatch.loading.graph import EntityGraph

#: a boss goes round its axis: no gap between its faces' samples wider than this (degrees)
MAX_GAP_DEG = 60.0


@dataclass(frozen=True)
class Boss:
    """One boss: its entities and parameters (see the module)."""

    faces: tuple[int, ...]
    edges: tuple[int, ...]
    vertices: tuple[int, ...]
    axis: np.ndarray
    position: np.ndarray
    diameter: float
    height: float

    def describe(self) -> dict[str, Any]:
        """``inspect --json --features``'s form (docs/formats.md), lengths rounded to 1e-9 mm."""
        return {
            "diameter": round(self.diameter, 9),
            "height": round(self.height, 9),
            "axis": listed(self.axis, 12),
            "position": listed(self.position),
            "faces": list(self.faces),
            "edges": list(self.edges),
            "vertices": list(self.vertices),
        }


def _cylinders(graph: EntityGraph, feats: Features, turns: np.ndarray, taken: set[int], tol: float) -> list[list[int]]:
    """Convex cylinder faces not taken, joined where they meet on one axis with one radius."""
    s = feats.surfaces
    cyl = np.array([f for f in np.flatnonzero(s.code == S.CYLINDER).tolist() if f not in taken], dtype=np.int64)
    convex = set(cyl[turns[cyl] > TURN].tolist()) if len(cyl) else set()
    parent = {f: f for f in convex}

    def root(x: int) -> int:
        while parent[x] != x:
            x = parent[x]
        return x

    for f, g, _ in graph.face_adjacency.tolist():
        if f in convex and g in convex and f != g and same_cylinder(feats, f, g, tol):
            parent[root(f)] = root(g)
    groups: dict[int, list[int]] = {}
    for f in sorted(convex):
        groups.setdefault(root(f), []).append(f)
    return list(groups.values())


def bosses(
    graph: EntityGraph, feats: Features, taken: Collection[int] = (), facts: FaceFacts | None = None
) -> list[Boss]:
    """Every boss of a part (see the module), faces in ``taken`` left out; in the order of their
    first face. ``facts``: the part's :class:`~.geometry.FaceFacts`, when the caller has them."""
    tol, s = length_tol(feats), feats.surfaces
    facts = facts or face_facts(graph, feats)
    face_edges, edge_faces = facts.face_edges, facts.edge_faces
    found = []
    for group in _cylinders(graph, feats, facts.turns, set(taken), tol):
        a, loc = unit(s.frame[group[0], 3]), s.frame[group[0], 0]
        pts = np.concatenate([samples(feats, f)[0] for f in group])
        if widest_gap_deg(pts, loc, a) > MAX_GAP_DEG:
            continue
        inside = set(group)
        rim = sorted(
            {e for f in group for e in face_edges[f] if any(x >= 0 and x not in inside for x in edge_faces[e])}
        )
        if not rim:
            continue
        mid = [float(((feats.edges.points[e] - loc) @ a).mean()) for e in rim]
        lo, hi = min(mid), max(mid)
        low = [e for e, t in zip(rim, mid, strict=True) if t <= lo + tol]
        high = [e for e, t in zip(rim, mid, strict=True) if t >= hi - tol]
        concave = [all(graph.edge_convexity[e] == CONCAVE for e in end) for end in (low, high)]
        if concave[0] == concave[1] or hi - lo <= tol:
            continue
        base_low = concave[0]
        top = high if base_low else low
        cap = _cap(feats, graph, top, inside, edge_faces, face_edges, a, loc, tol)
        members = sorted(inside | set(cap))
        edges = sorted({e for f in members for e in face_edges[f]})
        vertices = sorted({int(v) for e in edges for v in graph.edge_vertices[e] if v >= 0})
        t = (feats.edges.points[[e for f in group for e in face_edges[f]]].reshape(-1, 3) - loc) @ a
        t0, t1 = float(t.min()), float(t.max())
        found.append(
            Boss(
                faces=tuple(members),
                edges=tuple(edges),
                vertices=tuple(vertices),
                axis=a if base_low else -a,
                position=loc + (t0 if base_low else t1) * a,
                diameter=2 * float(s.radii[group[0], 0]),
                height=t1 - t0,
            )
        )
    return sorted(found, key=lambda b: b.faces[0])


def _cap(
    feats: Features,
    graph: EntityGraph,
    top: list[int],
    inside: set[int],
    edge_faces: np.ndarray,
    face_edges: list[list[int]],
    a: np.ndarray,
    loc: np.ndarray,
    tol: float,
) -> list[int]:
    """The planes across the axis beyond the top edges whose edges are all circles on the axis."""
    c = feats.edges.curves
    out = []
    for f in sorted({int(x) for e in top for x in edge_faces[e] if x >= 0 and x not in inside}):
        if feats.surfaces.code[f] != S.PLANE:
            continue
        es = [e for e in face_edges[f] if not graph.edge_seam[e]]
        if not all(c.code[e] == S.CIRCLE for e in es):
            continue
        if (1 - np.abs(unit(c.frame[es, 3]) @ a)).max() > PARALLEL_TOL or not on_line(
            c.frame[es, 0], loc, a, tol
        ).all():
            continue
        out.append(f)
    return out
