"""The kernel pass over a part: every entity described, sampled and turned into the entity graph
and features, in one process or, for a part of several disjoint solids, body by body in worker
processes (forked, so each reads the kernel handles it inherits) and joined again.

The joined result equals the one-process pass (tested): each solid's entities follow one
another in the whole part's order, a body is described within its own tolerance either way,
and the whole part's reference point and boxes are taken again over the joined arrays.
"""

from __future__ import annotations

import numpy as np
import numpy.ma  # noqa: F401 - np.unique imports it on first use: once here, not in every forked worker

from brepmatch.features.compute import Features, compute, joined_features, plan
from brepmatch.forked import fork_map
from brepmatch.kernel import sampling
from brepmatch.kernel.assembly import solids_of
from brepmatch.kernel.samples import RawTopology
from brepmatch.kernel.topology import ShapeIndex, entity_counts, entity_lists, extract
from brepmatch.loading.graph import EntityGraph, raw_graph

#: the fewest faces for which reading body by body in several processes pays for the forks
PARALLEL_MIN_FACES = 300


def kernel_pass(index: ShapeIndex, raw: RawTopology) -> tuple[EntityGraph, Features]:
    """The graph and features from one pass through the kernel: describe every entity, plan
    what else only the kernel can give, read it, then numpy (:mod:`brepmatch.features.compute`)."""
    desc = sampling.describe(index, raw)
    samples = sampling.sample(index, desc.curves, plan(desc, raw))
    return compute(desc, samples, raw, lambda which: sampling.tight_boxes(index.faces, which))


def disjoint_solid_counts(
    shape: object, solids: list[object], whole: tuple[int, int, int] | None = None
) -> np.ndarray | None:
    """Per solid of ``shape`` (``solids``, in index order), how many faces, edges and vertices
    it holds ((S, 3) ints), where the solids hold every face, edge and vertex of ``shape`` and
    share none: the part's entity lists are then the solids' own, one solid's after another
    (each list is built by one depth-first walk of the shape). None otherwise. ``whole``:
    ``shape``'s own counts (:func:`~brepmatch.kernel.topology.entity_counts`), when known."""
    per_solid = np.array([entity_counts(solid) for solid in solids], dtype=np.int64).reshape(-1, 3)
    total = np.array(whole if whole is not None else entity_counts(shape))
    return per_solid if (per_solid.sum(axis=0) == total).all() else None


def _body_pass(solid: object) -> tuple[RawTopology, EntityGraph, Features]:
    index, raw = extract(solid)
    return (raw, *kernel_pass(index, raw))


def joined_raw(raws: list[RawTopology], n_vertices: list[int]) -> RawTopology:
    """The incidence arrays of a part from those of its solids read alone (disjoint, in index
    order; ``n_vertices`` per solid): each solid's indices moved past the solids before it,
    faces marked with their solid."""
    counts = np.array([(len(r.face_reversed), len(r.loop_face), len(r.edge_vertices)) for r in raws]).reshape(-1, 3)
    face0, loop0, edge0 = (np.concatenate([[0], np.cumsum(counts[:, k])[:-1]]).astype(np.int64) for k in range(3))
    vertex0 = np.concatenate([[0], np.cumsum(n_vertices)[:-1]]).astype(np.int64)
    cat = np.concatenate
    return RawTopology(
        face_reversed=cat([r.face_reversed for r in raws]),
        loop_face=cat([r.loop_face + face0[b] for b, r in enumerate(raws)]),
        loop_outer=cat([r.loop_outer for r in raws]),
        coedge_loop=cat([r.coedge_loop + loop0[b] for b, r in enumerate(raws)]),
        coedge_edge=cat([r.coedge_edge + edge0[b] for b, r in enumerate(raws)]),
        coedge_reversed=cat([r.coedge_reversed for r in raws]),
        edge_vertices=cat([np.where(r.edge_vertices >= 0, r.edge_vertices + v0, -1) for r, v0 in zip(raws, vertex0)]),
        edge_degenerate=cat([r.edge_degenerate for r in raws]),
        face_solid=cat([np.full(len(r.face_reversed), b, dtype=np.int64) for b, r in enumerate(raws)]),
    )


def kernel_pass_by_body(
    shape: object, workers: int, whole: tuple[int, int, int] | None = None
) -> tuple[EntityGraph, Features, ShapeIndex | None]:
    """The graph and features of ``shape`` (:func:`kernel_pass`), body by body in ``workers``
    forked processes (each walks its own solid's topology too, the largest solids first) where
    the part has several disjoint solids (:func:`disjoint_solid_counts`) and at least
    :data:`PARALLEL_MIN_FACES` faces; in this process otherwise, where the third item is the
    whole part's index (None after the workers). The same graph and features either way.
    ``whole``: the part's face, edge and vertex counts, when the caller has them."""
    solids = solids_of(shape)
    counts = disjoint_solid_counts(shape, solids, whole) if workers > 1 and len(solids) > 1 else None
    if counts is None or counts[:, 0].sum() < PARALLEL_MIN_FACES:
        index, raw = extract(shape)
        return (*kernel_pass(index, raw), index)
    order = np.argsort(-counts[:, 0], kind="stable").tolist()
    done = fork_map(lambda k: _body_pass(solids[order[k]]), len(solids), workers)
    pieces = [done[k] for k in np.argsort(order).tolist()]
    n_vertices = counts[:, 2].tolist()
    raw = joined_raw([r for r, _, _ in pieces], n_vertices)
    convexity = np.concatenate([g.edge_convexity for _, g, _ in pieces])
    graph = raw_graph(raw, sum(n_vertices), convexity)
    # asked only for a face with neither an edge nor a sample: rare, so the face list is built then
    feats = joined_features(
        [f for _, _, f in pieces], graph, lambda which: sampling.tight_boxes(entity_lists(shape).faces, which)
    )
    return graph, feats, None
