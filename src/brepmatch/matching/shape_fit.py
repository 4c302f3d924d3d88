"""Registration's second way, for parts an edit changed all over.

Look-alike faces and edges (:mod:`brepmatch.matching.registration`) need a few entities whose
size and place the edit kept. On a small part a stretch or an offset changes the area and
perimeter of nearly every face and moves every corner, and none are left; but the directions of
its faces are kept, and most of its surface still lies near where it was. So:

1. rotations from the parts' dominant directions: the area-weighted outward normals of plane
   faces, clustered within ``DIRECTION_DEG`` (axes of revolution, both ways, when a part has
   fewer than two plane directions); each pair of non-parallel original directions and each
   pair of updated directions at the same angle (within ``DIRECTION_DEG``) give one rotation;
2. for each rotation, translations to try along three axes of the updated part's directions:
   the offsets between original and updated plane faces facing the same way (an edit moves
   some planes and keeps the others), and the offset that centres the parts' extents; the best
   few combinations by overlap on a subsample are refined by an ICP on surface samples
   (area-weighted points of the faces' UV grids, ``CLOUD`` of them: move by the mean offset to
   the nearest updated samples whose normals agree, within a radius shrinking from
   ``START_RADIUS`` to ``END_RADIUS`` of the larger part's box diagonal);
3. a motion's *overlap*: the share of the original's surface (each face weighing the same:
   a hole as much as the plate it is in) that lands within ``NEAR`` of the diagonal of the
   updated surface (point to the nearest sample's tangent plane, at most ``REACH`` from it),
   on a surface of the same type with normals agreeing.

A turned part's directions all lie along its axis and give no rotation: how far it was turned
about its axis only off-axis features could tell, too little to trust on a part an edit
changed all over; :func:`turned_apart` says when such parts do not lie on one axis.

Deterministic; numpy alone.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, NamedTuple

import numpy as np

from brepmatch.features import layout
from brepmatch.matching.grid import grid_pairs

if TYPE_CHECKING:
    from brepmatch.loading.part import Part

DIRECTION_DEG = 1.0
#: the heaviest directions kept per part
MAX_DIRECTIONS = 6
#: two directions closer than this (or than its supplement) give no rotation
MIN_PAIR_DEG = 20.0
CLOUD = 600
ICP_STEPS = 10
START_RADIUS = 0.03
END_RADIUS = 0.005
NEAR = 0.005
REACH = 0.05
NORMAL_COS = 0.95
#: plane offsets tried per axis
PER_AXIS = 2
#: rotations whose translation is refined by an ICP
REFINED = 6
#: samples the translations are ranked on
RANKED = 200
ICP_GAIN = 0.02
#: vertices this near (of the diagonal) after the fit are snapped onto
SNAP = 0.03
#: nearest neighbours by brute force against up to this many samples
BRUTE_FORCE = 4000


class Cloud(NamedTuple):
    """Surface samples of a part (mm): points, unit outward normals, weights (sum 1) and the
    surface code of the face each lies on."""

    points: np.ndarray  # (n, 3)
    normals: np.ndarray  # (n, 3)
    weights: np.ndarray  # (n,)
    codes: np.ndarray  # (n,)


class Fit(NamedTuple):
    """A rigid motion (x' = rotation @ x + translation, mm) and its overlap in [0, 1]."""

    rotation: np.ndarray  # (3, 3)
    translation: np.ndarray  # (3,)
    overlap: float


def _clusters(dirs: np.ndarray, weights: np.ndarray) -> np.ndarray:
    """Unit directions (k, 3), heaviest first: each a weighted mean of the ``dirs`` within
    ``DIRECTION_DEG`` of the heaviest one left."""
    cos = np.cos(np.radians(DIRECTION_DEG))
    left = np.ones(len(dirs), dtype=bool)
    out: list[np.ndarray] = []
    while left.any() and len(out) < MAX_DIRECTIONS:
        seed = int(np.argmax(np.where(left, weights, -np.inf)))
        near = left & (dirs @ dirs[seed] >= cos)
        mean = (weights[near, None] * dirs[near]).sum(axis=0)
        out.append(mean / np.linalg.norm(mean))
        left &= ~near
    return np.asarray(out).reshape(-1, 3)


def _has_pair(d: np.ndarray) -> bool:
    """Whether two of the directions are ``MIN_PAIR_DEG`` or more from parallel."""
    c = np.abs(d @ d.T)
    return bool((c < np.cos(np.radians(MIN_PAIR_DEG))).any())


def directions(part: Part) -> np.ndarray:
    """The part's dominant directions (k, 3), heaviest first (see the module)."""
    flat = planes(part)
    found = _clusters(flat.normals, flat.areas)
    if _has_pair(found):
        return found
    turned = turned_faces(part)
    axis = part.features.face[turned][:, layout.FACE["axis"]]
    area = part.features.face[turned, layout.FACE["area"]][:, 0]
    return np.r_[found, _clusters(np.r_[axis, -axis], np.r_[area, area])][:MAX_DIRECTIONS]


def turned_faces(part: Part) -> np.ndarray:
    """Indices of the part's cylinder and cone faces."""
    code = part.features.surfaces.code
    axis = part.features.face[:, layout.FACE["axis"]]
    return np.flatnonzero(((code == 1) | (code == 2)) & (np.linalg.norm(axis, axis=1) > 0.5))


def _frame(d1: np.ndarray, d2: np.ndarray) -> np.ndarray:
    """An orthonormal frame (3, 3: rows) from two non-parallel directions."""
    z = np.cross(d1, d2)
    z /= np.linalg.norm(z)
    return np.stack([d1, np.cross(z, d1), z])


def _axes(d: np.ndarray) -> np.ndarray:
    """An orthonormal frame (3, 3: rows) from the first two non-parallel directions of ``d``."""
    cos = np.cos(np.radians(MIN_PAIR_DEG))
    j = next(j for j in range(1, len(d)) if abs(d[0] @ d[j]) < cos)
    return _frame(d[0], d[j])


def _angle(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.arccos(np.clip(a @ b, -1.0, 1.0)))


def rotations(da: np.ndarray, db: np.ndarray) -> np.ndarray:
    """Distinct rotations (k, 3, 3) carrying a pair of directions of ``da`` onto a pair of
    ``db`` at the same angle."""
    tol = np.radians(DIRECTION_DEG)
    lo, hi = np.radians(MIN_PAIR_DEG), np.pi - np.radians(MIN_PAIR_DEG)
    pairs = lambda d: [(i, j) for i in range(len(d)) for j in range(len(d)) if i != j]  # noqa: E731
    out: list[np.ndarray] = []
    for i, j in pairs(da):
        ang = _angle(da[i], da[j])
        if not lo < ang < hi:
            continue
        fa = _frame(da[i], da[j])
        for k, m in pairs(db):
            if abs(_angle(db[k], db[m]) - ang) > tol:
                continue
            r = _frame(db[k], db[m]).T @ fa
            if not any(np.arccos(np.clip((np.trace(r.T @ q) - 1) / 2, -1, 1)) < tol for q in out):
                out.append(r)
    return np.asarray(out).reshape(-1, 3, 3)


def _spread(n: int, k: int) -> np.ndarray:
    """At most ``k`` indices evenly spread over range(n)."""
    return np.unique(np.linspace(0, n - 1, min(n, k)).round().astype(np.int64)) if n else np.zeros(0, np.int64)


def cloud(part: Part, n: int = CLOUD) -> Cloud:
    """About ``n`` surface samples of the part, the same number from every face (evenly spread
    over its UV grid's inside points), each face weighing the same: a hole counts as much as
    the plate it is in, since small features are what tell a part's symmetric poses apart.
    Parts with more faces than ``n`` give one sample each of evenly spread faces."""
    grid = part.features.face_grid
    inside = grid[..., 6] > 0.5
    faces = np.flatnonzero(inside.any(axis=(1, 2)))
    faces = faces[_spread(len(faces), n)]
    per = max(1, n // max(len(faces), 1))
    rows, weights = [], []
    for f in faces:
        cells = np.flatnonzero(inside[f].reshape(-1))
        pick = cells[_spread(len(cells), per)]
        rows.append(f * grid.shape[1] * grid.shape[2] + pick)
        weights.append(np.full(len(pick), 1.0 / (len(faces) * len(pick))))
    idx = np.concatenate(rows) if rows else np.zeros(0, dtype=np.int64)
    flat = grid.reshape(-1, grid.shape[-1]).astype(float)
    codes = np.repeat(part.features.surfaces.code[faces], [len(r) for r in rows]) if rows else np.zeros(0, np.int64)
    return Cloud(flat[idx, :3], flat[idx, 3:6], np.concatenate(weights) if weights else np.zeros(0), codes)


def _nearest(p: np.ndarray, q: np.ndarray, radius: float) -> tuple[np.ndarray, np.ndarray]:
    """For each row of p, the index of its nearest row of q within ``radius`` and the distance
    (-1 and inf where none is): brute force in chunks when q is small, a grid otherwise."""
    j = np.full(len(p), -1, dtype=np.int64)
    d = np.full(len(p), np.inf)
    if not len(p) or not len(q):
        return j, d
    if len(q) <= BRUTE_FORCE:
        qq = (q * q).sum(axis=1)
        step = max(1, 400_000 // len(q))
        for s in range(0, len(p), step):
            c = p[s : s + step]
            d2 = (c * c).sum(axis=1)[:, None] - 2.0 * c @ q.T + qq[None, :]
            jj = np.argmin(d2, axis=1)
            dd = np.sqrt(np.maximum(d2[np.arange(len(c)), jj], 0.0))
            near = dd <= radius
            j[s : s + step] = np.where(near, jj, -1)
            d[s : s + step] = np.where(near, dd, np.inf)
        return j, d
    pairs = grid_pairs(p, q, radius)
    if len(pairs):
        dist = np.linalg.norm(p[pairs[:, 0]] - q[pairs[:, 1]], axis=1)
        order = np.lexsort((dist, pairs[:, 0]))
        first = order[np.r_[True, pairs[order[1:], 0] != pairs[order[:-1], 0]]]
        j[pairs[first, 0]], d[pairs[first, 0]] = pairs[first, 1], dist[first]
    return j, d


def _agree(a: Cloud, b: Cloud, r: np.ndarray, t: np.ndarray, radius: float) -> tuple[np.ndarray, np.ndarray]:
    """Moved original samples (n, 3), and for each the nearest updated sample, -1 where it is
    farther than ``radius`` or its normal disagrees."""
    p = a.points @ r.T + t
    j, _ = _nearest(p, b.points, radius)
    ok = j >= 0
    ok[ok] = (np.einsum("ij,ij->i", a.normals[ok] @ r.T, b.normals[j[ok]]) >= NORMAL_COS) & (
        a.codes[ok] == b.codes[j[ok]]
    )
    return p, np.where(ok, j, -1)


class Planes(NamedTuple):
    """A part's plane faces: unit outward normals, offsets n · x (mm) and areas (mm²); and the
    part's vertices (mm)."""

    normals: np.ndarray  # (k, 3)
    offsets: np.ndarray  # (k,)
    areas: np.ndarray  # (k,)
    vertices: np.ndarray  # (V, 3)


def planes(part: Part) -> Planes:
    """The part's plane faces (normals from their UV grids, offsets through their centroids)."""
    grid = part.features.face_grid
    inside = grid[..., 6] > 0.5
    normal = (grid[..., 3:6] * inside[..., None]).sum(axis=(1, 2))
    length = np.linalg.norm(normal, axis=1)
    keep = np.flatnonzero((part.features.surfaces.code == 0) & (length > 1e-9))
    n = normal[keep] / length[keep, None]
    c = part.features.face[keep][:, layout.FACE["centroid"]]
    area = part.features.face[keep, layout.FACE["area"]][:, 0]
    return Planes(n, np.einsum("ij,ij->i", n, c), area, part.features.vertex[:, layout.VERTEX["point"]])


def _axis_values(pa: Planes, pb: Planes, r: np.ndarray, axis: np.ndarray, tol: float) -> list[float]:
    """Candidate values of t · ``axis`` (mm): the offsets between original planes (rotated by
    ``r``) and updated planes facing the same way along ±axis, the most area first
    (``PER_AXIS`` of them); an edit moves some planes and keeps the others."""
    cos = np.cos(np.radians(DIRECTION_DEG))
    na = pa.normals @ r.T
    votes: dict[int, list[float]] = {}
    for sign in (1.0, -1.0):
        ia = np.flatnonzero(na @ axis * sign >= cos)
        ib = np.flatnonzero(pb.normals @ axis * sign >= cos)
        for i in ia:
            for j in ib:
                v = sign * (pb.offsets[j] - pa.offsets[i])
                votes.setdefault(int(np.floor(v / tol)), []).extend([v, min(pa.areas[i], pb.areas[j])])
    ranked = sorted(votes.values(), key=lambda vw: -sum(vw[1::2]))[:PER_AXIS]
    return [float(np.mean(vw[0::2])) for vw in ranked]


def _starts(a: Cloud, b: Cloud, pa: Planes, pb: Planes, r: np.ndarray, axes: np.ndarray, size: float) -> np.ndarray:
    """Translations (k, 3) to try: per axis (rows of ``axes``), the plane offsets of
    :func:`_axis_values` and the offset that centres the rotated original's extent on the
    updated part's; every combination."""
    pa_, pb_ = a.points @ r.T @ axes.T, b.points @ axes.T
    mid = (pb_.min(axis=0) + pb_.max(axis=0) - pa_.min(axis=0) - pa_.max(axis=0)) / 2
    per_axis = [[*_axis_values(pa, pb, r, axes[k], NEAR * size), float(mid[k])] for k in range(3)]
    grid = np.stack(np.meshgrid(*per_axis, indexing="ij"), axis=-1).reshape(-1, 3)
    return grid @ axes


def _icp(a: Cloud, b: Cloud, r: np.ndarray, t: np.ndarray, size: float) -> np.ndarray:
    """The translation refined from ``t`` (ICP, the rotation held)."""
    for radius in np.geomspace(START_RADIUS, END_RADIUS, ICP_STEPS) * size:
        p, j = _agree(a, b, r, t, radius)
        ok = j >= 0
        if ok.sum() < 3:
            break
        w = a.weights[ok] / a.weights[ok].sum()
        t = t + w @ (b.points[j[ok]] - p[ok])
    return t


def _ranked_starts(
    a: Cloud, b: Cloud, pa: Planes, pb: Planes, r: np.ndarray, axes: np.ndarray, size: float
) -> tuple[np.ndarray, np.ndarray]:
    """The translations of :func:`_starts`, best first by overlap on ``RANKED`` samples plus
    the share of the original's vertices they land on updated ones (corners an edit kept tell
    apart offsets the surfaces alone do not), and those scores."""
    small = Cloud(*(x[:: max(1, len(a.points) // RANKED)] for x in a))
    small = small._replace(weights=small.weights / max(small.weights.sum(), 1e-300))
    starts = _starts(a, b, pa, pb, r, axes, size)
    landed = np.array([_landed(pa.vertices, pb.vertices, r, t, size) for t in starts])
    scores = overlaps(small, b, r, starts, size) + landed
    order = np.argsort(-scores, kind="stable")
    return starts[order], scores[order]


def _landed(va: np.ndarray, vb: np.ndarray, r: np.ndarray, t: np.ndarray, size: float) -> float:
    """The share of the vertices ``va`` the motion puts within ``NEAR`` of the diagonal of
    one of ``vb``."""
    if not len(va) or not len(vb):
        return 0.0
    pairs = grid_pairs(va @ r.T + t, vb, NEAR * size)
    return len(np.unique(pairs[:, 0])) / len(va) if len(pairs) else 0.0


def _refined(a: Cloud, b: Cloud, pa: Planes, pb: Planes, r: np.ndarray, t: np.ndarray, size: float) -> np.ndarray:
    """``t``, or that refined by :func:`_icp` if the ICP raises the overlap by ``ICP_GAIN``
    (plane offsets are exact where an edit kept the planes; the ICP helps where it kept none);
    then snapped onto the vertices it nearly lands (:func:`_snapped`) unless that lowers the
    overlap."""
    moved = _icp(a, b, r, t, size)
    base = overlap(a, b, r, t, size)
    if overlap(a, b, r, moved, size) - base > ICP_GAIN:
        t, base = moved, overlap(a, b, r, moved, size)
    snapped = _snapped(pa.vertices, pb.vertices, r, t, size)
    return snapped if overlap(a, b, r, snapped, size) >= base else t


def _snapped(va: np.ndarray, vb: np.ndarray, r: np.ndarray, t: np.ndarray, size: float) -> np.ndarray:
    """``t`` corrected by the offset most vertex pairs within ``SNAP`` of the diagonal share
    (to ``NEAR``), when at least three do: the corners an edit kept, landed exactly."""
    moved = va @ r.T + t
    pairs = grid_pairs(moved, vb, SNAP * size)
    if len(pairs) < 3:
        return t
    off = vb[pairs[:, 1]] - moved[pairs[:, 0]]
    _, inv, count = np.unique(np.floor(off / (NEAR * size)), axis=0, return_inverse=True, return_counts=True)
    best = int(np.argmax(count))
    return t + off[inv.reshape(-1) == best].mean(axis=0) if count[best] >= 3 else t


def overlaps(a: Cloud, b: Cloud, r: np.ndarray, ts: np.ndarray, size: float, near: float = NEAR) -> np.ndarray:
    """Per translation of ``ts`` (k, 3), the share of the original's surface motion (r, t)
    lays on the updated surface, within ``near`` of the diagonal ``size`` (see the module)."""
    k, n = len(ts), len(a.points)
    p = ((a.points @ r.T)[None] + np.asarray(ts)[:, None, :]).reshape(-1, 3)
    j, _ = _nearest(p, b.points, max(REACH, near) * size)
    ok = j >= 0
    normals, codes = np.tile(a.normals @ r.T, (k, 1)), np.tile(a.codes, k)
    jj = j[ok]
    good = np.einsum("ij,ij->i", normals[ok], b.normals[jj]) >= NORMAL_COS
    good &= codes[ok] == b.codes[jj]
    good &= np.abs(np.einsum("ij,ij->i", p[ok] - b.points[jj], b.normals[jj])) <= near * size
    ok[ok] = good
    return (np.tile(a.weights, k) * ok).reshape(k, n).sum(axis=1)


def overlap(a: Cloud, b: Cloud, r: np.ndarray, t: np.ndarray, size: float, near: float = NEAR) -> float:
    """The share of the original's surface the motion lays on the updated one (:func:`overlaps`)."""
    return float(overlaps(a, b, r, np.asarray(t)[None], size, near)[0])


def _fits(
    a: Cloud, b: Cloud, pa: Planes, pb: Planes, rots: list[np.ndarray], axes: np.ndarray, size: float
) -> list[Fit]:
    """Per rotation, the best of :func:`_starts`; the ``REFINED`` best rotations' translations
    refined (:func:`_refined`); most overlap first."""
    best = [_ranked_starts(a, b, pa, pb, r, axes, size) for r in rots]
    order = np.argsort([-scores[0] for _, scores in best], kind="stable")
    fits = []
    for rank, i in enumerate(order):
        t = best[i][0][0]
        t = _refined(a, b, pa, pb, rots[i], t, size) if rank < REFINED else t
        fits.append(Fit(rots[i], t, overlap(a, b, rots[i], t, size)))
    return sorted(fits, key=lambda f: -f.overlap)


def shape_fits(original: Part, updated: Part) -> tuple[list[Fit], float]:
    """Motions of the original onto the updated part from dominant directions and an ICP of
    their surfaces, most overlap first (none for turned parts: :func:`turned_apart`), and the
    overlap of the parts as they lie."""
    size = max(original.size(), updated.size(), 1e-9)
    a, b = cloud(original), cloud(updated)
    if len(a.points) < 3 or len(b.points) < 3:
        return [], 0.0
    da, db = directions(original), directions(updated)
    pa, pb = planes(original), planes(updated)
    here = overlap(a, b, np.eye(3), np.zeros(3), size)
    if _has_pair(da) and _has_pair(db):
        return _fits(a, b, pa, pb, list(rotations(da, db)), _axes(db), size), here
    return [], here


def turned_apart(original: Part, updated: Part) -> bool:
    """Whether the parts' directions give no rotation (one of them has all its plane faces
    along one axis: a turned part) while no axis of revolution of the one is an axis of the
    other (within ``DIRECTION_DEG``, and ``NEAR`` of the larger diagonal): a turned part moved,
    whose turn about its axis nothing tells."""
    if _has_pair(directions(original)) and _has_pair(directions(updated)):
        return False
    ta, tb = turned_faces(original), turned_faces(updated)
    if not (ta.size and tb.size):
        return False
    fa, fb = original.features.surfaces.frame, updated.features.surfaces.frame
    pa, da, pb, db = fa[ta, 0], fa[ta, 3], fb[tb, 0], fb[tb, 3]
    size = max(original.size(), updated.size(), 1e-9)
    parallel = np.abs(da @ db.T) >= np.cos(np.radians(DIRECTION_DEG))
    rel = pb[None, :, :] - pa[:, None, :]
    off = rel - np.einsum("ijk,ik->ij", rel, da)[:, :, None] * da[:, None, :]
    return not bool((parallel & (np.linalg.norm(off, axis=2) <= NEAR * size)).any())
