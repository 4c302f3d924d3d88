"""Slots: a milled slot's two rounded ends and two straight walls, read off the entity graph and
the features.

A slot is two concave half-turn cylinders of one radius with parallel axes (the *ends*; a bore
that goes all round is a hole's) and the two planes they both meet along smooth edges (the
*walls*: parallel, their material normals facing each other, one diameter apart); with a
*floor*, a plane across the axes meeting both ends, it is blind, else it goes through. Width
is the ends' diameter, length from end to end (the axes' distance plus the width), depth the
ends' extent along their axes. Lengths are mm, in the part's own frame.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from brepmatch.features import surfaces as S
from brepmatch.loading.graph import SMOOTH
from brepmatch.recognition.geometry import (
    PARALLEL_TOL,
    TURN,
    FaceFacts,
    face_facts,
    length_tol,
    listed,
    plane_normal,
    same_cylinder,
    samples,
    unit,
    widest_gap_deg,
)

if TYPE_CHECKING:
    from collections.abc import Collection

    from brepmatch.features.compute import Features
    from brepmatch.loading.graph import EntityGraph

#: an end turns through at most this share of a full turn (a bore goes all round)
MIN_END_GAP_DEG = 90.0


@dataclass(frozen=True)
class Slot:
    """One slot: its entities and parameters. ``axis`` is a unit vector from the opening into the
    material, ``direction`` the unit vector from its first end to its second (the end whose face
    comes first in the part), ``position`` the slot's centre where it opens."""

    faces: tuple[int, ...]
    edges: tuple[int, ...]
    vertices: tuple[int, ...]
    through: bool
    axis: np.ndarray
    direction: np.ndarray
    position: np.ndarray
    width: float
    length: float
    depth: float

    def describe(self) -> dict[str, Any]:
        """``inspect --json --features``'s form (docs/formats.md), lengths rounded to 1e-9 mm."""
        return {
            "through": self.through,
            "width": round(self.width, 9),
            "length": round(self.length, 9),
            "depth": round(self.depth, 9),
            "axis": listed(self.axis, 12),
            "direction": listed(self.direction, 12),
            "position": listed(self.position),
            "faces": list(self.faces),
            "edges": list(self.edges),
            "vertices": list(self.vertices),
        }


class _Graph:
    """The graph with the neighbours of each face, by edge, each face's edges and turns."""

    def __init__(self, graph: EntityGraph, facts: FaceFacts) -> None:
        self.graph = graph
        self.next, self.edges, self.turns = facts.neighbours, facts.face_edges, facts.turns


def _ends(feats: Features, g: _Graph, taken: set[int], tol: float) -> list[tuple[int, ...]]:
    """Concave cylinder faces not already taken, joined where they meet on one axis with one
    radius (an end cut in pieces), that turn through part of a turn."""
    s = feats.surfaces
    cyl = np.array([f for f in np.flatnonzero(s.code == S.CYLINDER).tolist() if f not in taken], dtype=np.int64)
    concave = set(cyl[g.turns[cyl] < -TURN].tolist()) if len(cyl) else set()
    z = unit(s.frame[:, 3])
    groups: list[tuple[int, ...]] = []
    seen: set[int] = set()
    for f in sorted(concave):
        if f in seen:
            continue
        group, todo = [f], [f]
        seen.add(f)
        while todo:
            h = todo.pop()
            for n, _ in g.next[h]:
                if n in concave and n not in seen and same_cylinder(feats, h, n, tol):
                    seen.add(n)
                    group.append(n)
                    todo.append(n)
        pts = np.concatenate([samples(feats, h)[0] for h in group])
        if widest_gap_deg(pts, s.frame[f, 0], z[f]) >= MIN_END_GAP_DEG:
            groups.append(tuple(sorted(group)))
    return groups


def _walls(feats: Features, g: _Graph, end: tuple[int, ...]) -> tuple[int, int] | None:
    """The two planes an end meets along smooth edges, facing each other, or None."""
    code, convexity = feats.surfaces.code, g.graph.edge_convexity
    planes = sorted({n for f in end for n, e in g.next[f] if convexity[e] == SMOOTH and code[n] == S.PLANE})
    if len(planes) != 2:
        return None
    n0, n1 = (plane_normal(feats, g.graph, p) for p in planes)
    return (planes[0], planes[1]) if float(n0 @ n1) < -1 + 1e-6 else None


def slots(
    graph: EntityGraph, feats: Features, taken: Collection[int] = (), facts: FaceFacts | None = None
) -> list[Slot]:
    """Every slot of a part (see the module), faces in ``taken`` (holes) left out; in the order
    of their first face. ``facts``: the part's :class:`~.geometry.FaceFacts`, when the caller has them."""
    tol, g, s = length_tol(feats), _Graph(graph, facts or face_facts(graph, feats)), feats.surfaces
    by_walls: dict[tuple[int, int], list[tuple[int, ...]]] = {}
    for end in _ends(feats, g, set(taken), tol):
        walls = _walls(feats, g, end)
        if walls is not None:
            by_walls.setdefault(walls, []).append(end)
    found = []
    for walls, ends in by_walls.items():
        if len(ends) != 2:
            continue
        a, b = ends
        za, zb = unit(s.frame[a[0], 3]), unit(s.frame[b[0], 3])
        if 1 - abs(float(za @ zb)) > PARALLEL_TOL or abs(s.radii[a[0], 0] - s.radii[b[0], 0]) > 2 * tol:
            continue
        found.append(_slot(feats, g, a, b, walls))
    return sorted(found, key=lambda x: x.faces[0])


def _floor(feats: Features, g: _Graph, end: tuple[int, ...], sides: set[int], z: np.ndarray) -> list[int]:
    """The planes across the axis that close the slot's bottom (in pieces, as a fused tool can
    leave it), each meeting only the slot's faces; [] for a slot that goes through."""
    s, tol = feats.surfaces, length_tol(feats)

    def across(n: int) -> bool:
        return bool(s.code[n] == S.PLANE and 1 - abs(float(unit(s.frame[n, 3]) @ z)) <= PARALLEL_TOL)

    for first in sorted({n for f in end for n, _ in g.next[f] if n not in sides and across(n)}):
        level = float(s.frame[first, 0] @ z)
        floor, todo = {first}, [first]
        while todo:
            for n, _ in g.next[todo.pop()]:
                if n not in floor and n not in sides and across(n):
                    if abs(float(s.frame[n, 0] @ z) - level) <= tol:
                        floor.add(n)
                        todo.append(n)
        if all(m in sides or m in floor for f in floor for m, _ in g.next[f]):
            return sorted(floor)
    return []


def _slot(feats: Features, g: _Graph, a: tuple[int, ...], b: tuple[int, ...], walls: tuple[int, int]) -> Slot:
    s, pts = feats.surfaces, feats.edges.points
    z = unit(s.frame[a[0], 3])
    ca, cb = s.frame[a[0], 0], s.frame[b[0], 0]
    cb = ca + (cb - ca) - ((cb - ca) @ z) * z  # b's axis point level with a's
    if b[0] < a[0]:
        a, b, ca, cb = b, a, cb, ca
    sides = {*a, *b, *walls}
    floors = _floor(feats, g, a, sides, z)
    members = sorted(sides | set(floors))
    edges = sorted({e for f in members for e in g.edges[f]})
    t = (pts[[e for f in a for e in g.edges[f]]].reshape(-1, 3) - ca) @ z
    lo, hi = float(t.min()), float(t.max())
    if floors:
        tf = float((pts[g.edges[floors[0]]].reshape(-1, 3) - ca).mean(axis=0) @ z)
        from_low = abs(tf - hi) <= abs(tf - lo)
    else:
        from_low = True
    axis, start = (z, lo) if from_low else (-z, hi)
    direction = unit(cb - ca)
    vertices = sorted({int(v) for e in edges for v in g.graph.edge_vertices[e] if v >= 0})
    width = 2 * float(s.radii[a[0], 0])
    return Slot(
        faces=tuple(members),
        edges=tuple(edges),
        vertices=tuple(vertices),
        through=not floors,
        axis=axis,
        direction=direction,
        position=(ca + cb) / 2 + start * z,
        width=width,
        length=float(np.linalg.norm(cb - ca)) + width,
        depth=hi - lo,
    )
