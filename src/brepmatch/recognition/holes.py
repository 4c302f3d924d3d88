"""Holes: internal cylinders and the coaxial faces that complete them, read off the entity
graph and the features.

A hole is a connected set of coaxial faces around one axis line, at least one of them an
*internal* cylinder (the material normal points at the axis):

* internal cylinders (the bores: one per diameter, a bore cut in two by a seam is one);
* internal cones on the axis (a countersink at the opening, a drill point at the bottom);
* planes across the axis all of whose edges are circles on the axis shared with the hole's
  own cylinders or cones (the step of a counterbore, the flat bottom of a blind hole).

It is ``through`` when its boundary (the edges it shares with the rest of the part) lies at both
ends of its axial extent, ``blind`` otherwise; ``countersunk`` when a cone meets the opening,
``counterbored`` when its bores have more than one diameter, ``simple`` otherwise. Lengths are
mm, measured in the part's own frame: the same hole is found with the same parameters however
the part is turned (tested). Pure numpy over the graph and the features.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Literal

import numpy as np

from brepmatch.features import surfaces as S
from brepmatch.recognition.geometry import (
    PARALLEL_TOL,
    TURN,
    FaceFacts,
    face_facts,
    length_tol,
    listed,
    on_line,
    samples,
    unit,
    widest_gap_deg,
)

if TYPE_CHECKING:
    from brepmatch.features.compute import Features
    from brepmatch.loading.graph import EntityGraph

HoleForm = Literal["simple", "counterbored", "countersunk"]

#: a bore goes round its axis: no gap between its faces' samples wider than this (degrees) as
#: seen from the axis (a concave fillet or a slot's rounded end is a part of a turn)
MAX_GAP_DEG = 60.0


@dataclass(frozen=True)
class Hole:
    """One hole: its entities (indices into the part) and its parameters.

    ``axis`` is a unit vector from the opening into the material; ``position`` the point on the
    axis where the hole opens (for a through hole, the end of its widest bore); ``diameter`` the
    smallest bore's; ``depth`` the hole's extent along its axis (for a through hole, the part's
    thickness there); ``steps`` (diameter, length) per bore from the opening inward."""

    faces: tuple[int, ...]
    edges: tuple[int, ...]
    vertices: tuple[int, ...]
    form: HoleForm
    through: bool
    axis: np.ndarray
    position: np.ndarray
    diameter: float
    depth: float
    steps: tuple[tuple[float, float], ...]

    def describe(self) -> dict[str, Any]:
        """``inspect --json --features``'s form (docs/formats.md), lengths rounded to 1e-9 mm."""
        return {
            "form": self.form,
            "through": self.through,
            "diameter": round(self.diameter, 9),
            "depth": round(self.depth, 9),
            "axis": listed(self.axis, 12),
            "position": listed(self.position),
            "steps": [[round(d, 9), round(t, 9)] for d, t in self.steps],
            "faces": list(self.faces),
            "edges": list(self.edges),
            "vertices": list(self.vertices),
        }


class _Faces:
    """The faces that can belong to a hole, each with its axis line."""

    def __init__(self, graph: EntityGraph, feats: Features, facts: FaceFacts) -> None:
        s, c = feats.surfaces, feats.edges.curves
        self.tol = length_tol(feats)
        self.edge_faces = facts.edge_faces
        self.graph, self.feats = graph, feats
        self.loc = s.frame[:, 0].copy()
        self.axis = unit(s.frame[:, 3].copy())
        self.kind = np.full(graph.n_faces, -1)
        revolved = np.flatnonzero((s.code == S.CYLINDER) | (s.code == S.CONE))
        inner = revolved[facts.turns[revolved] < -TURN]
        self.kind[inner] = s.code[inner]
        self.edges = facts.face_edges
        circle = c.code == S.CIRCLE
        for f in np.flatnonzero(s.code == S.PLANE):
            es = [e for e in self.edges[f] if not graph.edge_seam[e]]
            if not es or not all(circle[e] for e in es):
                continue
            centres, normals = c.frame[es, 0], unit(c.frame[es, 3])
            n = self.axis[f]
            if (1 - np.abs(normals @ n)).max() > PARALLEL_TOL or not on_line(centres, centres[0], n, self.tol).all():
                continue
            self.kind[f], self.loc[f] = S.PLANE, centres[0]

    def coaxial(self, f: int, g: int) -> bool:
        """Faces ``f`` and ``g`` turn about one axis line."""
        a, b = self.axis[f], self.axis[g]
        if 1 - abs(float(a @ b)) > PARALLEL_TOL:
            return False
        return bool(on_line(self.loc[g][None], self.loc[f], a, self.tol)[0])


def _components(faces: _Faces) -> list[list[int]]:
    """Connected sets of coaxial candidate faces that hold an internal cylinder."""
    parent = list(range(faces.graph.n_faces))

    def root(x: int) -> int:
        while parent[x] != x:
            parent[x] = parent[parent[x]]
            x = parent[x]
        return x

    for f, g, _ in faces.graph.face_adjacency.tolist():
        if f < g and faces.kind[f] >= 0 and faces.kind[g] >= 0 and faces.coaxial(f, g):
            parent[root(f)] = root(g)
    groups: dict[int, list[int]] = {}
    for f in np.flatnonzero(faces.kind >= 0).tolist():
        groups.setdefault(root(f), []).append(f)
    return [sorted(m) for m in groups.values() if any(faces.kind[f] == S.CYLINDER for f in m)]


def _full_bores(faces: _Faces, members: list[int]) -> list[int]:
    """The members less the cylinders of every radius whose faces do not go round the axis."""
    radius = faces.feats.surfaces.radii[:, 0]
    cyl = [f for f in members if faces.kind[f] == S.CYLINDER]
    a, loc = faces.axis[cyl[0]], faces.loc[cyl[0]]
    drop: set[int] = set()
    for f in cyl:
        bore = [g for g in cyl if abs(radius[g] - radius[f]) <= 2 * faces.tol]
        pts = np.concatenate([samples(faces.feats, g)[0] for g in bore])
        if widest_gap_deg(pts, loc, a) > MAX_GAP_DEG:
            drop.update(bore)
    return [f for f in members if f not in drop]


def _closed_planes(faces: _Faces, members: list[int]) -> list[int]:
    """The members left once planes with an edge onto a face outside the hole are dropped (an
    annulus between a bore and the part's outside is not the hole's)."""
    edge_faces = faces.edge_faces
    keep = set(members)
    for f in members:
        if faces.kind[f] == S.PLANE:
            others = {int(x) for e in faces.edges[f] for x in edge_faces[e] if x >= 0 and x != f}
            if not others <= keep:
                keep.discard(f)
    return sorted(keep)


def _hole(faces: _Faces, members: list[int]) -> Hole:
    """The parameters of one hole from its faces (see the module)."""
    g, feats = faces.graph, faces.feats
    cyl = [f for f in members if faces.kind[f] == S.CYLINDER]
    a, origin = faces.axis[cyl[0]], faces.loc[cyl[0]]
    edges = sorted({e for f in members for e in faces.edges[f]})
    edge_faces = faces.edge_faces
    inside = set(members)
    boundary = [e for e in edges if any(x >= 0 and x not in inside for x in edge_faces[e])]
    pts = feats.edges.points

    def t_of(es: list[int]) -> np.ndarray:
        return ((pts[es].reshape(-1, 3) - origin) @ a) if es else np.zeros(0)

    t_all, t_open = t_of(edges), t_of(boundary)
    lo, hi = float(t_all.min()), float(t_all.max())
    at_lo = bool(len(t_open)) and float(t_open.min()) <= lo + faces.tol
    at_hi = bool(len(t_open)) and float(t_open.max()) >= hi - faces.tol
    radius = feats.surfaces.radii[:, 0]
    spans = sorted((float(t.min()), float(t.max()), float(radius[f])) for f in cyl for t in [t_of(faces.edges[f])])
    through = at_lo and at_hi
    cone_open = [e for f in members if faces.kind[f] == S.CONE for e in faces.edges[f] if e in boundary]
    if cone_open:
        from_low = float(t_of(cone_open).mean()) <= (lo + hi) / 2
    elif through:
        from_low = spans[0][2] >= spans[-1][2]
    else:
        from_low = at_lo
    axis, start = (a, lo) if from_low else (-a, hi)
    bores = spans if from_low else spans[::-1]
    steps = _merged_steps(bores, faces.tol)
    form: HoleForm = "countersunk" if cone_open else ("counterbored" if len(steps) > 1 else "simple")
    vertices = sorted({int(v) for e in edges for v in g.edge_vertices[e] if v >= 0})
    return Hole(
        faces=tuple(members),
        edges=tuple(edges),
        vertices=tuple(vertices),
        form=form,
        through=through,
        axis=axis,
        position=origin + start * a,
        diameter=2 * min(r for _, _, r in bores),
        depth=hi - lo,
        steps=steps,
    )


def _merged_steps(bores: list[tuple[float, float, float]], tol: float) -> tuple[tuple[float, float], ...]:
    """(diameter, length) per bore in order, faces of one diameter (a bore cut by a seam, or in
    pieces along its length) joined."""
    out: list[list[float]] = []
    for t0, t1, r in bores:
        if out and abs(out[-1][0] - 2 * r) <= 2 * tol:
            out[-1][1], out[-1][2] = min(out[-1][1], t0), max(out[-1][2], t1)
        else:
            out.append([2 * r, t0, t1])
    return tuple((d, t1 - t0) for d, t0, t1 in out)


def holes(graph: EntityGraph, feats: Features, facts: FaceFacts | None = None) -> list[Hole]:
    """Every hole of a part (see the module), in the order of their first face. ``facts``: the
    part's :class:`~brepmatch.recognition.geometry.FaceFacts`, when the caller has them."""
    faces = _Faces(graph, feats, facts or face_facts(graph, feats))
    found = []
    for members in _components(faces):
        kept = _closed_planes(faces, _full_bores(faces, members))
        if any(faces.kind[f] == S.CYLINDER for f in kept):
            found.append(_hole(faces, kept))
    return sorted(found, key=lambda h: h.faces[0])
