"""Registration: the rigid motion that carries the original part onto the updated one.

Another system may hand a part back turned and moved. Every matcher compares positions, so the
original is first moved into the updated part's frame, when a motion explains the pair clearly
better than none:

1. look-alike pairs of faces, and of edges, by descriptors that do not depend on the frame:
   surface or curve type, loop and coedge counts, area, perimeter, length and radii within a
   relative ``SIZE_RTOL``, principal second moments of area within ``MOMENT_RTOL``;
2. RANSAC over triples of look-alike pairs whose centroid triangles are congruent: the Kabsch
   fit of each triple is a motion, scored by the look-alike pairs it lands within ``FIT_TOL``
   of the parts' size (axes and normals agreeing);
3. the best motions are refined by Kabsch fits on their inlier centroids and the vertices
   they bring within the same tolerance, and merged when they are the same motion.

A face or edge is *explained* by a motion when its look-alike lands on it. The best motion is
used only when it explains at least ``MIN_EXPLAINED`` entities (or all that have a look-alike)
and ``CLEAR_GAIN`` times what the identity explains. When another motion with another rotation
explains ``AMBIGUOUS_SHARE`` of its entities or more (a symmetric part), none is used and the
candidates are reported, unless the best explains ``MIN_SURPLUS`` entities or more that the
other cannot and next to none the other alone explains (a symmetric part edited on one side:
what is unchanged there decides). So too when the look-alikes' centroids all lie on one line (a
part turned about its axis). The same rotation with another translation is not a rival: it is a
region moved by a stretch or a moved feature; when it explains ``REGION_SHARE`` of the best or
more among entities the best does not explain, it is reported as a region, and matching takes it
up under its own translation. Deterministic (fixed seed).
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import TYPE_CHECKING, NamedTuple

import numpy as np

from brepmatch.features import layout
from brepmatch.matching.alignment import Alignment, Candidate, rotation_angle_deg
from brepmatch.matching.grid import grid_pairs
from brepmatch.matching.shape_fit import Fit, shape_fits, turned_apart

if TYPE_CHECKING:
    from brepmatch.loading.part import Part

F = layout.FACE
SIZE_RTOL = 1e-3
MOMENT_RTOL = 1e-2
#: entities with more look-alikes than this in their own part are left out
MAX_GROUP = 24
FIT_TOL = 1e-3  # of the box diagonal of the larger part
#: fewer entities explained may be a chance coincidence of a few look-alikes (three equal
#: edges in a congruent triangle): a wrong motion is worse than none
MIN_EXPLAINED = 8
#: a whole-shape fit (:func:`by_shape`) must lay this share of the original's surface on the
#: updated one, and this much more than the parts as they lie
SHAPE_MIN = 0.3
SHAPE_GAIN = 0.25
CLEAR_GAIN = 5.0
AMBIGUOUS_SHARE = 0.8
#: ... unless the best explains at least this many entities the other cannot, and at least
#: SURPLUS_RATIO times as many as the other explains that it cannot
MIN_SURPLUS = 3
SURPLUS_RATIO = 4
#: motions closer than this (degrees, and FIT_TOL at the part's centre) are one motion
SAME_ANGLE_DEG = 0.5
SAMPLES = 1000
#: guided triples (:func:`_guided`): first pairs tried, triples drawn per first pair, and the
#: pairs they are drawn from
GUIDED_FIRST = 200
GUIDED_PER = 5
GUIDED_POOL = 2000
GUIDED_UNLESS = 0.9
#: hypotheses are first scored on at most this many look-alike pairs
SCORED = 1000
#: unit factors looked for when nothing else explains a pair (updated / original: inch, foot,
#: cm, m and their inverses against mm), allowed UNIT_SLACK apart in overall size (edits)
UNIT_FACTORS = (25.4, 1 / 25.4, 304.8, 1 / 304.8, 10.0, 0.1, 1000.0, 0.001)
UNIT_SLACK = 1.25
#: a motion with the best one's rotation and another translation that explains this share of
#: what the best explains is a region moved rigidly (the far side of a stretch): reported in
#: ``Alignment.regions`` and matched under its translation too
REGION_SHARE = 0.25
#: at most this many distinct motions are refined, each scoring at least RAW_SHARE of the best
REFINED = 8
RAW_SHARE = 0.5
#: RANSAC rounds, each on the look-alikes the motions found so far do not explain
ROUNDS = 3
#: the identity explaining this share of the updated entities' look-alikes ends the search early
IN_PLACE_SHARE = 0.5
AXIS_COS = float(np.cos(np.radians(1.0)))


@dataclass(frozen=True)
class Looks:
    """Look-alike pairs (k, 2) of entities (faces, then edges offset by the face count) and what
    registration needs of the two parts (mm)."""

    pairs: np.ndarray
    ca: np.ndarray  # (Fa + Ea, 3) face and edge centroids of the original
    cb: np.ndarray
    axa: np.ndarray  # (Fa + Ea, 3) unit axes (zero where an entity has none)
    axb: np.ndarray
    va: np.ndarray  # (Va, 3) vertex positions
    vb: np.ndarray
    tol: float  # mm


class Rigid(NamedTuple):
    """A rigid motion x' = rotation @ x + translation (mm)."""

    rotation: np.ndarray  # (3, 3)
    translation: np.ndarray  # (3,)


class Described(NamedTuple):
    """Frame-free descriptors of a part's faces then edges, and where each lies."""

    sizes: np.ndarray  # (N, 2) log area and perimeter; edges: log length twice
    counts: np.ndarray  # (N, 3) surface code, loops, coedges; edges: 100 + curve code, closed, 0
    moments: np.ndarray  # (N, 3) principal second moments of area (0 for edges)
    radii: np.ndarray  # (N, 2)
    points: np.ndarray  # (N, 3) centroids, mm
    axes: np.ndarray  # (N, 3)


def describe(part: Part, side: int) -> Described:
    """The part's faces and edges described for look-alike search; degenerate edges get counts
    that never equal the other ``side``'s (0 original, 1 updated)."""
    fm, em = part.features.face, part.features.edge
    E = layout.EDGE
    f_sizes = np.log(np.maximum(np.c_[fm[:, F["area"]][:, 0], fm[:, F["perimeter"]][:, 0]], 1e-30))
    length = np.log(np.maximum(em[:, E["length"]][:, 0], 1e-30))
    code = part.features.edges.curves.code
    e_counts = np.c_[100 + code, em[:, E["closed"]][:, 0], np.zeros(len(em))]
    e_counts[part.graph.edge_degenerate] = -1 - side
    e_axes = np.where((code <= 2)[:, None], em[:, E["axis"]], 0.0)
    return Described(
        np.r_[f_sizes, np.c_[length, length]],
        np.r_[np.c_[part.features.surfaces.code, fm[:, F["loops"]][:, 0], fm[:, F["coedges"]][:, 0]], e_counts],
        np.r_[np.linalg.eigvalsh(part.features.surfaces.inertia), np.zeros((len(em), 3))],
        np.r_[fm[:, F["radius"]], em[:, E["radius"]]],
        np.r_[fm[:, F["centroid"]], em[:, E["centroid"]]],
        np.r_[_axes(part), e_axes],
    )


def _distinctive(d: Described) -> np.ndarray:
    """Indices of the entities with fewer than ``MAX_GROUP`` look-alikes in their own part (by
    descriptors rounded to ``SIZE_RTOL``): hundreds of equal edges carry no information about
    the motion, and their look-alike pairs would cost quadratic time."""
    key = np.c_[np.floor(d.sizes / SIZE_RTOL), d.counts].astype(np.int64)
    _, inv, count = np.unique(key, axis=0, return_inverse=True, return_counts=True)
    return np.flatnonzero(count[inv.reshape(-1)] <= MAX_GROUP)


def scaled(d: Described, s: float, faces: int) -> Described:
    """Descriptors of the part scaled by ``s`` about the origin (``faces``: how many rows are faces)."""
    sizes = d.sizes + np.log(s)
    sizes[:faces, 0] += np.log(s)  # areas go with s²
    return d._replace(sizes=sizes, moments=d.moments * s**4, radii=d.radii * s, points=d.points * s)


def look_alikes(original: Part, updated: Part, scale: float = 1.0) -> Looks:
    """Every pair of faces, and of edges, (original, updated) that could be the same entity
    moved rigidly (the original first scaled by ``scale`` about the origin)."""
    a, b = describe(original, 0), describe(updated, 1)
    if scale != 1.0:
        a = scaled(a, scale, original.counts()["faces"])
    keep_a, keep_b = _distinctive(a), _distinctive(b)
    cand = grid_pairs(a.sizes[keep_a], b.sizes[keep_b], SIZE_RTOL)
    cand = np.c_[keep_a[cand[:, 0]], keep_b[cand[:, 1]]].astype(np.int64).reshape(-1, 2)
    i, j = cand[:, 0], cand[:, 1]
    ok = (a.counts[i] == b.counts[j]).all(axis=1)
    big = np.maximum(np.abs(a.moments[i]).max(axis=1), np.abs(b.moments[j]).max(axis=1))
    ok &= (np.abs(a.moments[i] - b.moments[j]) <= MOMENT_RTOL * big[:, None] + 1e-12).all(axis=1)
    ok &= (np.abs(a.radii[i] - b.radii[j]) <= SIZE_RTOL * np.maximum(np.abs(a.radii[i]), 1e-9)).all(axis=1)
    size = max(original.size() * scale, updated.size(), 1e-9)
    vp = layout.VERTEX["point"]
    return Looks(
        cand[ok],
        a.points,
        b.points,
        a.axes,
        b.axes,
        original.features.vertex[:, vp] * scale,
        updated.features.vertex[:, vp],
        FIT_TOL * size,
    )


def _axes(part: Part) -> np.ndarray:
    """Unit plane normals / axes of revolution; zero for free-form faces and spheres."""
    code = part.features.surfaces.code
    ax = part.features.face[:, F["axis"]].copy()
    ax[(code > 4) | (code == 3)] = 0.0
    return ax


def kabsch(p: np.ndarray, q: np.ndarray) -> Rigid:
    """Least-squares rotations R (…, 3, 3) and translations t (…, 3) with R p + t ≈ q, for
    point sets p, q (…, n, 3) in corresponding order (n ≥ 3, not all on one line)."""
    cp, cq = p.mean(axis=-2, keepdims=True), q.mean(axis=-2, keepdims=True)
    h = np.swapaxes(p - cp, -1, -2) @ (q - cq)
    u, _, vt = np.linalg.svd(h)
    d = np.sign(np.linalg.det(np.swapaxes(vt, -1, -2) @ np.swapaxes(u, -1, -2)))
    fix = np.ones(u.shape[:-1])
    fix[..., -1] = np.where(d == 0, 1.0, d)
    r = np.swapaxes(vt, -1, -2) @ (fix[..., :, None] * np.swapaxes(u, -1, -2))
    t = cq[..., 0, :] - np.einsum("...ij,...j->...i", r, cp[..., 0, :])
    return Rigid(r, t)


def _hypotheses(lk: Looks, rng: np.random.Generator, guided: bool = True) -> tuple[np.ndarray, np.ndarray]:
    """Motions (R (h, 3, 3), t (h, 3)) fitted to random congruent, spread-out triples, and (with
    ``guided``) to the guided ones of :func:`_guided`."""
    k = len(lk.pairs)
    if k < 3:
        return np.zeros((0, 3, 3)), np.zeros((0, 3))
    i, j = lk.pairs[:, 0], lk.pairs[:, 1]
    w = 1.0 / (np.bincount(i)[i] * np.bincount(j)[j])
    half = SAMPLES // 2
    pick = np.concatenate([rng.choice(k, size=(half, 3), p=w / w.sum()), rng.integers(0, k, size=(half, 3))])
    r1, t1 = _fitted(lk, pick)
    if not guided:
        return r1, t1
    r2, t2 = _guided(lk, rng)
    return np.concatenate([r1, r2]), np.concatenate([t1, t2])


def _guided(lk: Looks, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """Motions fitted to triples built for agreement: for up to ``GUIDED_FIRST`` first pairs,
    up to ``GUIDED_PER`` second and third pairs drawn among those whose distances to the first
    agree in both parts within 2 tolerances (all drawn from at most ``GUIDED_POOL`` pairs; the
    triangle's third side is checked by the fit). Random triples rarely hit a
    motion only a few of many look-alike pairs support (a bolt circle's flip and the true pose
    are then found alike, so the one is seen as the other's rival)."""
    k = len(lk.pairs)
    if k < 3:
        return np.zeros((0, 3, 3)), np.zeros((0, 3))
    pool = np.arange(k) if k <= GUIDED_POOL else np.sort(rng.choice(k, GUIDED_POOL, replace=False))
    firsts = pool if len(pool) <= GUIDED_FIRST else np.sort(rng.choice(pool, GUIDED_FIRST, replace=False))
    pa, pb = lk.ca[lk.pairs[pool, 0]], lk.cb[lk.pairs[pool, 1]]
    fa, fb = lk.ca[lk.pairs[firsts, 0]], lk.cb[lk.pairs[firsts, 1]]
    da = np.sqrt(np.maximum(((fa[:, None, :] - pa[None]) ** 2).sum(axis=2), 0.0))
    db = np.sqrt(np.maximum(((fb[:, None, :] - pb[None]) ** 2).sum(axis=2), 0.0))
    fits = (np.abs(da - db) <= 2 * lk.tol) & (da > 10 * lk.tol)
    triples = []
    for row, first in enumerate(firsts):
        near = pool[np.flatnonzero(fits[row])]
        if len(near) < 2:
            continue
        two = near[rng.integers(0, len(near), size=(GUIDED_PER, 2))]
        two = two[two[:, 0] != two[:, 1]]
        triples.append(np.c_[np.full(len(two), first), two])
    if not triples:
        return np.zeros((0, 3, 3)), np.zeros((0, 3))
    pick = np.concatenate(triples)
    return _fitted(lk, pick)


def _fitted(lk: Looks, pick: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Kabsch motions of the look-alike triples ``pick`` (s, 3) that are distinct, congruent
    within 2 tolerances and spread out (not on one line)."""
    i, j = lk.pairs[:, 0], lk.pairs[:, 1]
    pi, pj = i[pick], j[pick]
    distinct = (pi[:, 0] != pi[:, 1]) & (pi[:, 1] != pi[:, 2]) & (pi[:, 0] != pi[:, 2])
    distinct &= (pj[:, 0] != pj[:, 1]) & (pj[:, 1] != pj[:, 2]) & (pj[:, 0] != pj[:, 2])
    p, q = lk.ca[pi], lk.cb[pj]  # (s, 3, 3)
    sides = lambda x: np.linalg.norm(x - np.roll(x, 1, axis=1), axis=2)  # noqa: E731
    ok = distinct & (np.abs(sides(p) - sides(q)).max(axis=1) <= 2 * lk.tol)
    spread = np.linalg.svd(p - p.mean(axis=1, keepdims=True), compute_uv=False)[:, 1]
    ok &= spread > 10 * lk.tol
    if not ok.any():
        return np.zeros((0, 3, 3)), np.zeros((0, 3))
    return kabsch(p[ok], q[ok])


def _lands(lk: Looks, r: np.ndarray, t: np.ndarray, rows: np.ndarray, slack: float = 1.0) -> np.ndarray:
    """Which look-alike pairs ``rows`` motion (r, t) lands within ``slack`` tolerances,
    directions agreeing."""
    i, j = lk.pairs[rows, 0], lk.pairs[rows, 1]
    d = np.linalg.norm(lk.ca[i] @ r.T + t - lk.cb[j], axis=1)
    ax = np.abs(np.einsum("ki,ki->k", lk.axa[i] @ r.T, lk.axb[j]))
    has_axis = np.linalg.norm(lk.axa[i], axis=1) > 0.5
    return (d <= slack * lk.tol) & (~has_axis | (ax >= AXIS_COS))


def _scores(lk: Looks, r: np.ndarray, t: np.ndarray, rows: np.ndarray, chunk: int = 128) -> np.ndarray:
    """Per motion, how many of the look-alike pairs ``rows`` it lands (vectorised :func:`_lands`)."""
    i, j = lk.pairs[rows, 0], lk.pairs[rows, 1]
    pa, pb, aa, ab = lk.ca[i], lk.cb[j], lk.axa[i], lk.axb[j]
    has_axis = np.linalg.norm(aa, axis=1) > 0.5
    out = np.zeros(len(r), dtype=np.int64)
    for s in range(0, len(r), chunk):
        rc, tc = r[s : s + chunk], t[s : s + chunk]
        rt = np.swapaxes(rc, 1, 2)
        d = np.linalg.norm(pa[None] @ rt + tc[:, None, :] - pb[None], axis=2)
        ax = np.abs(((aa[None] @ rt) * ab[None]).sum(axis=2))
        out[s : s + chunk] = ((d <= lk.tol) & (~has_axis[None] | (ax >= AXIS_COS))).sum(axis=1)
    return out


def explained(lk: Looks, r: np.ndarray, t: np.ndarray) -> int:
    """Updated faces whose look-alike the motion lands on them (one-to-one count)."""
    hit = lk.pairs[_lands(lk, r, t, np.arange(len(lk.pairs)))]
    return int(min(len(np.unique(hit[:, 0])), len(np.unique(hit[:, 1])))) if len(hit) else 0


def explained_faces(lk: Looks, m: np.ndarray) -> set[int]:
    """The updated faces motion ``m`` (4×4) lands a look-alike on."""
    hit = lk.pairs[_lands(lk, m[:3, :3], m[:3, 3], np.arange(len(lk.pairs)))]
    return set(hit[:, 1].tolist())


def is_rival(lk: Looks, best: Candidate, other: Candidate) -> bool:
    """Does ``other`` (another rotation) explain the pair about as well as ``best``? Not when it
    explains clearly fewer faces, nor when ``best`` explains at least ``MIN_SURPLUS`` faces it
    cannot while it explains next to none that ``best`` cannot: a symmetric part edited on one
    side, where the unchanged faces of the edited side tell the motions apart."""
    if other.explained < AMBIGUOUS_SHARE * best.explained:
        return False
    if rotation_angle_deg(best.matrix[:3, :3].T @ other.matrix[:3, :3]) <= SAME_ANGLE_DEG:
        return False  # the same rotation, another translation: a stretched or moved region
    eb, eo = explained_faces(lk, best.matrix), explained_faces(lk, other.matrix)
    surplus, deficit = len(eb - eo), len(eo - eb)
    return not (surplus >= MIN_SURPLUS and deficit * SURPLUS_RATIO <= surplus)


def _nearest_first(pairs: np.ndarray, dist: np.ndarray, tol: float) -> np.ndarray:
    """The rows of ``pairs`` (k, 2) within ``tol``, made one-to-one nearest first."""
    order = np.flatnonzero(dist <= tol)
    order = order[np.argsort(dist[order], kind="stable")]
    _, first = np.unique(pairs[order, 0], return_index=True)
    kept = order[first]
    _, first = np.unique(pairs[kept, 1], return_index=True)
    return pairs[kept[first]]


def refine(lk: Looks, r: np.ndarray, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Kabsch fits on the centroids and vertices the motion brings together, with the pairing
    distance shrinking from the tolerance to a hundredth of it (so a look-alike that moved a
    little does not pull the fit). Look-alike and vertex pairs are looked up once, within twice
    the tolerance (each fit moves the parts by less than that)."""
    vpairs = grid_pairs(lk.va @ r.T + t, lk.vb, 2 * lk.tol)
    near = np.flatnonzero(_lands(lk, r, t, np.arange(len(lk.pairs)), slack=2.0))
    for tol in (lk.tol, lk.tol, lk.tol / 10, lk.tol / 100):
        ents = lk.pairs[near[_lands(lk, r, t, near)]]
        ents = _nearest_first(ents, np.linalg.norm(lk.ca[ents[:, 0]] @ r.T + t - lk.cb[ents[:, 1]], axis=1), tol)
        verts = _nearest_first(vpairs, np.linalg.norm(lk.va[vpairs[:, 0]] @ r.T + t - lk.vb[vpairs[:, 1]], axis=1), tol)
        p = np.concatenate([lk.ca[ents[:, 0]], lk.va[verts[:, 0]]])
        q = np.concatenate([lk.cb[ents[:, 1]], lk.vb[verts[:, 1]]])
        if len(p) < 3 or np.linalg.svd(p - p.mean(axis=0), compute_uv=False)[1] <= 10 * lk.tol:
            break
        r, t = kabsch(p, q)
    return r, t


def _same_motion(a: Candidate, b: Candidate, centre: np.ndarray, tol: float) -> bool:
    ra, rb = a.matrix[:3, :3], b.matrix[:3, :3]
    if rotation_angle_deg(ra.T @ rb) > SAME_ANGLE_DEG:
        return False
    return bool(np.linalg.norm(ra @ centre + a.matrix[:3, 3] - rb @ centre - b.matrix[:3, 3]) <= tol)


def _matrix(r: np.ndarray, t: np.ndarray) -> np.ndarray:
    m = np.eye(4)
    m[:3, :3], m[:3, 3] = r, t
    return m


def _round(lk: Looks, rows: np.ndarray, found: list[Candidate], rng: np.random.Generator, guided: bool) -> None:
    """One RANSAC round on the look-alike pairs ``rows``: add its distinct refined motions
    (refined and counted on all pairs) to ``found``."""
    sub = replace(lk, pairs=lk.pairs[rows])
    r, t = _hypotheses(sub, rng, guided)
    if len(r) == 0:
        return
    scored = np.arange(len(rows)) if len(rows) <= SCORED else rng.choice(len(rows), SCORED, replace=False)
    score = _scores(sub, r, t, scored)
    centre = lk.ca.mean(axis=0)
    added = 0
    for h in np.argsort(-score, kind="stable"):
        if score[h] < max(RAW_SHARE * score.max(), 3):
            break
        cand = Candidate(_matrix(r[h], t[h]), 0)
        if any(_same_motion(cand, c, centre, lk.tol) for c in found):
            continue
        rr, tt = refine(lk, r[h], t[h])
        cand = Candidate(_matrix(rr, tt), explained(lk, rr, tt))
        if not any(_same_motion(cand, c, centre, lk.tol) for c in found):
            found.append(cand)
            added += 1
        if added >= REFINED:
            break


def best_motions(lk: Looks, seed: int = 0) -> list[Candidate]:
    """Distinct refined motions, most entities explained first: RANSAC rounds, each on the
    look-alike pairs no motion found so far lands (several rigidly moved regions, each found);
    guided triples (:func:`_guided`) join the first when its best motion explains less than
    ``GUIDED_UNLESS`` of what could be explained (a rival explaining ``AMBIGUOUS_SHARE`` of a
    motion that explains nearly everything explains most of the part too: random triples find
    it)."""
    rng = np.random.default_rng(seed)
    found: list[Candidate] = []
    rows = np.arange(len(lk.pairs))
    reachable = len(np.unique(lk.pairs[:, 1]))
    for k in range(ROUNDS):
        _round(lk, rows, found, rng, guided=False)
        if k == 0 and (not found or max(c.explained for c in found) < GUIDED_UNLESS * reachable):
            # the best leaves much unexplained (a rival pose may hide there): look for it on purpose
            _round(lk, rows, found, rng, guided=True)
        landed = np.zeros(len(lk.pairs), dtype=bool)
        for c in found:
            landed |= _lands(lk, c.matrix[:3, :3], c.matrix[:3, 3], np.arange(len(lk.pairs)))
        rows = np.flatnonzero(~landed)
        # another round only where enough is left for a region (REGION_SHARE of the best)
        if not found or len(np.unique(lk.pairs[rows, 1])) < max(3, REGION_SHARE * max(c.explained for c in found)):
            break
    return sorted(found, key=lambda c: -c.explained)


def _decide(lk: Looks, updated: Part) -> Alignment:
    """The alignment the look-alikes support (see the module); a plain identity when they
    support no motion (nothing lies in place is then ``identity_explained`` 0)."""
    n = updated.counts()["faces"] + updated.counts()["edges"]
    in_place = explained(lk, np.eye(3), np.zeros(3))
    reachable = len(np.unique(lk.pairs[:, 1])) if len(lk.pairs) else 0
    if in_place and in_place >= IN_PLACE_SHARE * reachable:
        return Alignment.identity(explained=in_place, identity_explained=in_place, entities=n)
    motions = best_motions(lk) if len(lk.pairs) >= 3 else []
    if not motions and in_place == 0 and len(lk.pairs) >= 3 and _on_one_line(lk):  # turned about its axis
        return Alignment.identity("ambiguous", explained=0, identity_explained=in_place, entities=n)
    if not motions or motions[0].explained < max(min(MIN_EXPLAINED, reachable), CLEAR_GAIN * in_place):
        return Alignment.identity(explained=in_place, identity_explained=in_place, entities=n)
    best = motions[0]
    rivals = [c for c in motions[1:] if is_rival(lk, best, c)]
    if rivals:
        return Alignment.identity(
            "ambiguous", explained=best.explained, candidates=(best, *rivals), identity_explained=in_place, entities=n
        )
    return Alignment(
        best.matrix,
        "found",
        explained=best.explained,
        regions=_regions(lk, motions),
        identity_explained=in_place,
        entities=n,
    )


def _regions(lk: Looks, motions: list[Candidate]) -> tuple[Candidate, ...]:
    """The motions after the best with its rotation that each explain ``REGION_SHARE`` of what
    the best explains among entities no earlier motion explains (a pattern shifted by its
    pitch explains mostly what the best already does: not a region)."""
    best = motions[0]
    taken = explained_faces(lk, best.matrix)
    out = []
    for c in motions[1:]:
        if rotation_angle_deg(best.matrix[:3, :3].T @ c.matrix[:3, :3]) > SAME_ANGLE_DEG:
            continue
        own = explained_faces(lk, c.matrix) - taken
        if len(own) >= REGION_SHARE * best.explained:
            out.append(c)
            taken |= own
    return tuple(out)


def _on_one_line(lk: Looks) -> bool:
    """Do the updated look-alikes' centroids all lie on one line (within 10 tolerances)?"""
    p = lk.cb[np.unique(lk.pairs[:, 1])]
    return len(p) < 3 or bool(np.linalg.svd(p - p.mean(axis=0), compute_uv=False)[1] <= 10 * lk.tol)


def unit_scale(original: Part, updated: Part) -> float | None:
    """The unit factor (updated / original: inch, foot, cm, m against mm) the parts' sizes
    (square roots of their total face areas) differ by, within ``UNIT_SLACK``; None when they
    are of one size or no factor fits."""
    area = lambda p: float(p.features.face[:, F["area"]].sum())  # noqa: E731
    ratio = np.sqrt(max(area(updated), 1e-24) / max(area(original), 1e-24))
    best = min(UNIT_FACTORS, key=lambda f: abs(np.log(ratio / f)))
    return best if abs(np.log(ratio / best)) <= np.log(UNIT_SLACK) else None


def _shape_rival(best: Fit, other: Fit) -> bool:
    """Does ``other`` (another rotation) lay ``AMBIGUOUS_SHARE`` of what ``best`` lays on the
    updated surface, or more?"""
    if other.overlap < AMBIGUOUS_SHARE * best.overlap:
        return False
    return rotation_angle_deg(best.rotation.T @ other.rotation) > SAME_ANGLE_DEG


def by_shape(original: Part, updated: Part) -> Alignment | None:
    """The alignment the whole shapes support (:mod:`.shape_fit`), for pairs look-alikes decide
    nothing about: found when the best motion lays at least ``SHAPE_MIN`` of the original's
    surface on the updated one, ``SHAPE_GAIN`` more than the parts as they lie, and no motion
    with another rotation lays ``AMBIGUOUS_SHARE`` of that (then ambiguous: a symmetric part);
    ambiguous too for a turned part off its axis (:func:`.shape_fit.turned_apart`); None when
    no motion qualifies or the best is the identity. ``explained`` and ``identity_explained``
    are the overlaps in percent."""
    fits, here = shape_fits(original, updated)
    pct = lambda x: int(round(100 * x))  # noqa: E731
    if not fits and turned_apart(original, updated):
        return replace(Alignment.identity("ambiguous", 0, pct(here), 100), by="shape")
    if not fits or fits[0].overlap < max(SHAPE_MIN, here + SHAPE_GAIN):
        return None
    best = fits[0]
    as_candidate = lambda f: Candidate(_matrix(f.rotation, f.translation), pct(f.overlap))  # noqa: E731
    rivals = [f for f in fits[1:] if _shape_rival(best, f)]
    if rivals:
        cands = (as_candidate(best), *(as_candidate(f) for f in rivals))
        return replace(Alignment.identity("ambiguous", pct(best.overlap), pct(here), 100, cands), by="shape")
    if rotation_angle_deg(best.rotation) <= SAME_ANGLE_DEG:
        return None  # in place but for what the edit moved
    return Alignment(_matrix(best.rotation, best.translation), "found", pct(best.overlap), pct(here), 100, by="shape")


def register(original: Part, updated: Part) -> Alignment:
    """The motion to put on ``original`` before matching it to ``updated`` (see the module).
    When look-alikes support no motion and little lies in place, the whole shapes are
    fitted (:func:`by_shape`). When still nothing is found, but the parts differ
    in size by a unit factor and the original, scaled by it, lies in place or is explained by a
    motion, the scale is reported (``how`` = ``scaled``) and nothing is moved."""
    lk = look_alikes(original, updated)
    got = _decide(lk, updated)
    if got.how == "identity" and got.identity_explained * CLEAR_GAIN < max(MIN_EXPLAINED, got.entities / 10):
        got = by_shape(original, updated) or got
    if got.how == "identity" and got.identity_explained == 0:
        s = unit_scale(original, updated)
        if s is not None:
            scaled = _decide(look_alikes(original, updated, s), updated)
            # a motion explains the scaled original, or it lies in place once scaled (a file
            # read in the wrong unit and not moved: the commonest mix-up)
            if scaled.how in ("found", "ambiguous") or scaled.identity_explained >= MIN_EXPLAINED:
                told = max(scaled.explained, scaled.identity_explained)
                return replace(got, how="scaled", scale=s, explained=told)
    return got
