"""The kernel pass over a part: every entity described, sampled and turned into the entity graph
and features, in one process or, for a part of several disjoint solids, body by body in worker
processes (forked, so each reads the kernel handles it inherits) and joined again.

The joined result equals the one-process pass (tested): each solid's entities follow one
another in the whole part's order, a body is described within its own tolerance either way,
and the whole part's reference point and boxes are taken again over the joined arrays.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from brepmatch.features.compute import Features, compute, joined_features, plan
from brepmatch.forked import fork_map
from brepmatch.kernel import sampling
from brepmatch.kernel.samples import RawTopology
from brepmatch.kernel.topology import ShapeIndex, sub_index
from brepmatch.loading.graph import EntityGraph, raw_graph

#: the fewest faces for which reading body by body in several processes pays for the forks
PARALLEL_MIN_FACES = 300


def kernel_pass(index: ShapeIndex, raw: RawTopology) -> tuple[EntityGraph, Features]:
    """The graph and features from one pass through the kernel: describe every entity, plan
    what else only the kernel can give, read it, then numpy (:mod:`brepmatch.features.compute`)."""
    desc = sampling.describe(index, raw)
    samples = sampling.sample(index, desc.curves, plan(desc, raw))
    return compute(desc, samples, raw, lambda which: sampling.tight_boxes(index.faces, which))


class Run(NamedTuple):
    """One body's entities: ``[start, stop)`` per list, in the whole part's order."""

    faces: tuple[int, int]
    loops: tuple[int, int]
    coedges: tuple[int, int]
    edges: tuple[int, int]
    vertices: tuple[int, int]


def _span(owner: np.ndarray, b: int) -> tuple[int, int] | None:
    """The run of ``owner == b`` as [start, stop), None when it is not one run."""
    at = np.flatnonzero(owner == b)
    if len(at) == 0:
        return (0, 0)
    return (int(at[0]), int(at[-1]) + 1) if at[-1] - at[0] + 1 == len(at) else None


def body_runs(raw: RawTopology) -> list[Run] | None:
    """Per solid, the runs of its entities, when every solid holds one run of faces, loops,
    coedges, edges and vertices of its own (nothing shared, nothing outside a solid), one after
    another; None otherwise (the part is then read in one pass)."""
    if len(raw.face_solid) == 0 or (raw.face_solid < 0).any():
        return None
    face_body = raw.face_solid
    loop_body = face_body[raw.loop_face]
    coedge_body = loop_body[raw.coedge_loop]
    edge_body = np.full(len(raw.edge_vertices), -1, dtype=np.int64)
    edge_body[raw.coedge_edge] = coedge_body
    if (edge_body < 0).any() or (edge_body[raw.coedge_edge] != coedge_body).any():
        return None  # an edge on no face, or on faces of two solids
    vertex_body = np.full(int(raw.edge_vertices.max(initial=-1)) + 1, -1, dtype=np.int64)
    ends = raw.edge_vertices.reshape(-1)
    vertex_body[ends[ends >= 0]] = np.repeat(edge_body, 2)[ends >= 0]
    if (vertex_body < 0).any() or (vertex_body[ends[ends >= 0]] != np.repeat(edge_body, 2)[ends >= 0]).any():
        return None
    runs = []
    for b in range(int(face_body.max()) + 1):
        spans = [_span(owner, b) for owner in (face_body, loop_body, coedge_body, edge_body, vertex_body)]
        if any(s is None for s in spans):
            return None
        runs.append(Run(*spans))  # type: ignore[arg-type]
    starts = np.array([[r[k][0] for k in range(5)] for r in runs])
    return runs if (np.diff(starts, axis=0) >= 0).all() else None


def _cut(index: ShapeIndex, raw: RawTopology, run: Run, solid: object) -> tuple[ShapeIndex, RawTopology]:
    (f0, f1), (l0, l1), (c0, c1), (e0, e1), (v0, v1) = run
    ev = raw.edge_vertices[e0:e1]
    sub = RawTopology(
        face_reversed=raw.face_reversed[f0:f1],
        loop_face=raw.loop_face[l0:l1] - f0,
        loop_outer=raw.loop_outer[l0:l1],
        coedge_loop=raw.coedge_loop[c0:c1] - l0,
        coedge_edge=raw.coedge_edge[c0:c1] - e0,
        coedge_reversed=raw.coedge_reversed[c0:c1],
        edge_vertices=np.where(ev >= 0, ev - v0, -1),
        edge_degenerate=raw.edge_degenerate[e0:e1],
        face_solid=np.zeros(f1 - f0, dtype=np.int64),
    )
    picks = {name: np.arange(*span) for name, span in zip(("faces", "loops", "coedges", "edges", "vertices"), run)}
    return sub_index(index, solid, picks), sub


def kernel_pass_by_body(
    index: ShapeIndex, raw: RawTopology, solids: list[object], workers: int
) -> tuple[EntityGraph, Features]:
    """:func:`kernel_pass`, body by body in ``workers`` forked processes where the part has
    several solids laid out one after another (:func:`body_runs`) and at least
    :data:`PARALLEL_MIN_FACES` faces; in this process otherwise. The same result either way."""
    runs = body_runs(raw) if workers > 1 and len(solids) > 1 and len(index.faces) >= PARALLEL_MIN_FACES else None
    if runs is None or len(runs) != len(solids):
        return kernel_pass(index, raw)
    pieces = fork_map(lambda b: kernel_pass(*_cut(index, raw, runs[b], solids[b])), len(runs), workers)
    convexity = np.concatenate([g.edge_convexity for g, _ in pieces])
    graph = raw_graph(raw, len(index.vertices), convexity)
    feats = joined_features([f for _, f in pieces], graph, lambda which: sampling.tight_boxes(index.faces, which))
    return graph, feats
