"""Fillet chains: the rounded faces a fillet operation adds along edges, read off the entity
graph and the features.

A *blend face* is a cylinder, torus or sphere face that turns clearly one way against its
material (:func:`~brepmatch.recognition.geometry.turn`): concave for a ``fillet`` (material
added in a corner), convex for a ``round`` (an edge rounded off). It *rests on* the faces it
meets along smooth (tangent) edges that are not blend faces of its own radius and kind: a
fillet between two walls rests on both. A chain is a connected set of blend faces of one radius
and one kind (through any shared edge, so rounds that meet at a mitred corner are one chain)
of which at least one rests on two faces or more; a shaft cut in two halves rests on nothing
and is no chain. Faces of holes and slots are left to those. Lengths are mm, in the part's own
frame.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Literal

import numpy as np

from brepmatch.features import surfaces as S
from brepmatch.loading.graph import SMOOTH
from brepmatch.recognition.geometry import TURN, FaceFacts, face_facts, length_tol, unit, widest_gap_deg

if TYPE_CHECKING:
    from collections.abc import Collection

    from brepmatch.features.compute import Features
    from brepmatch.loading.graph import EntityGraph

BlendKind = Literal["fillet", "round"]


@dataclass(frozen=True)
class FilletChain:
    """One chain of blend faces: its entities, ``kind``, ``radius`` (mm), ``length`` (mm, along
    the spine: a cylinder's extent along its axis, a torus's arc, a sphere none) and the faces
    outside the chain it rests on (``supports``)."""

    faces: tuple[int, ...]
    edges: tuple[int, ...]
    vertices: tuple[int, ...]
    kind: BlendKind
    radius: float
    length: float
    supports: tuple[int, ...]

    def describe(self) -> dict[str, Any]:
        """``inspect --json --features``'s form (docs/formats.md), lengths rounded to 1e-9 mm."""
        return {
            "kind": self.kind,
            "radius": round(self.radius, 9),
            "length": round(self.length, 9),
            "supports": list(self.supports),
            "faces": list(self.faces),
            "edges": list(self.edges),
            "vertices": list(self.vertices),
        }


def _blend_radius(feats: Features) -> np.ndarray:
    """Per face, the radius a blend of that surface has (a torus's tube), NaN for other surfaces."""
    s = feats.surfaces
    r = np.full(len(s.code), np.nan)
    for code, col in ((S.CYLINDER, 0), (S.SPHERE, 0), (S.TORUS, 1)):
        at = s.code == code
        r[at] = s.radii[at, col]
    return r


def _spine_length(feats: Features, f: int, edges: list[int]) -> float:
    """How far face ``f`` runs along its spine (mm), from its edges' samples (which hold their
    ends): see :class:`FilletChain`."""
    s = feats.surfaces
    if s.code[f] == S.SPHERE or not edges:
        return 0.0
    p = feats.edges.points[edges].reshape(-1, 3)
    loc, z = s.frame[f, 0], unit(s.frame[f, 3])
    if s.code[f] == S.CYLINDER:
        t = (p - loc) @ z
        return float(t.max() - t.min())
    return float(s.radii[f, 0]) * np.radians(360.0 - widest_gap_deg(p, loc, z))


def fillet_chains(
    graph: EntityGraph, feats: Features, taken: Collection[int] = (), facts: FaceFacts | None = None
) -> list[FilletChain]:
    """Every fillet chain of a part (see the module), faces in ``taken`` (holes, slots) left
    out; in the order of their first face. ``facts``: the part's :class:`~.geometry.FaceFacts`,
    when the caller has them."""
    tol = length_tol(feats)
    facts = facts or face_facts(graph, feats)
    radius = _blend_radius(feats)
    cand = np.flatnonzero(~np.isnan(radius))
    left_out = set(taken)
    cand = np.array([f for f in cand.tolist() if f not in left_out], dtype=np.int64)
    sign = np.zeros(graph.n_faces)
    if len(cand):
        t = facts.turns[cand]
        sign[cand] = np.where(t > TURN, 1.0, np.where(t < -TURN, -1.0, 0.0))

    def same(f: int, g: int) -> bool:
        return sign[f] != 0 and sign[f] == sign[g] and abs(radius[f] - radius[g]) <= 2 * tol

    parent = list(range(graph.n_faces))

    def root(x: int) -> int:
        while parent[x] != x:
            parent[x] = parent[parent[x]]
            x = parent[x]
        return x

    rests: dict[int, set[int]] = {}
    for f, g, e in graph.face_adjacency.tolist():
        if sign[f] == 0:
            continue
        if same(f, g):
            parent[root(f)] = root(g)
        elif graph.edge_convexity[e] == SMOOTH and f != g:
            rests.setdefault(f, set()).add(g)
    groups: dict[int, list[int]] = {}
    for f in np.flatnonzero(sign != 0).tolist():
        groups.setdefault(root(f), []).append(f)
    face_edges = facts.face_edges
    return [
        _chain(graph, feats, sorted(m), radius, sign, rests, face_edges)
        for m in sorted(groups.values(), key=min)
        if any(len(rests.get(f, ())) >= 2 for f in m)
    ]


def _chain(
    graph: EntityGraph,
    feats: Features,
    members: list[int],
    radius: np.ndarray,
    sign: np.ndarray,
    rests: dict[int, set[int]],
    face_edges: list[list[int]],
) -> FilletChain:
    inside = set(members)
    edges = sorted({e for f in members for e in face_edges[f]})
    vertices = sorted({int(v) for e in edges for v in graph.edge_vertices[e] if v >= 0})
    supports = sorted({g for f in members for g in rests.get(f, ()) if g not in inside})
    return FilletChain(
        faces=tuple(members),
        edges=tuple(edges),
        vertices=tuple(vertices),
        kind="round" if sign[members[0]] > 0 else "fillet",
        radius=float(np.mean(radius[members])),
        length=sum(_spine_length(feats, f, face_edges[f]) for f in members),
        supports=tuple(supports),
    )
