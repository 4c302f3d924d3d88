from __future__ import annotations

import heapq
from collections.abc import Callable
from typing import TYPE_CHECKING, Any

import numpy as np

from brepmatch.features import layout, surfaces
from brepmatch.matching.exact import Tolerances
from brepmatch.matching.overlap import overlap_match
from brepmatch.matching.result import Match, Matches

if TYPE_CHECKING:
    from brepmatch.loading.part import Part

F, E = layout.FACE, layout.EDGE


def _loops(part: Part) -> list[list[list[int]]]:
    """Per face, per loop, the neighbour face across each coedge (in loop order; -1 if none)."""
    g = part.graph
    mate_face = np.where(g.coedge_mate >= 0, g.coedge_face[np.maximum(g.coedge_mate, 0)], -1)
    out: list[list[list[int]]] = [[] for _ in range(g.n_faces)]
    for li in range(g.n_loops):
        a, b = g.loop_coedge_start[li], g.loop_coedge_start[li + 1]
        out[int(g.loop_face[li])].append([int(x) for x in mate_face[a:b]])
    return out


def _canonical(seq: list[int]) -> tuple[int, ...]:
    if not seq:
        return ()
    rots = [tuple(seq[k:] + seq[:k]) for k in range(len(seq))]
    return min(rots)


def _signature(loops: list[list[int]], label: Callable[[int], int]) -> tuple[Any, ...]:
    return tuple(sorted(_canonical([label(n) for n in loop]) for loop in loops))


class _Side:
    """One part's faces with their loops, and the labels used in signatures."""

    def __init__(self, part: Part) -> None:
        self.part = part
        self.loops = _loops(part)
        self.neighbours = [sorted({n for loop in ls for n in loop if n >= 0}) for ls in self.loops]


def _tie_break(a: Part, b: Part, u: int, cands: list[int], tol: Tolerances) -> int | None:
    """Narrow candidate originals for updated face u by geometry; the survivor or None."""
    code_a, code_b = a.features.surfaces.code, b.features.surfaces.code
    c = [o for o in cands if code_a[o] == code_b[u]]
    if len(c) > 1 and code_b[u] in (surfaces.PLANE, surfaces.CYLINDER, surfaces.CONE):
        axis_u = b.features.face[u, F["axis"]]
        par = [o for o in c if abs(float(a.features.face[o, F["axis"]] @ axis_u)) >= np.cos(tol.angle)]
        if code_b[u] == surfaces.CYLINDER and par:
            ou, ax = b.features.face[u, F["origin"]], axis_u

            def off(o: int) -> float:
                d = a.features.face[o, F["origin"]] - ou
                return float(np.linalg.norm(d - (d @ ax) * ax))

            coax = [o for o in par if off(o) <= tol.delta]
            par = coax or par
        c = par or c
    if len(c) == 1:
        return c[0]
    if len(c) > 1:
        cu = b.features.face[u, F["centroid"]]
        d = np.array([np.linalg.norm(a.features.face[o, F["centroid"]] - cu) for o in c])
        order = np.argsort(d, kind="stable")
        if d[order[1]] > 2.0 * d[order[0]] + tol.delta:  # clearly nearest
            return c[int(order[0])]
    return None


def _propagate_faces(a: Part, b: Part, fmap: dict[int, int], tol: Tolerances) -> dict[int, float]:
    """Grow ``fmap`` (updated -> original) in place; returns the share score of new matches."""
    A, B = _Side(a), _Side(b)
    inv = {o: u for u, o in fmap.items()}
    scores: dict[int, float] = {}

    def share(u: int) -> float:
        nb = B.neighbours[u]
        return sum(1 for n in nb if n in fmap) / len(nb) if nb else 0.0

    def sig_b(u: int) -> tuple[Any, ...]:
        return _signature(B.loops[u], lambda n: fmap.get(n, -1) if n >= 0 else -1)

    def sig_a(o: int) -> tuple[Any, ...]:
        return _signature(A.loops[o], lambda n: n if n in inv else -1)

    heap = [(-share(u), u) for u in range(b.graph.n_faces) if u not in fmap and share(u) > 0]
    heapq.heapify(heap)
    stamp = {u: s for s, u in heap}
    while heap:
        s, u = heapq.heappop(heap)
        if u in fmap or stamp.get(u) != s:
            continue
        matched_nb = {fmap[n] for n in B.neighbours[u] if n in fmap}
        # originals next to the partners of u's matched neighbours: the only possible matches
        pool = sorted({o for m in matched_nb for o in A.neighbours[m] if o not in inv})
        want = sig_b(u)
        same = [o for o in pool if sig_a(o) == want]
        pick = same[0] if len(same) == 1 else (_tie_break(a, b, u, same, tol) if same else None)
        if pick is None and not same and len(matched_nb) >= 2:
            loose = [o for o in pool if {n for n in A.neighbours[o] if n in inv} == matched_nb]
            loose = [o for o in loose if a.features.surfaces.code[o] == b.features.surfaces.code[u]]
            pick = loose[0] if len(loose) == 1 else (_tie_break(a, b, u, loose, tol) if loose else None)
        if pick is None:
            continue
        fmap[u] = pick
        inv[pick] = u
        scores[u] = -s
        for n in B.neighbours[u]:
            if n not in fmap:
                sh = share(n)
                stamp[n] = -sh
                heapq.heappush(heap, (-sh, n))
    return scores


def _edges_between(part: Part) -> dict[tuple[int, int], list[int]]:
    out: dict[tuple[int, int], list[int]] = {}
    for e, (f1, f2) in enumerate(part.graph.edge_faces()):
        if f1 >= 0 and f2 >= 0:
            out.setdefault((min(f1, f2), max(f1, f2)), []).append(e)
    return out


def _propagate_edges(a: Part, b: Part, fmap: dict[int, int], emap: dict[int, int], tol: Tolerances) -> int:
    between_a = _edges_between(a)
    inv = set(emap.values())
    added = 0
    ca, cb = a.features.edges.curves.code, b.features.edges.curves.code
    for (f1, f2), es in sorted(_edges_between(b).items()):
        if f1 not in fmap or f2 not in fmap:
            continue
        o1, o2 = fmap[f1], fmap[f2]
        pool = [o for o in between_a.get((min(o1, o2), max(o1, o2)), []) if o not in inv]
        free_b = [e for e in es if e not in emap]
        for e in free_b:
            c = [o for o in pool if ca[o] == cb[e]] or pool
            if len(c) > 1:
                ce = b.features.edge[e, E["centroid"]]
                d = np.array([np.linalg.norm(a.features.edge[o, E["centroid"]] - ce) for o in c])
                order = np.argsort(d, kind="stable")
                c = [c[int(order[0])]] if d[order[1]] > 2.0 * d[order[0]] + tol.delta else []
            if len(c) == 1:
                emap[e] = c[0]
                inv.add(c[0])
                pool.remove(c[0])
                added += 1
    return added


def _propagate_vertices(a: Part, b: Part, emap: dict[int, int], vmap: dict[int, int]) -> int:
    inv = set(vmap.values())
    added = 0
    for v in range(b.graph.n_vertices):
        if v in vmap:
            continue
        edges = [int(e) for e in np.flatnonzero((b.graph.edge_vertices == v).any(axis=1)) if int(e) in emap]
        if len(edges) < 2:
            continue
        common = None
        for e in edges:
            ends = {int(x) for x in a.graph.edge_vertices[emap[e]] if x >= 0}
            common = ends if common is None else common & ends
        common = {x for x in (common or set()) if x not in inv}
        if len(common) == 1:
            o = common.pop()
            vmap[v] = o
            inv.add(o)
            added += 1
    return added


def adjacency_match(original: Part, updated: Part, delta: float | None = None, base: Matches | None = None) -> Matches:
    """Exact (or ``base``) + overlap matches grown by adjacency propagation (scores: share of
    matched neighbours when a face was matched; 1.0 for edges and vertices that follow)."""
    tol = Tolerances.for_pair(original, updated, delta)
    base = overlap_match(original, updated, delta, base=base)
    fmap = {m.updated: m.original for m in base.faces}
    emap = {m.updated: m.original for m in base.edges}
    vmap = {m.updated: m.original for m in base.vertices}
    fscore: dict[int, float] = {}
    while True:
        nf = len(fmap)
        fscore.update(_propagate_faces(original, updated, fmap, tol))
        ne = _propagate_edges(original, updated, fmap, emap, tol)
        nv = _propagate_vertices(original, updated, emap, vmap)
        if len(fmap) == nf and ne == 0 and nv == 0:
            break
    out = Matches(faces=list(base.faces), edges=list(base.edges), vertices=list(base.vertices), method="adjacency")
    known = {kind: {m.updated for m in base.of(kind)} for kind in ("faces", "edges", "vertices")}
    out.faces += [
        Match(o, u, round(fscore.get(u, 1.0), 6), "adjacency")
        for u, o in sorted(fmap.items())
        if u not in known["faces"]
    ]
    out.edges += [Match(o, u, 1.0, "adjacency") for u, o in sorted(emap.items()) if u not in known["edges"]]
    out.vertices += [Match(o, u, 1.0, "adjacency") for u, o in sorted(vmap.items()) if u not in known["vertices"]]
    return out
