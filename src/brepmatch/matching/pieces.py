"""Splits and merges found by geometry: one original face or edge, several updated ones.

After a method, a free updated face (edge) that lies on an original's surface (line or circle)
inside its box, and near no other original, is a candidate piece of it. Two rules name pieces:
``closed``, a closed original written in pieces whose sizes add up to it (a cylinder as two
halves), and ``inside``, an original an edit cut apart: every piece lies inside it and no two
touch (unless the whole's partner is among them or together they make it up: merges). The main
piece is the method's partner or the largest; the rest go in ``also``. Merges are the same
rules with the parts swapped (:func:`_merges`).
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import TYPE_CHECKING

import numpy as np

from brepmatch.features import layout, surfaces
from brepmatch.kernel.geometry import inside_face
from brepmatch.matching.exact import AREA_RTOL, Tolerances, _inside_samples, same_surface
from brepmatch.matching.result import Match, Matches
from brepmatch.vocabulary import KINDS, Change

if TYPE_CHECKING:
    from brepmatch.loading.part import Part

F, E = layout.FACE, layout.EDGE


#: boxes of curved faces come from samples (see features.faces.face_bbox): a piece's box may
#: poke out of the whole's by the sag over a grid cell, so the whole's box is grown by this share
BOX_SLACK = 0.02


@dataclass(frozen=True)
class Group:
    """A whole entity and its pieces on the other side (the main one first)."""

    whole: int
    pieces: tuple[int, ...]
    #: ``closed``: written in pieces, geometry unchanged; ``inside``: split or merged by an edit
    rule: str


def _inside_box(box_a: np.ndarray, box_b: np.ndarray, delta: float, slack: float = BOX_SLACK) -> np.ndarray:
    """(n, m) whether box_b[j] lies within box_a[i] grown by δ and ``slack`` of its diagonal."""
    grow = delta + slack * np.linalg.norm(box_a[:, 3:] - box_a[:, :3], axis=1)[:, None, None]
    lo = box_b[None, :, :3] >= box_a[:, None, :3] - grow
    hi = box_b[None, :, 3:] <= box_a[:, None, 3:] + grow
    return (lo & hi).all(axis=2)


def _same_curve(a: Part, b: Part, i: np.ndarray, j: np.ndarray, tol: Tolerances) -> np.ndarray:
    """Row-wise: does edge j of ``b`` lie on edge i of ``a``'s line or circle?"""
    ea, eb = a.features.edge, b.features.edge
    ca, cb = a.features.edges.curves.code, b.features.edges.curves.code
    ok = (ca[i] == cb[j]) & ((ca[i] == surfaces.LINE) | (ca[i] == surfaces.CIRCLE))
    cos = np.abs(np.einsum("ki,ki->k", ea[i, E["axis"]], eb[j, E["axis"]]))
    ok &= cos >= np.cos(tol.angle)
    d = eb[j, E["origin"]] - ea[i, E["origin"]]
    line = ca[i] == surfaces.LINE
    off = np.linalg.norm(d - np.einsum("ki,ki->k", d, ea[i, E["axis"]])[:, None] * ea[i, E["axis"]], axis=1)
    ok &= np.where(line, off, np.linalg.norm(d, axis=1)) <= tol.delta
    ok &= line | (np.abs(ea[i, E["radius"]][:, 0] - eb[j, E["radius"]][:, 0]) <= tol.delta)
    return ok


def _closed(part: Part, kind: str) -> np.ndarray:
    """Which faces (with a seam edge) or edges (start vertex = end vertex) are closed."""
    g = part.graph
    if kind == "edges":
        return (g.edge_vertices[:, 0] == g.edge_vertices[:, 1]) & ~g.edge_degenerate
    out = np.zeros(g.n_faces, dtype=bool)
    seam = g.edge_seam[g.coedge_edge]
    out[g.coedge_face[seam]] = True
    return out


def _rows(part: Part, kind: str) -> np.ndarray:
    return part.features.face if kind == "faces" else part.features.edge


def _on(kind: str, a: Part, b: Part, i: np.ndarray, j: np.ndarray, tol: Tolerances) -> np.ndarray:
    """Row-wise: does entity j of ``b`` lie on entity i of ``a``'s surface or curve?"""
    return same_surface(a, b, i, j, tol) if kind == "faces" else _same_curve(a, b, i, j, tol)


def _within(kind: str, a: Part, b: Part, i: int, j: int, tol: Tolerances) -> bool:
    """Does piece j of ``b`` lie inside whole i of ``a`` (the ``inside`` rule)?"""
    if kind == "edges":
        line = a.features.edges.curves.code[i] == surfaces.LINE
        box = E["bbox"]
        return bool(line and _inside_box(a.features.edge[[i], box], b.features.edge[[j], box], tol.delta, 0.0)[0, 0])
    pts = _inside_samples(b, j)
    return len(pts) > 0 and bool(inside_face(a.index.faces[i], pts, tol.delta).all())


def _candidates(kind: str, a: Part, b: Part, free_b: np.ndarray, tol: Tolerances) -> tuple[np.ndarray, np.ndarray]:
    """(wholes, pieces): pairs with the piece free, inside the whole's box, on its geometry, and
    near no other whole."""
    box = F["bbox"] if kind == "faces" else E["bbox"]
    i, jj = np.nonzero(_inside_box(_rows(a, kind)[:, box], _rows(b, kind)[free_b][:, box], tol.delta))
    j = free_b[jj]
    on = _on(kind, a, b, i, j, tol)
    i, j = i[on], j[on]
    owners = np.bincount(j, minlength=len(_rows(b, kind)))
    keep = owners[j] == 1
    return i[keep], j[keep]


def groups(
    kind: str, a: Part, b: Part, partner: dict[int, int], taken_b: set[int], tol: Tolerances, touching: bool = False
) -> list[Group]:
    """Wholes of ``a`` with their pieces in ``b`` (see the module). ``partner``: the whole's
    current match in ``b``; ``taken_b``: entities of ``b`` already matched (not pieces);
    ``touching`` (merges, :func:`_merges`): pieces inside the whole may share an edge or vertex
    when the whole already has its partner among them, or when together they make it up (their
    sizes add up to its size within the closed rule's slack)."""
    free_b = np.array([u for u in range(len(_rows(b, kind))) if u not in taken_b], dtype=np.int64)
    if len(free_b) == 0:
        return []
    i, j = _candidates(kind, a, b, free_b, tol)
    by_whole: dict[int, list[int]] = {}
    for o, u in zip(i.tolist(), j.tolist()):
        by_whole.setdefault(o, []).append(u)
    size = "area" if kind == "faces" else "length"
    lay = F if kind == "faces" else E
    rows_a, rows_b = _rows(a, kind), _rows(b, kind)
    closed = _closed(a, kind)
    out = []
    for o, free in sorted(by_whole.items()):
        main = partner.get(o)
        if main is not None and not _on(kind, a, b, np.array([o]), np.array([main]), tol)[0]:
            continue  # matched to something that is not a piece of it
        free = sorted(free, key=lambda u: (-rows_b[u, lay[size]][0], u))
        pieces = ([main] if main is not None else []) + free
        total, whole = rows_b[pieces, lay[size]][:, 0].sum(), rows_a[o, lay[size]][0]
        slack = AREA_RTOL * whole if kind == "faces" else 2 * tol.delta * len(pieces)
        if closed[o] and len(pieces) >= 2 and abs(total - whole) <= slack:
            out.append(Group(o, tuple(pieces), "closed"))
            continue
        inside = [u for u in free if _within(kind, a, b, o, u, tol)]
        pieces = ([main] if main is not None else []) + inside
        made = touching and (main is not None or abs(rows_b[pieces, lay[size]][:, 0].sum() - whole) <= slack)
        if len(pieces) >= 2 and (made or not _touching(kind, b, pieces)):
            out.append(Group(o, tuple(pieces), "inside"))
    return out


def _touching(kind: str, part: Part, pieces: list[int]) -> bool:
    """Whether two of the pieces share an edge (faces) or a vertex (edges). Pieces an edit cut
    apart are kept apart by what the edit added (a slot between them); two touching coplanar
    faces are one face a modeller left unmerged (a stretch's inserted slab), not a split."""
    g = part.graph
    if kind == "faces":
        owner = g.coedge_face
        ends = g.coedge_edge
    else:
        owner = np.repeat(np.arange(g.n_edges), 2)
        ends = g.edge_vertices.reshape(-1)
    keep = np.isin(owner, pieces) & (ends >= 0)
    pairs = np.unique(np.c_[ends[keep], owner[keep]], axis=0)
    return bool(len(pairs) and (np.bincount(pairs[:, 0]) > 1).any())


def _claimed(rows: list[Match], side: str) -> set[int]:
    if side == "updated":
        return {m.updated for m in rows} | {u for m in rows for u in m.also}
    return {m.original for m in rows} | {o for m in rows for o in m.merged}


def _splits(kind: str, original: Part, updated: Part, rows: list[Match], tol: Tolerances) -> list[Match]:
    partner = {m.original: m.updated for m in rows}
    index = {m.original: k for k, m in enumerate(rows)}
    rows = list(rows)
    for g in groups(kind, original, updated, partner, _claimed(rows, "updated"), tol):
        change: Change | None = "modified" if g.rule == "inside" else None
        if g.whole in index:
            m = rows[index[g.whole]]
            also = tuple(sorted(set(m.also) | set(g.pieces[1:])))
            rows[index[g.whole]] = replace(m, also=also, change=change or m.change)
        else:
            rows.append(Match(g.whole, g.pieces[0], 1.0, "pieces", tuple(sorted(g.pieces[1:])), change=change))
    return rows


def _merges(kind: str, original: Part, updated: Part, rows: list[Match], tol: Tolerances) -> list[Match]:
    """Original pieces inside one updated whole become its ``merged``: apart (a slot filled),
    or touching and either beside the whole's partner or together the whole (two original faces
    on one surface that share an edge and make up one updated face: one face the original's
    writer left in two, which the kernel unifies after an edit)."""
    partner = {m.updated: m.original for m in rows}
    index = {m.updated: k for k, m in enumerate(rows)}
    rows = list(rows)
    for g in groups(kind, updated, original, partner, _claimed(rows, "original"), tol, touching=True):
        change: Change | None = "modified" if g.rule == "inside" else None  # closed: written in pieces
        if g.whole in index:
            m = rows[index[g.whole]]
            merged = tuple(sorted(set(m.merged) | set(g.pieces[1:])))
            rows[index[g.whole]] = replace(m, merged=merged, change=change or m.change)
        else:
            merged = tuple(sorted(g.pieces[1:]))
            rows.append(Match(g.pieces[0], g.whole, 1.0, "pieces", merged=merged, change=change))
    return rows


def with_pieces(original: Part, updated: Part, found: Matches, delta: float | None = None) -> Matches:
    """``found`` with splits and merges of faces and edges added (see the module): existing
    matches gain ``also`` or ``merged``; unmatched wholes get their largest piece (source
    ``pieces``)."""
    tol = Tolerances.for_pair(original, updated, delta)
    out = Matches(method=found.method, threshold=found.threshold, alignment=found.alignment)
    for kind in KINDS:
        rows = list(found.of(kind))
        if kind != "vertices":
            rows = _merges(kind, original, updated, _splits(kind, original, updated, rows, tol), tol)
        setattr(out, kind, rows)
    return out
