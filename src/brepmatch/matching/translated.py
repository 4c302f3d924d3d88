from __future__ import annotations

from dataclasses import dataclass, replace
from typing import TYPE_CHECKING, NamedTuple

import numpy as np

from brepmatch.features import layout
from brepmatch.features.frame import Frame
from brepmatch.matching.exact import Placed, Tolerances, match_edges, match_faces, match_vertices
from brepmatch.matching.grid import grid_pairs
from brepmatch.matching.result import Match, Matches
from brepmatch.vocabulary import KINDS, Kind

if TYPE_CHECKING:
    from brepmatch.features.compute import Features
    from brepmatch.kernel.topology import ShapeIndex
    from brepmatch.loading.graph import EntityGraph
    from brepmatch.loading.part import Part

F = layout.FACE
MIN_SUPPORT = 3
RIVAL_SHARE = 0.5
VOTE_CELL = 100.0  # in δ
SIZE_RTOL = 1e-4
#: more look-alike face pairs than this (thousands of identical faces) and no translation is voted
MAX_LOOKALIKES = 1_000_000


@dataclass
class _Moved:
    """A part seen moved (features only; kernel handles are the part's own, unmoved)."""

    graph: EntityGraph
    features: Features
    index: ShapeIndex


def moved(part: Part, t: np.ndarray) -> _Moved:
    """``part`` with every position feature moved by ``t`` (mm); sizes and directions kept."""
    fr = Frame(centre=-np.asarray(t, dtype=float), scale=1.0)
    f = part.features
    samples = f.edge_samples.copy()
    samples[..., :3] += t
    feats = replace(
        f,
        face=fr.matrix(f.face, layout.FACE),
        edge=fr.matrix(f.edge, layout.EDGE),
        loop=fr.matrix(f.loop, layout.LOOP),
        vertex=fr.matrix(f.vertex, layout.VERTEX),
        face_grid=fr.grid(f.face_grid),
        edge_samples=samples,
        ref=f.ref + t,
    )
    return _Moved(part.graph, feats, part.index)


def _unused(pairs: np.ndarray, used_a: set[int], used_b: set[int]) -> np.ndarray:
    """The rows of ``pairs`` (k, 2) that touch no used index on either side."""
    keep = [int(x) not in used_a and int(y) not in used_b for x, y in pairs]
    return pairs[np.asarray(keep, dtype=bool)].reshape(-1, 2)


def _free(n: int, used: set[int]) -> np.ndarray:
    mask = np.ones(n, dtype=bool)
    mask[list(used)] = False
    return mask


class Vote(NamedTuple):
    """The translation the unsettled look-alike faces agree on (None when too few vote for one),
    how many distinct updated faces vote for it, and the most for any cell not next to it."""

    translation: np.ndarray | None  # (3,) mm
    support: int
    rival: int


def vote_translation(
    original: Placed, updated: Placed, free_a: np.ndarray, free_b: np.ndarray, tol: Tolerances
) -> Vote:
    """(t, support, rival support): the translation the unsettled look-alike faces agree on
    (None when fewer than ``MIN_SUPPORT`` vote for one), the number of distinct updated faces
    voting for it and the most for any cell not next to it."""
    fa, fb = original.features.face, updated.features.face
    ia, ib = np.flatnonzero(free_a), np.flatnonzero(free_b)
    if len(ia) == 0 or len(ib) == 0:
        return Vote(None, 0, 0)

    def size(fm: np.ndarray, idx: np.ndarray) -> np.ndarray:
        return np.log(np.maximum(np.c_[fm[idx, F["area"]][:, 0], fm[idx, F["perimeter"]][:, 0]], 1e-30))

    cand = grid_pairs(size(fa, ia), size(fb, ib), SIZE_RTOL)
    if len(cand) == 0 or len(cand) > MAX_LOOKALIKES:
        return Vote(None, 0, 0)
    i, j = ia[cand[:, 0]], ib[cand[:, 1]]
    sa, sb = original.features.surfaces.code, updated.features.surfaces.code
    ok = (sa[i] == sb[j]) & (fa[i, F["loops"]] == fb[j, F["loops"]])[:, 0]
    ok &= (fa[i, F["coedges"]] == fb[j, F["coedges"]])[:, 0]
    i, j = i[ok], j[ok]
    d = fb[j, F["centroid"]] - fa[i, F["centroid"]]
    moving = np.linalg.norm(d, axis=1) > tol.delta
    i, j, d = i[moving], j[moving], d[moving]
    if len(d) == 0:
        return Vote(None, 0, 0)
    side = VOTE_CELL * tol.delta
    cell = np.floor(d / side).astype(np.int64)
    keys, inv = np.unique(cell, axis=0, return_inverse=True)
    inv = inv.reshape(-1)
    voters = np.unique(np.c_[inv, j], axis=0)  # each updated face votes once per cell
    support = np.bincount(voters[:, 0], minlength=len(keys))
    best = int(np.argmax(support))
    near = np.abs(keys - keys[best]).max(axis=1) <= 1  # the cell and its neighbours (a vote on a wall)
    pooled = near[inv]
    n_best = len(np.unique(j[pooled]))
    rival = int(support[~near].max()) if (~near).any() else 0
    if n_best < MIN_SUPPORT:
        return Vote(None, n_best, rival)
    return Vote(d[pooled].mean(axis=0), n_best, rival)


def translated_match(original: Part, updated: Part, base: Matches, delta: float | None = None) -> Matches:
    """Matches (source ``translated``, score 1.0) of unsettled entities that coincide after
    moving the original by the one translation the unsettled faces agree on; empty when there
    is none or it is ambiguous. Disjoint from ``base`` on both sides."""
    tol = Tolerances.for_pair(original, updated, delta)
    used_a = {k: {m.original for m in base.of(k)} for k in KINDS}
    used_b = {k: {m.updated for m in base.of(k)} for k in KINDS}
    t, n, rival = vote_translation(
        original,
        updated,
        _free(original.counts()["faces"], used_a["faces"]),
        _free(updated.counts()["faces"], used_b["faces"]),
        tol,
    )
    if t is None or rival > RIVAL_SHARE * n:
        return Matches(method="translated", threshold=None)
    return confirmed_under(original, updated, base, t, tol)


def confirmed_under(original: Part, updated: Part, base: Matches, t: np.ndarray, tol: Tolerances) -> Matches:
    """Matches (source ``translated``) of the entities ``base`` leaves free on both sides that
    coincide exactly once the original is moved by ``t`` (mm)."""
    used_a = {k: {m.original for m in base.of(k)} for k in KINDS}
    used_b = {k: {m.updated for m in base.of(k)} for k in KINDS}
    a = moved(original, t)
    pairs: dict[Kind, np.ndarray] = {"vertices": match_vertices(a, updated, tol), "edges": match_edges(a, updated, tol)}
    pairs = {k: _unused(p, used_a[k], used_b[k]) for k, p in pairs.items()}
    # every boundary edge of a face must itself be a free edge matched under t (a face with an
    # edge that stayed put did not move rigidly)
    faces = match_faces(a, updated, tol, pairs["edges"], shift=t)
    pairs["faces"] = _unused(faces, used_a["faces"], used_b["faces"])
    out = Matches(method="translated", threshold=None)
    for k in KINDS:
        setattr(out, k, [Match(int(x), int(y), 1.0, "translated") for x, y in pairs[k].tolist()])
    return out
