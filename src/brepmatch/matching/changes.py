from __future__ import annotations

from dataclasses import replace
from typing import TYPE_CHECKING

import numpy as np

from brepmatch.features import layout
from brepmatch.matching.alignment import Alignment
from brepmatch.matching.exact import AREA_RTOL, Tolerances, same_surface
from brepmatch.matching.result import Match, Matches
from brepmatch.vocabulary import KINDS, Change

if TYPE_CHECKING:
    from brepmatch.loading.part import Part

F, E, V = layout.FACE, layout.EDGE, layout.VERTEX
#: sources whose pairs coincide by construction (in the matched frame, or under a region's shift)
SAME_BY_CONSTRUCTION = {"exact": "placed", "pieces": "placed", "translated": "moved"}


def _coincide(kind: str, original: Part, updated: Part, i: np.ndarray, j: np.ndarray, tol: Tolerances) -> np.ndarray:
    """Row-wise: do original entity i and updated entity j coincide within δ?"""
    if len(i) == 0:
        return np.zeros(0, dtype=bool)
    if kind == "vertices":
        pa, pb = original.features.vertex[i, V["point"]], updated.features.vertex[j, V["point"]]
        return np.linalg.norm(pa - pb, axis=1) <= tol.delta
    if kind == "edges":
        return _edges_coincide(original, updated, i, j, tol)
    fa, fb = original.features.face, updated.features.face
    ok = same_surface(original, updated, i, j, tol)
    pa, pb = fa[i, F["perimeter"]][:, 0], fb[j, F["perimeter"]][:, 0]
    ok &= np.abs(pa - pb) <= 2 * tol.delta * fa[i, F["coedges"]][:, 0] + 1e-9 * pa
    aa, ab = fa[i, F["area"]][:, 0], fb[j, F["area"]][:, 0]
    return ok & (np.abs(aa - ab) <= tol.delta * pa + AREA_RTOL * aa)


def _edges_coincide(original: Part, updated: Part, i: np.ndarray, j: np.ndarray, tol: Tolerances) -> np.ndarray:
    va, vb = original.features.vertex[:, V["point"]], updated.features.vertex[:, V["point"]]
    ga, gb = original.graph.edge_vertices[i], updated.graph.edge_vertices[j]
    if (ga < 0).any() or (gb < 0).any():
        ok = (ga >= 0).all(axis=1) & (gb >= 0).all(axis=1)
        ga, gb = np.where(ga < 0, 0, ga), np.where(gb < 0, 0, gb)
    else:
        ok = np.ones(len(i), dtype=bool)
    a0, a1, b0, b1 = va[ga[:, 0]], va[ga[:, 1]], vb[gb[:, 0]], vb[gb[:, 1]]
    near = lambda p, q: np.linalg.norm(p - q, axis=1) <= tol.delta  # noqa: E731
    ok &= (near(a0, b0) & near(a1, b1)) | (near(a0, b1) & near(a1, b0))
    ea, eb = original.features.edge, updated.features.edge
    ok &= np.abs(ea[i, E["length"]][:, 0] - eb[j, E["length"]][:, 0]) <= 2 * tol.delta
    return ok & (np.linalg.norm(ea[i, E["centroid"]] - eb[j, E["centroid"]], axis=1) <= tol.delta)


def with_changes(
    original: Part, updated: Part, found: Matches, alignment: Alignment, delta: float | None = None
) -> Matches:
    """``found`` with every match's ``change`` set (see the module); ``updated`` is the part
    as matched (put back by the alignment's inverse when one was applied)."""
    tol = Tolerances.for_pair(original, updated, delta)
    placed: Change = "moved" if alignment.applied else "unchanged"
    out = Matches(method=found.method, threshold=found.threshold, alignment=found.alignment)
    for kind in KINDS:
        rows = list(found.of(kind))
        test = [k for k, m in enumerate(rows) if m.change is None and m.source not in SAME_BY_CONSTRUCTION]
        i = np.array([rows[k].original for k in test], dtype=np.int64)
        j = np.array([rows[k].updated for k in test], dtype=np.int64)
        same = dict(zip(test, _coincide(kind, original, updated, i, j, tol).tolist()))
        setattr(out, kind, [_classified(m, same.get(k), placed) for k, m in enumerate(rows)])
    return out


def _classified(m: Match, same: bool | None, placed: Change) -> Match:
    if m.change is not None:
        return m
    if same is None:  # coincides by construction
        how = SAME_BY_CONSTRUCTION[m.source]
        return replace(m, change=placed if how == "placed" else "moved")
    return replace(m, change=placed if same else "modified")
