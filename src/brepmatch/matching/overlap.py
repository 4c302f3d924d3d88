"""Overlap matching: after exact matching, faces on the same surface that overlap by at least
80 % of the smaller face's area, edges on the same curve overlapping by 80 % of the shorter
length, then vertices that coincide.

Candidates come from hashing surface and curve parameters (a shifted-grid search on a
parameter vector per type), so kernel overlap tests run only on pairs already known to share
a surface: there is no O(n²) kernel work. Scores are the overlap ratios.
"""

from __future__ import annotations

from collections import Counter
from typing import TYPE_CHECKING

import numpy as np

from brepmatch.features import layout, surfaces
from brepmatch.kernel.geometry import common_area
from brepmatch.matching.exact import F, Tolerances, _greedy_one_to_one, exact_match
from brepmatch.matching.grid import grid_pairs
from brepmatch.matching.result import Match, Matches

if TYPE_CHECKING:
    from brepmatch.loading.part import Part

E, V = layout.EDGE, layout.VERTEX
MIN_OVERLAP = 0.8


def _surface_keys(part: Part, tol: Tolerances) -> tuple[np.ndarray, np.ndarray]:
    """(F, 8) parameter vectors in mm (directions scaled by the part size) and surface codes.

    Same surface <=> vectors within δ: plane (normal·s, offset), cylinder (axis·s, axis point
    nearest the origin, radius), cone (axis·s, apex, angle·s), sphere (centre, radius), torus
    (axis·s, centre, radii). ``s`` turns the angular tolerance into δ.
    """
    f = part.features.face
    code = part.features.surfaces.code
    s = tol.delta / tol.angle
    axis, origin = f[:, F["axis"]], f[:, F["origin"]]
    # re-reference points to the origin so both parts use one convention
    along = np.einsum("ki,ki->k", origin, axis)
    foot = origin - along[:, None] * axis
    key = np.zeros((len(code), 8))
    m = code == surfaces.PLANE
    key[m, :3] = axis[m] * s
    key[m, 3] = along[m]
    m = code == surfaces.CYLINDER
    key[m, :3] = axis[m] * s
    key[m, 3:6] = foot[m]
    key[m, 6] = f[m, F["radius"]][:, 0]
    m = (code == surfaces.CONE) | (code == surfaces.SPHERE) | (code == surfaces.TORUS)
    key[m, :3] = np.where((code[m] == surfaces.SPHERE)[:, None], 0.0, axis[m] * s)
    key[m, 3:6] = origin[m]
    key[m, 6:8] = f[m, F["radius"]]
    key[code == surfaces.CONE, 6] = f[code == surfaces.CONE, F["angle"]][:, 0] * s
    return key, code


def _same_surface_pairs(a: Part, b: Part, tol: Tolerances, fa_idx: np.ndarray, fb_idx: np.ndarray) -> np.ndarray:
    ka, ca = _surface_keys(a, tol)
    kb, cb = _surface_keys(b, tol)
    out = []
    for code in range(surfaces.TORUS + 1):
        ia = fa_idx[ca[fa_idx] == code]
        ib = fb_idx[cb[fb_idx] == code]
        if len(ia) and len(ib):
            p = grid_pairs(ka[ia], kb[ib], 2 * tol.delta)
            out.append(np.stack([ia[p[:, 0]], ib[p[:, 1]]], axis=1))
    return np.concatenate(out) if out else np.zeros((0, 2), dtype=np.int64)


#: two faces on one surface "overlap at all" when they share this share of the smaller one's area
ANY_OVERLAP = 0.01

#: whether the kernel's common area is asked again with faces δ apart counted as on one surface
#: where it finds none at its own 1e-7 mm (tried: it keeps the seeds of a
#: part moved 1e-6 mm, but plain overlap then labels more `complete` val faces wrongly, 0.32
#: against 0.25 %, so it is off; ``benchmarks/overlap_fuzzy.py`` compares the two)
FUZZY = False


def match_faces(
    a: Part, b: Part, tol: Tolerances, done_a: set[int], done_b: set[int], unique: bool = False
) -> list[tuple[int, int, float]]:
    """(original, updated, overlap ratio) of free faces on one surface overlapping by
    :data:`MIN_OVERLAP` of the smaller one's area. ``unique``: only pairs of faces that overlap
    no other free face at all (no split piece, no merged neighbour competes)."""
    free_a = np.array(sorted(set(range(a.graph.n_faces)) - done_a), dtype=np.int64)
    free_b = np.array(sorted(set(range(b.graph.n_faces)) - done_b), dtype=np.int64)
    cand = _same_surface_pairs(a, b, tol, free_a, free_b)
    area_a = a.features.face[:, F["area"]][:, 0]
    area_b = b.features.face[:, F["area"]][:, 0]
    box_a, box_b = a.features.face[:, F["bbox"]], b.features.face[:, F["bbox"]]
    scored, touching = [], []
    for i, j in cand:
        lo = np.maximum(box_a[i, :3], box_b[j, :3]) - tol.delta
        hi = np.minimum(box_a[i, 3:], box_b[j, 3:]) + tol.delta
        if np.any(lo > hi):  # boxes apart: no overlap, no kernel call
            continue
        small = min(area_a[i], area_b[j])
        if small <= 0:
            continue
        ratio = common_area(a.index.faces[i], b.index.faces[j], tol.delta if FUZZY else 0.0) / small
        if ratio >= MIN_OVERLAP:
            scored.append((int(i), int(j), float(min(ratio, 1.0))))
        if ratio >= ANY_OVERLAP:
            touching.append((int(i), int(j)))
    if not unique:
        return scored
    na = Counter(i for i, _ in touching)
    nb = Counter(j for _, j in touching)
    return [(i, j, r) for i, j, r in scored if na[i] == 1 and nb[j] == 1]


def _curve_overlap(a: Part, b: Part, i: int, j: int, tol: Tolerances) -> float:
    """Shared length / shorter length for two edges on one curve, from their samples."""
    sa = a.features.edge_samples[i, :, :3].astype(float)
    sb = b.features.edge_samples[j, :, :3].astype(float)
    la, lb = a.features.edge[i, E["length"]][0], b.features.edge[j, E["length"]][0]
    if min(la, lb) <= 0:
        return 0.0
    # densify the shorter edge and count the share of it lying on the other's polyline
    short, long_ = (sa, sb) if la <= lb else (sb, sa)
    t = np.linspace(0, 1, 4 * len(short) - 3)
    seg = np.linspace(0, len(short) - 1, len(t))
    k = np.minimum(seg.astype(int), len(short) - 2)
    w = (seg - k)[:, None]
    dense = short[k] * (1 - w) + short[k + 1] * w
    p0, p1 = long_[:-1], long_[1:]
    d = p1 - p0
    L2 = np.maximum(np.einsum("ij,ij->i", d, d), 1e-300)
    u = np.clip(np.einsum("mij,ij->mi", dense[:, None, :] - p0[None], d) / L2, 0, 1)
    foot = p0[None] + u[..., None] * d[None]
    dist = np.linalg.norm(dense[:, None, :] - foot, axis=-1).min(axis=1)
    sag = max(tol.delta, 0.02 * max(la, lb) / len(long_))  # chord error of the polylines
    return float(np.mean(dist <= sag + tol.delta))


def match_edges(a: Part, b: Part, tol: Tolerances, done_a: set[int], done_b: set[int]) -> list[tuple[int, int, float]]:
    ea, eb = a.features.edge, b.features.edge
    ca, cb = a.features.edges.curves.code, b.features.edges.curves.code
    free_a = np.array(sorted(set(range(a.graph.n_edges)) - done_a), dtype=np.int64)
    free_b = np.array(sorted(set(range(b.graph.n_edges)) - done_b), dtype=np.int64)
    s = tol.delta / tol.angle
    scored = []
    for code in np.unique(ca[free_a]) if len(free_a) else []:
        ia = free_a[(ca[free_a] == code) & ~a.graph.edge_degenerate[free_a]]
        ib = free_b[(cb[free_b] == code) & ~b.graph.edge_degenerate[free_b]]
        if not len(ia) or not len(ib):
            continue
        if code in (surfaces.LINE, surfaces.CIRCLE, surfaces.ELLIPSE):

            def key(e: np.ndarray, idx: np.ndarray, code: int = code) -> np.ndarray:
                ax, og = e[idx][:, E["axis"]], e[idx][:, E["origin"]]
                if code == surfaces.LINE:
                    og = og - np.einsum("ki,ki->k", og, ax)[:, None] * ax  # foot from the origin
                return np.concatenate([ax * s, og, e[idx][:, E["radius"]]], axis=1)

            p = grid_pairs(key(ea, ia), key(eb, ib), 2 * tol.delta)
        else:  # free-form: candidates by box overlap of nearby centroids
            size = max(a.size(), 1e-9)
            p = grid_pairs(ea[ia][:, E["centroid"]], eb[ib][:, E["centroid"]], 0.05 * size)
        for x, y in p:
            i, j = int(ia[x]), int(ib[y])
            r = _curve_overlap(a, b, i, j, tol)
            if r >= MIN_OVERLAP:
                scored.append((i, j, r))
    return scored


def _one_to_one(scored: list[tuple[int, int, float]]) -> list[tuple[int, int, float]]:
    if not scored:
        return []
    pairs = np.array([(i, j) for i, j, _ in scored], dtype=np.int64)
    score = np.array([r for _, _, r in scored])
    keep = _greedy_one_to_one(pairs, -score)
    best = {(i, j): r for i, j, r in scored}
    return [(int(i), int(j), best[(int(i), int(j))]) for i, j in keep]


def unique_face_overlaps(original: Part, updated: Part, delta: float | None = None) -> Matches:
    """Exact matches, then the faces that overlap one free face of the other part and no other:
    the overlap matches that no split piece or merged neighbour contests (the learned matcher's
    seeds by default)."""
    tol = Tolerances.for_pair(original, updated, delta)
    out = exact_match(original, updated, delta)
    out.method = "overlap"
    done_a, done_b = {m.original for m in out.faces}, {m.updated for m in out.faces}
    for i, j, r in match_faces(original, updated, tol, done_a, done_b, unique=True):
        out.faces.append(Match(i, j, r, "overlap"))
    return out


def overlap_match(original: Part, updated: Part, delta: float | None = None, base: Matches | None = None) -> Matches:
    """Exact matches (or ``base``), then overlapping faces and edges, then coincident vertices."""
    tol = Tolerances.for_pair(original, updated, delta)
    out = base if base is not None else exact_match(original, updated, delta)
    out = Matches(faces=list(out.faces), edges=list(out.edges), vertices=list(out.vertices), method="overlap")
    for kind, fn in (("faces", match_faces), ("edges", match_edges)):
        done_a = {m.original for m in out.of(kind)}
        done_b = {m.updated for m in out.of(kind)}
        for i, j, r in _one_to_one(fn(original, updated, tol, done_a, done_b)):
            out.of(kind).append(Match(i, j, r, "overlap"))
    done_a = {m.original for m in out.vertices}
    done_b = {m.updated for m in out.vertices}
    pa, pb = original.features.vertex[:, V["point"]], updated.features.vertex[:, V["point"]]
    cand = grid_pairs(pa, pb, tol.delta)
    cand = np.array([(i, j) for i, j in cand if i not in done_a and j not in done_b], dtype=np.int64).reshape(-1, 2)
    if len(cand):
        cost = np.linalg.norm(pa[cand[:, 0]] - pb[cand[:, 1]], axis=1)
        for i, j in _greedy_one_to_one(cand, cost):
            out.vertices.append(Match(int(i), int(j), 1.0, "overlap"))
    return out
