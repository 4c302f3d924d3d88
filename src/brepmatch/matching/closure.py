"""Topological closure: the edge between two matched faces.

When faces A1 and A2 of the original share exactly one edge, and their partners B1 and B2
share exactly one edge, those two edges are one edge that the edit moved, stretched or
shortened with its faces (the history-based tracking of CAD systems says so too). Released
Onshape pairs change such edges as much as their faces, so a scorer that looks at the edges'
own geometry often misses them (research/released-pairs-log.md: edges between matched faces).

The rule is conservative: faces that share two or more edges (a face split across another, a
slot) are left alone, as are seams, degenerate edges and pairs whose curves differ in type.

:func:`vertex_closure` does the same one level down (the vertex where matched edges meet): a
stricter form of adjacency propagation's vertex step (``matching.adjacency``), which pairs, in index
order, the one free common vertex and checks nothing around it; it backs the evaluation method
``model-vclosure`` only (research/released-pairs-log.md: vertices where matched edges meet).
"""

from __future__ import annotations

from collections import defaultdict
from dataclasses import replace
from typing import TYPE_CHECKING

import numpy as np

from brepmatch.matching.result import Matches

if TYPE_CHECKING:
    from brepmatch.loading.part import Part


def _edges_between(part: Part) -> dict[tuple[int, int], list[int]]:
    """(lower face, higher face) -> the edges between those two distinct faces, in index order,
    seams and degenerate edges left out."""
    g = part.graph
    skip = g.edge_degenerate | g.edge_seam
    out: dict[tuple[int, int], list[int]] = defaultdict(list)
    for e, (x, y) in enumerate(g.edge_faces().tolist()):
        if x >= 0 and y >= 0 and x != y and not skip[e]:
            out[(min(x, y), max(x, y))].append(e)
    return out


def _sole_edges(part: Part) -> dict[tuple[int, int], int]:
    """(lower face, higher face) -> their edge, for the face pairs with exactly one edge between
    them (counting seams and degenerate edges as none, but any other edge, matched or not)."""
    return {fs: es[0] for fs, es in _edges_between(part).items() if len(es) == 1}


def edge_closure(original: Part, updated: Part, found: Matches) -> list[tuple[int, int, float]]:
    """(original edge, updated edge, score) for every pair of free edges that are each the only
    edge between two faces matched to each other's faces in ``found``; score = the lower of
    those two face matches' scores. One-to-one, and disjoint from ``found``'s edges."""
    face = {m.original: m for m in found.faces}
    taken_a = {m.original for m in found.edges}
    taken_b = {m.updated for m in found.edges} | {u for m in found.edges for u in m.also}
    sole_b = _sole_edges(updated)
    code_a, code_b = original.features.edges.curves.code, updated.features.edges.curves.code
    out = []
    for (x, y), a in _sole_edges(original).items():
        mx, my = face.get(x), face.get(y)
        if a in taken_a or mx is None or my is None:
            continue
        b = sole_b.get((min(mx.updated, my.updated), max(mx.updated, my.updated)))
        if b is None or b in taken_b or code_a[a] != code_b[b]:
            continue
        out.append((a, b, float(min(mx.score, my.score))))
    return out


def _incidence(pairs: np.ndarray, n: int) -> list[set[int]]:
    """For each of ``n`` vertices, the set of entities paired with it in (vertex, entity) rows."""
    out: list[set[int]] = [set() for _ in range(n)]
    for v, x in pairs.tolist():
        out[v].add(x)
    return out


def _vertex_faces(part: Part) -> list[set[int]]:
    """The faces around each vertex (those of its edges' uses)."""
    g = part.graph
    faces = g.edge_faces()
    out: list[set[int]] = [set() for _ in range(g.n_vertices)]
    for v, e in g.vertex_edges().tolist():
        out[v].update(int(f) for f in faces[e] if f >= 0)
    return out


def _agrees(mine: set[int], theirs: set[int], partner: dict[int, int]) -> bool:
    """Every entity of ``mine`` with a partner has it in ``theirs``."""
    return all(partner[x] in theirs for x in mine if x in partner)


def vertex_closure(original: Part, updated: Part, found: Matches) -> list[tuple[int, int, float]]:
    """(original vertex, updated vertex, score) for free vertices that at least two matched edges
    meet, where their partners meet at exactly one free vertex and every matched edge and face
    around either vertex has its partner around the other; score = the lowest of those edge
    matches' scores. Pairs two vertices claim one of are left out: one-to-one, disjoint from
    ``found``'s vertices."""
    ga, gb = original.graph, updated.graph
    e_ab = {m.original: m.updated for m in found.edges}
    e_ba = {m.updated: m.original for m in found.edges}
    f_ab = {m.original: m.updated for m in found.faces}
    f_ba = {m.updated: m.original for m in found.faces}
    score = {m.updated: m.score for m in found.edges}
    ea, eb = _incidence(ga.vertex_edges(), ga.n_vertices), _incidence(gb.vertex_edges(), gb.n_vertices)
    fa, fb = _vertex_faces(original), _vertex_faces(updated)
    taken_a = {m.original for m in found.vertices}
    taken_b = {m.updated for m in found.vertices}
    ends_a = [{int(v) for v in vs if v >= 0} for vs in ga.edge_vertices.tolist()]
    ends_b = [{int(v) for v in vs if v >= 0} for vs in gb.edge_vertices.tolist()]
    proposed: dict[int, list[tuple[int, float]]] = defaultdict(list)
    for b in range(gb.n_vertices):
        matched = [e for e in eb[b] if e in e_ba]
        if b in taken_b or len(matched) < 2 or len(set.intersection(*(ends_b[e] for e in matched))) != 1:
            continue
        common = set.intersection(*(ends_a[e_ba[e]] for e in matched))
        if len(common) != 1:
            continue
        a = common.pop()
        if a in taken_a or not (_agrees(ea[a], eb[b], e_ab) and _agrees(eb[b], ea[a], e_ba)):
            continue
        if _agrees(fa[a], fb[b], f_ab) and _agrees(fb[b], fa[a], f_ba):
            proposed[a].append((b, float(min(score[e] for e in matched))))
    return [(a, bs[0][0], bs[0][1]) for a, bs in sorted(proposed.items()) if len(bs) == 1]


def _links(found: Matches, kind: str) -> tuple[dict[int, set[int]], dict[int, set[int]]]:
    """original -> its updated partners and updated -> its original partners, for ``kind``,
    with the pieces of splits (``also``) and merges (``merged``)."""
    ab: dict[int, set[int]] = defaultdict(set)
    ba: dict[int, set[int]] = defaultdict(set)
    for m in found.of(kind):
        for a in (m.original, *m.merged):
            for b in (m.updated, *m.also):
                ab[a].add(b)
                ba[b].add(a)
    return ab, ba


def _around_agrees(mine: set[int], theirs: set[int], partners: dict[int, set[int]]) -> bool:
    """Every matched entity of ``mine`` has a partner in ``theirs``."""
    return all(partners[x] & theirs for x in mine if x in partners)


def discordant(original: Part, updated: Part, found: Matches, kind: str = "vertices", exact: bool = False) -> list[int]:
    """Indices into ``found.of(kind)`` (``"vertices"`` or ``"edges"``) of the matches that their
    surroundings contradict: a matched face or edge around one entity (a vertex's edges and
    faces; an edge's faces) whose partners are all away from the other. Exact matches are named
    only with ``exact`` (an edge left in place while one of its faces became another is the same
    edge for one truth and a new one for another: research/released-pairs-log.md: what the truths call the same). A
    check, not a search: it only names matches to drop."""
    faces_ab, faces_ba = _links(found, "faces")
    if kind == "vertices":
        edges_ab, edges_ba = _links(found, "edges")
        ea, eb = (
            _incidence(original.graph.vertex_edges(), original.graph.n_vertices),
            _incidence(updated.graph.vertex_edges(), updated.graph.n_vertices),
        )
        fa, fb = _vertex_faces(original), _vertex_faces(updated)
        rings: list[tuple[list[set[int]], list[set[int]], dict[int, set[int]], dict[int, set[int]]]]
        rings = [(ea, eb, edges_ab, edges_ba), (fa, fb, faces_ab, faces_ba)]
    else:
        fa = [{int(f) for f in fs if f >= 0} for fs in original.graph.edge_faces().tolist()]
        fb = [{int(f) for f in fs if f >= 0} for fs in updated.graph.edge_faces().tolist()]
        rings = [(fa, fb, faces_ab, faces_ba)]
    out = []
    for i, m in enumerate(found.of(kind)):
        if m.source == "exact" and not exact:
            continue
        a_sides = [m.original, *m.merged]
        b_sides = [m.updated, *m.also]
        for ra, rb, ab, ba in rings:
            near_a = set().union(*(ra[a] for a in a_sides))
            near_b = set().union(*(rb[b] for b in b_sides))
            if not (_around_agrees(near_b, near_a, ba) and _around_agrees(near_a, near_b, ab)):
                out.append(i)
                break
    return out


def without_discordant(
    original: Part, updated: Part, found: Matches, edges: bool = False, exact_edges: bool = False
) -> Matches:
    """``found`` less the vertex matches :func:`discordant` names (with ``edges``: first the
    edge matches it names, exact ones too with ``exact_edges``, then the vertex matches it
    names on what is left)."""
    out = replace(found, edges=list(found.edges), vertices=list(found.vertices))
    for kind in ("edges", "vertices") if edges else ("vertices",):
        drop = set(discordant(original, updated, out, kind, exact=exact_edges and kind == "edges"))
        setattr(out, kind, [m for i, m in enumerate(out.of(kind)) if i not in drop])
    return out
