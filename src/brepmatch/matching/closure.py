"""Topological closure: the edge between two matched faces.

When faces A1 and A2 of the original share exactly one edge, and their partners B1 and B2
share exactly one edge, those two edges are one edge that the edit moved, stretched or
shortened with its faces (the history-based tracking of CAD systems says so too). Released
Onshape pairs change such edges as much as their faces, so a scorer that looks at the edges'
own geometry often misses them (docs/released-pairs.md, sixth round).

The rule is conservative: faces that share two or more edges (a face split across another, a
slot) are left alone, as are seams, degenerate edges and pairs whose curves differ in type.
"""

from __future__ import annotations

from collections import defaultdict
from typing import TYPE_CHECKING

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
