"""One entity written as several: closed faces and edges another exporter split in pieces.

Some systems write a closed face (a full cylinder, a sphere: a face with a seam edge) as two or
more faces, and its closed boundary circles as arcs. Only closed faces and edges of the original
are considered: a planar face beside a new coplanar face is an edit, not a split. Such pieces
are one original entity: the match is one-to-many, reported as the largest piece with the others
in ``also``. A group of unmatched updated entities is taken as the pieces of one original entity
when

* faces: every piece lies on the original's surface
  (:func:`~brepmatch.matching.exact.same_surface`) inside its box (grown by ``BOX_SLACK``),
  and the pieces' areas add up to the original's (within ``AREA_RTOL``);
* edges: every piece lies on the original's line or circle inside its box, and their lengths
  add up to the original's (within 2δ per piece).

An original already matched (by any method) to one piece keeps that match and gains the other
pieces. An updated entity that could be a piece of two originals is left alone. Vertices are
not split.
"""

from __future__ import annotations

import numpy as np

from brepmatch.features import layout, surfaces
from brepmatch.matching.exact import AREA_RTOL, Tolerances, same_surface
from brepmatch.matching.result import KINDS, Match, Matches

F, E = layout.FACE, layout.EDGE


#: boxes of curved faces come from samples (see features.faces.face_bbox): a piece's box may
#: poke out of the whole's by the sag over a grid cell, so the whole's box is grown by this share
BOX_SLACK = 0.02


def _inside(box_a: np.ndarray, box_b: np.ndarray, delta: float) -> np.ndarray:
    """(n, m) whether box_b[j] lies within box_a[i] grown by δ and ``BOX_SLACK`` of its diagonal."""
    grow = delta + BOX_SLACK * np.linalg.norm(box_a[:, 3:] - box_a[:, :3], axis=1)[:, None, None]
    lo = box_b[None, :, :3] >= box_a[:, None, :3] - grow
    hi = box_b[None, :, 3:] <= box_a[:, None, 3:] + grow
    return (lo & hi).all(axis=2)


def _same_curve(original, updated, i: np.ndarray, j: np.ndarray, tol: Tolerances) -> np.ndarray:
    """Row-wise: does updated edge j lie on original edge i's line or circle?"""
    ea, eb = original.features.edge, updated.features.edge
    ca, cb = original.features.edges.curves.code, updated.features.edges.curves.code
    ok = (ca[i] == cb[j]) & ((ca[i] == surfaces.LINE) | (ca[i] == surfaces.CIRCLE))
    cos = np.abs(np.einsum("ki,ki->k", ea[i, E["axis"]], eb[j, E["axis"]]))
    ok &= cos >= np.cos(tol.angle)
    d = eb[j, E["origin"]] - ea[i, E["origin"]]
    line = ca[i] == surfaces.LINE
    off = np.linalg.norm(d - np.einsum("ki,ki->k", d, ea[i, E["axis"]])[:, None] * ea[i, E["axis"]], axis=1)
    ok &= np.where(line, off, np.linalg.norm(d, axis=1)) <= tol.delta
    ok &= line | (np.abs(ea[i, E["radius"]][:, 0] - eb[j, E["radius"]][:, 0]) <= tol.delta)
    return ok


def _closed(part, kind: str) -> np.ndarray:
    """Which faces (with a seam edge) or edges (start vertex = end vertex) are closed: only
    those are written in pieces by other exporters (a planar face next to a new coplanar one is
    an edit, not a split)."""
    g = part.graph
    if kind == "edges":
        return (g.edge_vertices[:, 0] == g.edge_vertices[:, 1]) & ~g.edge_degenerate
    out = np.zeros(g.n_faces, dtype=bool)
    seam = g.edge_seam[g.coedge_edge]
    out[g.coedge_face[seam]] = True
    return out


def _groups(kind: str, original, updated, found: Matches, tol: Tolerances) -> dict[int, list[int]]:
    """original index -> its pieces (updated indices, the matched one first if any)."""
    lay, box = (F, F["bbox"]) if kind == "faces" else (E, E["bbox"])
    fa, fb = (
        (original.features.face, updated.features.face)
        if kind == "faces"
        else (original.features.edge, updated.features.edge)
    )
    matched_b = {m.updated for m in found.of(kind)} | {u for m in found.of(kind) for u in m.also}
    free_b = np.array([u for u in range(len(fb)) if u not in matched_b], dtype=np.int64)
    if len(free_b) == 0:
        return {}
    by_original = {m.original: m.updated for m in found.of(kind)}
    i, jj = np.nonzero(_inside(fa[:, box], fb[free_b][:, box], tol.delta))
    keep = _closed(original, kind)[i]
    i, jj = i[keep], jj[keep]
    j = free_b[jj]
    on = same_surface(original, updated, i, j, tol) if kind == "faces" else _same_curve(original, updated, i, j, tol)
    i, j = i[on], j[on]
    owners = np.bincount(j, minlength=len(fb))
    out: dict[int, list[int]] = {}
    for o, u in zip(i.tolist(), j.tolist()):
        if owners[u] == 1:
            out.setdefault(o, []).append(u)
    size = "area" if kind == "faces" else "length"
    mains = np.array([(o, by_original[o]) for o in out if o in by_original], dtype=np.int64).reshape(-1, 2)
    test = same_surface if kind == "faces" else _same_curve
    on_main = set(mains[test(original, updated, mains[:, 0], mains[:, 1], tol), 0].tolist()) if len(mains) else set()
    for o in list(out):
        if o in by_original and o not in on_main:  # matched to something that is not a piece
            del out[o]
            continue
        pieces = ([by_original[o]] if o in by_original else []) + sorted(out[o], key=lambda u: -fb[u, lay[size]][0])
        total, whole = fb[pieces, lay[size]][:, 0].sum(), fa[o, lay[size]][0]
        slack = AREA_RTOL * whole if kind == "faces" else 2 * tol.delta * len(pieces)
        if len(pieces) < 2 or abs(total - whole) > slack:
            del out[o]
        else:
            out[o] = pieces
    return out


def with_pieces(original, updated, found: Matches, delta: float | None = None) -> Matches:
    """``found`` with the pieces of split faces and edges added (see the module): existing
    matches gain ``also``, unmatched originals get their largest piece (source ``pieces``)."""
    tol = Tolerances.for_pair(original, updated, delta)
    out = Matches(method=found.method, threshold=found.threshold, alignment=found.alignment)
    for kind in KINDS:
        rows = list(found.of(kind))
        if kind != "vertices":
            groups = _groups(kind, original, updated, found, tol)
            index = {m.original: k for k, m in enumerate(rows)}
            for o, pieces in groups.items():
                if o in index:
                    m = rows[index[o]]
                    rows[index[o]] = Match(
                        m.original, m.updated, m.score, m.source, tuple(sorted(set(m.also) | set(pieces[1:])))
                    )
                else:
                    rows.append(Match(o, pieces[0], 1.0, "pieces", tuple(sorted(pieces[1:]))))
        setattr(out, kind, rows)
    return out
