"""Exact matching: entities that did not change between the two parts.

Candidates come from the shifted-grid hash of centroids (vertices: positions) within δ; each is
then confirmed geometrically, and a face or edge only counts as unchanged when its boundary
did not change either:

* vertex: same position and the same fan of incident edge directions;
* edge: samples along it coinciding within δ (in either direction) and the same length; the
  same curve type, except that a free-form curve may match any curve and lines, circles and
  ellipses one another (the samples decide; a flat arc read back from a B-spline can come out
  a line); circles and ellipses of one type: same radii and axis; degenerate edges: same pole;
* face: same surface type, same surface (plane, axis, apex or centre and radii within δ and
  the angular tolerance; where either face is free-form: inside samples of each lie on the
  other's surface), the same perimeter, area and second moments within 5 % (30 % where either
  face is written free-form, whose area integrates over a converted parameter-space boundary),
  and every boundary edge exactly matched onto the other face's boundary edges.

Surface and curve types are those the loader recognised (:mod:`brepmatch.features.compute`):
a B-spline face that lies on a plane within the recognition tolerance is a plane here.

Ties are broken deterministically: by centroid distance, then original index, then updated
index. The result is one-to-one per entity type.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Protocol

import numpy as np

from brepmatch.features import layout, surfaces
from brepmatch.kernel.geometry import distance_to_surface
from brepmatch.matching.grid import grid_pairs
from brepmatch.matching.result import Match, Matches

if TYPE_CHECKING:
    from brepmatch.features.compute import Features
    from brepmatch.kernel.topology import ShapeIndex
    from brepmatch.loading.graph import EntityGraph
    from brepmatch.loading.part import Part


class Placed(Protocol):
    """What exact matching reads of a part: its entity graph, features and kernel handles (a
    :class:`~brepmatch.loading.part.Part`, or a part seen moved by a translation)."""

    graph: EntityGraph
    features: Features
    index: ShapeIndex


F, E, V = layout.FACE, layout.EDGE, layout.VERTEX
#: curve codes from here on are free-form (B-spline, Bezier, offset, other)
FREE_CURVE = 5

#: default δ as a fraction of the diagonal of the two parts' common bounding box
DEFAULT_DELTA_FRACTION = 1e-5
#: relative slack on face area and second moments: the kernel's integration over a boundary
#: re-read from STEP can differ by a few per cent on small curved faces, while surface and
#: boundary decide; the area only has to tell a face from the rest of its closed surface
AREA_RTOL = 0.05
#: the same where either face is written as a free-form surface: its area is integrated over
#: its parameter-space boundary, which a B-spline conversion only approximates (measured: 13 %
#: off on thin cylinder slivers of a 379-face part whose 3-d edges did not move)
FREE_AREA_RTOL = 0.3


@dataclass(frozen=True)
class Tolerances:
    delta: float  # mm: points within δ coincide
    angle: float  # rad: directions within this coincide

    @classmethod
    def for_pair(cls, original: Part, updated: Part, delta: float | None = None) -> Tolerances:
        """δ from the pair's size unless given; the angle tolerance follows δ / size."""
        b1, b2 = original.features.bbox(), updated.features.bbox()
        lo, hi = np.minimum(b1[:3], b2[:3]), np.maximum(b1[3:], b2[3:])
        diag = float(np.linalg.norm(hi - lo)) or 1.0
        d = float(delta) if delta is not None else DEFAULT_DELTA_FRACTION * diag
        if not d > 0:
            raise ValueError("delta must be positive")
        return cls(delta=d, angle=max(1e-6, 10.0 * d / diag))


def _greedy_one_to_one(pairs: np.ndarray, cost: np.ndarray) -> np.ndarray:
    """Keep pairs in order of (cost, original, updated), skipping any index already used."""
    if len(pairs) == 0:
        return pairs
    order = np.lexsort((pairs[:, 1], pairs[:, 0], cost))
    used_a, used_b, keep = set(), set(), []
    for k in order:
        a, b = int(pairs[k, 0]), int(pairs[k, 1])
        if a not in used_a and b not in used_b:
            used_a.add(a)
            used_b.add(b)
            keep.append(k)
    return pairs[np.sort(np.asarray(keep, dtype=np.int64))]


def _accept(cand: np.ndarray, ok: np.ndarray, pa: np.ndarray, pb: np.ndarray) -> np.ndarray:
    """The confirmed candidates, made one-to-one nearest first (points pa, pb rank them)."""
    cand = cand[ok]
    cost = np.linalg.norm(pa[cand[:, 0]] - pb[cand[:, 1]], axis=1)
    return _greedy_one_to_one(cand, cost)


def _parallel(d1: np.ndarray, d2: np.ndarray, tol: float) -> np.ndarray:
    return np.abs(np.einsum("ki,ki->k", d1, d2)) >= np.cos(tol)


def _vertex_fans(part: Placed) -> list[np.ndarray]:
    """Per vertex, the unit directions of the edges leaving it (degenerate edges left out)."""
    g, ef = part.graph, part.features.edge
    fans: list[list[np.ndarray]] = [[] for _ in range(g.n_vertices)]
    st, en = ef[:, E["start_tangent"]], ef[:, E["end_tangent"]]
    for e in np.flatnonzero(~g.edge_degenerate):
        v0, v1 = g.edge_vertices[e]
        if v0 >= 0:
            fans[v0].append(st[e])
        if v1 >= 0:
            fans[v1].append(-en[e])
    return [np.array(f).reshape(-1, 3) for f in fans]


def _same_fan(a: np.ndarray, b: np.ndarray, tol: float) -> bool:
    if len(a) != len(b):
        return False
    if len(a) == 0:
        return True
    close = (a @ b.T) >= np.cos(tol)
    return bool(close.any(axis=1).all() and close.any(axis=0).all())


def match_vertices(original: Placed, updated: Placed, tol: Tolerances) -> np.ndarray:
    pa = original.features.vertex[:, V["point"]]
    pb = updated.features.vertex[:, V["point"]]
    cand = grid_pairs(pa, pb, tol.delta)
    fa, fb = _vertex_fans(original), _vertex_fans(updated)
    ok = np.array([_same_fan(fa[i], fb[j], 10 * tol.angle) for i, j in cand], dtype=bool).reshape(-1)
    return _accept(cand, ok, pa, pb)


def match_edges(original: Placed, updated: Placed, tol: Tolerances) -> np.ndarray:
    ea, eb = original.features.edge, updated.features.edge
    ca, cb = ea[:, E["centroid"]], eb[:, E["centroid"]]
    cand = grid_pairs(ca, cb, tol.delta)
    if len(cand) == 0:
        return cand
    i, j = cand[:, 0], cand[:, 1]
    code_a, code_b = original.features.edges.curves.code, updated.features.edges.curves.code
    deg_a, deg_b = original.graph.edge_degenerate, updated.graph.edge_degenerate
    # a free-form curve (one the loader did not recognise as analytic) may be any curve, and a
    # flat arc recognised from a B-spline within δ may come back as a line: the samples decide
    ok = (
        (code_a[i] == code_b[j])
        | (code_a[i] >= FREE_CURVE)
        | (code_b[j] >= FREE_CURVE)
        | ((code_a[i] <= surfaces.ELLIPSE) & (code_b[j] <= surfaces.ELLIPSE))
    ) & (deg_a[i] == deg_b[j])
    la, lb = ea[i, E["length"]][:, 0], eb[j, E["length"]][:, 0]
    ok &= np.abs(la - lb) <= 2 * tol.delta + 1e-9 * np.maximum(la, lb)
    sa, sb = original.features.edge_samples[i, :, :3], updated.features.edge_samples[j, :, :3]
    fwd = np.linalg.norm(sa - sb, axis=-1).max(axis=1) <= tol.delta
    rev = np.linalg.norm(sa - sb[:, ::-1], axis=-1).max(axis=1) <= tol.delta
    ok &= fwd | rev
    circ = ((code_a[i] == surfaces.CIRCLE) | (code_a[i] == surfaces.ELLIPSE)) & (code_a[i] == code_b[j])
    ok &= ~circ | (np.abs(ea[i, E["radius"]] - eb[j, E["radius"]]).max(axis=1) <= tol.delta)
    ok &= ~circ | _parallel(ea[i, E["axis"]], eb[j, E["axis"]], tol.angle)
    return _accept(cand, ok, ca, cb)


def same_surface(
    original: Placed, updated: Placed, i: np.ndarray, j: np.ndarray, tol: Tolerances, shift: np.ndarray | None = None
) -> np.ndarray:
    """Row-wise: do faces i (original) and j (updated) lie on the same surface? (``shift``: the
    original's features are moved by it, its kernel faces are not.)"""
    sa, sb = original.features.surfaces, updated.features.surfaces
    fa, fb = original.features.face, updated.features.face
    code = sa.code[i]
    # a free-form face (one the loader did not recognise as analytic) may lie on any surface:
    # samples decide, as between two free-form faces
    free = (code > surfaces.TORUS) | (sb.code[j] > surfaces.TORUS)
    ok = (code == sb.code[j]) | free
    ax_ok = _parallel(fa[i, F["axis"]], fb[j, F["axis"]], tol.angle)
    oa, ob = fa[i, F["origin"]], fb[j, F["origin"]]
    axis = fa[i, F["axis"]]
    diff = ob - oa
    along = np.einsum("ki,ki->k", diff, axis)
    off_axis = np.linalg.norm(diff - along[:, None] * axis, axis=1)
    radii_ok = np.abs(fa[i, F["radius"]] - fb[j, F["radius"]]).max(axis=1) <= tol.delta
    angle_ok = np.abs(fa[i, F["angle"]][:, 0] - fb[j, F["angle"]][:, 0]) <= tol.angle
    point_ok = np.linalg.norm(diff, axis=1) <= tol.delta
    same = np.zeros(len(i), dtype=bool)
    m = code == surfaces.PLANE
    same[m] = ax_ok[m] & (np.abs(along[m]) <= tol.delta)
    m = code == surfaces.CYLINDER
    same[m] = ax_ok[m] & (off_axis[m] <= tol.delta) & radii_ok[m]
    m = code == surfaces.CONE
    same[m] = ax_ok[m] & point_ok[m] & angle_ok[m]
    m = code == surfaces.SPHERE
    same[m] = point_ok[m] & radii_ok[m]
    m = code == surfaces.TORUS
    same[m] = ax_ok[m] & point_ok[m] & radii_ok[m]
    for k in np.flatnonzero(ok & free):
        same[k] = _on_each_other(original, updated, int(i[k]), int(j[k]), tol.delta, shift)
    return ok & same


def _inside_samples(part: Placed, f: int, count: int = 9) -> np.ndarray:
    g = part.features.face_grid[f]
    pts = g[..., :3][g[..., 6] > 0.5].astype(float)
    if len(pts) > count:
        pts = pts[np.linspace(0, len(pts) - 1, count).round().astype(int)]
    return pts


def _on_each_other(
    original: Placed, updated: Placed, i: int, j: int, delta: float, shift: np.ndarray | None = None
) -> bool:
    """Free-form faces: do the inside samples of each lie on the other's surface? (A face's
    parametrisation can shift through a STEP round trip, so samples are not compared as such.)"""

    back = np.zeros(3) if shift is None else -np.asarray(shift, dtype=float)
    for a, b, fa, fb, off in ((original, updated, i, j, 0.0), (updated, original, j, i, back)):
        pts = _inside_samples(a, fa) + off
        if len(pts) == 0 or distance_to_surface(b.index.faces[fb], pts).max() > delta:
            return False
    return True


def boundary_centroids(part: Placed) -> np.ndarray:
    """(F, 3) length-weighted centroid of each face's boundary edges.

    Unlike the area centroid, it depends only on the edges' 3-d curves: a STEP write and read
    can recompute a free-form face's parameter-space boundary, which moves its area centroid
    by more than δ while its edges stay put.
    """
    L = layout.LOOP
    loops = part.features.loop
    w = loops[:, L["length"]][:, 0]
    n = part.graph.n_faces
    total = np.bincount(part.graph.loop_face, weights=w, minlength=n)
    out = np.stack(
        [np.bincount(part.graph.loop_face, weights=w * loops[:, L["centroid"]][:, k], minlength=n) for k in range(3)],
        axis=1,
    )
    return out / np.where(total > 0, total, 1.0)[:, None]


def match_faces(
    original: Placed, updated: Placed, tol: Tolerances, edge_pairs: np.ndarray, shift: np.ndarray | None = None
) -> np.ndarray:
    fa, fb = original.features.face, updated.features.face
    ca, cb = fa[:, F["centroid"]], fb[:, F["centroid"]]
    cand = np.unique(
        np.concatenate(
            [
                grid_pairs(ca, cb, tol.delta),
                grid_pairs(boundary_centroids(original), boundary_centroids(updated), tol.delta),
            ]
        ),
        axis=0,
    )
    if len(cand) == 0:
        return cand
    i, j = cand[:, 0], cand[:, 1]
    ok = same_surface(original, updated, i, j, tol, shift)
    pa, pb = fa[i, F["perimeter"]][:, 0], fb[j, F["perimeter"]][:, 0]
    ncoedges = fa[i, F["coedges"]][:, 0]
    ok &= np.abs(pa - pb) <= 2 * tol.delta * ncoedges + 1e-9 * pa
    # the surface and the boundary decide; area and moments only guard against the other side
    # of a closed surface, with room for the kernel's integration over a recomputed boundary
    aa, ab = fa[i, F["area"]][:, 0], fb[j, F["area"]][:, 0]
    written_free = (original.features.surfaces.native[i] > surfaces.TORUS) | (
        updated.features.surfaces.native[j] > surfaces.TORUS
    )
    rtol = np.where(written_free, FREE_AREA_RTOL, AREA_RTOL)
    ok &= np.abs(aa - ab) <= tol.delta * pa + rtol * aa
    size = np.linalg.norm(fa[i, F["bbox"]][:, 3:] - fa[i, F["bbox"]][:, :3], axis=1)
    ia, ib = fa[i, F["inertia"]], fb[j, F["inertia"]]
    ok &= np.abs(ia - ib).max(axis=1) <= 4 * tol.delta * pa * size**2 + rtol * np.abs(ia).max(axis=1)
    ok &= (fa[i, F["loops"]] == fb[j, F["loops"]])[:, 0] & (fa[i, F["coedges"]] == fb[j, F["coedges"]])[:, 0]

    # boundary: every edge of the original face exactly matched onto an edge of the updated face
    emap = dict(zip(edge_pairs[:, 0].tolist(), edge_pairs[:, 1].tolist()))
    edges_a = _face_edge_sets(original)
    edges_b = _face_edge_sets(updated)
    for k in np.flatnonzero(ok):
        image = {emap.get(e, -1) for e in edges_a[i[k]]}
        ok[k] = image == edges_b[j[k]]
    return _accept(cand, ok, ca, cb)


def _face_edge_sets(part: Placed) -> list[set[int]]:
    sets: list[set[int]] = [set() for _ in range(part.graph.n_faces)]
    for f, e in zip(part.graph.coedge_face.tolist(), part.graph.coedge_edge.tolist()):
        sets[f].add(e)
    return sets


def exact_match(original: Part, updated: Part, delta: float | None = None) -> Matches:
    """Match every entity that coincides exactly (within δ mm) between two parts.

    δ defaults to :data:`DEFAULT_DELTA_FRACTION` of the pair's bounding-box diagonal.
    """
    tol = Tolerances.for_pair(original, updated, delta)
    vp = match_vertices(original, updated, tol)
    ep = match_edges(original, updated, tol)
    fp = match_faces(original, updated, tol, ep)
    out = Matches(method="exact", threshold=None)
    out.faces = [Match(int(a), int(b), 1.0, "exact") for a, b in fp]
    out.edges = [Match(int(a), int(b), 1.0, "exact") for a, b in ep]
    out.vertices = [Match(int(a), int(b), 1.0, "exact") for a, b in vp]
    return out
