"""The entity graph of a part: faces, loops, coedges, edges, vertices and their incidences,
as integer numpy arrays (``-1`` means none). Built once from the kernel's topology walk.

Conventions (see also :mod:`brepmatch.kernel.topology` for the index order):

* a loop's coedges are consecutive indices; ``coedge_next``/``coedge_prev`` cycle within it;
* ``coedge_mate`` is the other use of the same edge (for a seam, the other use on the same
  face; for a boundary edge of a sheet, -1; around a non-manifold edge, the next use in index
  order, cyclically);
* ``face_adjacency`` rows are (face, neighbour, edge), one per ordered pair of distinct faces
  sharing an edge, so both directions are present; sorted;
* ``edge_convexity`` codes: 0 convex, 1 concave, 2 smooth (tangent), -1 not defined (boundary,
  non-manifold, seam handled as smooth, degenerate edges -1).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from brepmatch.kernel.samples import RawTopology

CONVEX, CONCAVE, SMOOTH, UNDEFINED = 0, 1, 2, -1
CONVEXITY_NAMES = {CONVEX: "convex", CONCAVE: "concave", SMOOTH: "smooth", UNDEFINED: "undefined"}


@dataclass
class EntityGraph:
    """Incidence arrays of one part; every array is int64 or bool, indexed by entity."""

    face_reversed: np.ndarray  # (F,) bool
    face_solid: np.ndarray  # (F,) solid index, -1 for a face of a sheet
    loop_face: np.ndarray  # (L,)
    loop_outer: np.ndarray  # (L,) bool
    loop_coedge_start: np.ndarray  # (L+1,) CSR offsets into coedges
    coedge_loop: np.ndarray  # (C,)
    coedge_face: np.ndarray  # (C,)
    coedge_edge: np.ndarray  # (C,)
    coedge_reversed: np.ndarray  # (C,) bool: runs against the edge's curve direction
    coedge_next: np.ndarray  # (C,)
    coedge_prev: np.ndarray  # (C,)
    coedge_mate: np.ndarray  # (C,)
    edge_vertices: np.ndarray  # (E, 2) start, end
    edge_degenerate: np.ndarray  # (E,) bool
    edge_seam: np.ndarray  # (E,) bool: used twice by one face
    edge_convexity: np.ndarray  # (E,) int, see module docstring
    face_adjacency: np.ndarray  # (K, 3) face, neighbour, edge
    n_vertices: int

    @property
    def n_faces(self) -> int:
        return len(self.face_reversed)

    @property
    def n_loops(self) -> int:
        return len(self.loop_face)

    @property
    def n_coedges(self) -> int:
        return len(self.coedge_edge)

    @property
    def n_edges(self) -> int:
        return len(self.edge_vertices)

    def counts(self) -> dict[str, int]:
        """Entity counts by type."""
        return {
            "faces": self.n_faces,
            "loops": self.n_loops,
            "coedges": self.n_coedges,
            "edges": self.n_edges,
            "vertices": self.n_vertices,
        }

    def face_edges(self) -> np.ndarray:
        """(k, 2) unique (face, edge) incidence pairs, sorted."""
        return np.unique(np.stack([self.coedge_face, self.coedge_edge], axis=1), axis=0)

    def vertex_edges(self) -> np.ndarray:
        """(k, 2) unique (vertex, edge) incidence pairs, sorted (a closed edge appears once)."""
        e = np.repeat(np.arange(self.n_edges), 2)
        v = self.edge_vertices.reshape(-1)
        keep = v >= 0
        return np.unique(np.stack([v[keep], e[keep]], axis=1), axis=0)

    def vertex_degree(self) -> np.ndarray:
        """(V,) number of edge ends at each vertex (a closed edge counts twice)."""
        v = self.edge_vertices.reshape(-1)
        return np.bincount(v[v >= 0], minlength=self.n_vertices)

    def edge_coedges(self) -> np.ndarray:
        """(E, 2) an edge's first two uses in coedge order, -1 where it has fewer."""
        return first_two_uses(self.coedge_edge, self.n_edges)

    def edge_faces(self) -> np.ndarray:
        """(E, 2) the faces of an edge's first two uses (left = first coedge's face), -1 if none."""
        uses = self.edge_coedges()
        return np.where(uses >= 0, self.coedge_face[np.maximum(uses, 0)], -1)


def first_two_uses(coedge_edge: np.ndarray, n_edges: int) -> np.ndarray:
    """(E, 2) the two lowest coedge indices using each edge, -1 where an edge has fewer uses."""
    out = np.full((n_edges, 2), -1, dtype=np.int64)
    order = np.lexsort((np.arange(len(coedge_edge)), coedge_edge))
    e = coedge_edge[order]
    first = np.r_[True, e[1:] != e[:-1]] if len(e) else np.zeros(0, dtype=bool)
    out[e[first], 0] = order[first]
    second = np.r_[False, first[:-1]] & ~first if len(e) else first
    out[e[second], 1] = order[second]
    return out


def _loop_links(coedge_loop: np.ndarray, n_loops: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Each loop's first coedge (n_loops + 1,) and every coedge's next and previous in its loop."""
    n_co = len(coedge_loop)
    counts = np.bincount(coedge_loop, minlength=n_loops)
    start = np.r_[0, np.cumsum(counts)].astype(np.int64)
    pos = np.arange(n_co) - start[coedge_loop]
    size = counts[coedge_loop]
    return start, start[coedge_loop] + (pos + 1) % size, start[coedge_loop] + (pos - 1) % size


class _Uses(NamedTuple):
    """The coedges of each edge, grouped: ``order`` sorts coedges by edge; group ``g`` starts at
    ``start[g]`` in that order and has ``size[g]`` uses of edge ``edge[g]``."""

    order: np.ndarray
    start: np.ndarray
    size: np.ndarray
    edge: np.ndarray


def _edge_uses(coedge_edge: np.ndarray) -> tuple[_Uses, np.ndarray]:
    """The uses of each edge, and every coedge's mate (the next use of its edge, cyclically;
    -1 for an edge used once)."""
    n_co = len(coedge_edge)
    idx = np.arange(n_co)
    order = np.lexsort((idx, coedge_edge))
    e_sorted = coedge_edge[order]
    new_group = np.r_[True, e_sorted[1:] != e_sorted[:-1]] if n_co else np.zeros(0, dtype=bool)
    gid = np.cumsum(new_group) - 1
    g_start = np.flatnonzero(new_group)
    g_size = np.diff(np.r_[g_start, n_co])
    rank = idx - g_start[gid]
    mate = np.full(n_co, -1, dtype=np.int64)
    multi = g_size[gid] > 1
    mate[order[multi]] = order[(g_start[gid] + (rank + 1) % g_size[gid])[multi]]
    return _Uses(order, g_start, g_size, e_sorted[g_start]), mate


def _seams_and_adjacency(uses: _Uses, coedge_face: np.ndarray, n_e: int) -> tuple[np.ndarray, np.ndarray]:
    """Seam edges (used twice or more by one face) and the face adjacency rows (face, face,
    edge) over every edge between distinct faces, both directions, sorted."""
    seam = np.zeros(n_e, dtype=bool)
    adjacency = []
    pairs = np.flatnonzero(uses.size == 2)
    a, b = uses.order[uses.start[pairs]], uses.order[uses.start[pairs] + 1]
    fa, fb, ge = coedge_face[a], coedge_face[b], uses.edge[pairs]
    seam[ge[fa == fb]] = True
    two = fa != fb
    adjacency.append(np.stack([fa[two], fb[two], ge[two]], axis=1))
    adjacency.append(np.stack([fb[two], fa[two], ge[two]], axis=1))
    for g in np.flatnonzero(uses.size > 2):  # non-manifold edges
        faces = coedge_face[uses.order[uses.start[g] : uses.start[g] + uses.size[g]]]
        distinct = np.unique(faces)
        if len(distinct) < len(faces):
            seam[uses.edge[g]] = True
        rows = [(f, h, uses.edge[g]) for f in distinct for h in distinct if f != h]
        adjacency.append(np.array(rows, dtype=np.int64).reshape(-1, 3))
    adj = np.concatenate(adjacency).astype(np.int64).reshape(-1, 3)
    return seam, adj[np.lexsort((adj[:, 2], adj[:, 1], adj[:, 0]))] if len(adj) else adj


def build_graph(
    loop_face: np.ndarray,
    loop_outer: np.ndarray,
    coedge_loop: np.ndarray,
    coedge_edge: np.ndarray,
    coedge_reversed: np.ndarray,
    edge_vertices: np.ndarray,
    edge_degenerate: np.ndarray,
    face_reversed: np.ndarray,
    face_solid: np.ndarray,
    n_vertices: int,
    edge_convexity: np.ndarray | None = None,
) -> EntityGraph:
    """Derive next/prev/mate, seams and face adjacency from the raw incidences.

    ``coedge_loop`` must be non-decreasing (each loop's coedges consecutive, in loop order).
    """
    n_co, n_e = len(coedge_edge), len(edge_vertices)
    if n_co and np.any(np.diff(coedge_loop) < 0):
        raise ValueError("coedges must be grouped by loop")
    start, nxt, prv = _loop_links(coedge_loop, len(loop_face))
    coedge_face = loop_face[coedge_loop] if n_co else np.zeros(0, dtype=np.int64)
    uses, mate = _edge_uses(coedge_edge)
    seam, adj = _seams_and_adjacency(uses, coedge_face, n_e)
    if edge_convexity is None:
        edge_convexity = np.full(n_e, UNDEFINED, dtype=np.int64)
    return EntityGraph(
        face_reversed=face_reversed,
        face_solid=face_solid,
        loop_face=loop_face,
        loop_outer=loop_outer,
        loop_coedge_start=start,
        coedge_loop=coedge_loop,
        coedge_face=coedge_face,
        coedge_edge=coedge_edge,
        coedge_reversed=coedge_reversed,
        coedge_next=nxt,
        coedge_prev=prv,
        coedge_mate=mate,
        edge_vertices=edge_vertices,
        edge_degenerate=edge_degenerate,
        edge_seam=seam,
        edge_convexity=edge_convexity,
        face_adjacency=adj,
        n_vertices=n_vertices,
    )


def raw_graph(raw: RawTopology, n_vertices: int, edge_convexity: np.ndarray | None = None) -> EntityGraph:
    """:func:`build_graph` from the kernel's topology walk (:class:`~brepmatch.kernel.samples.RawTopology`)."""
    return build_graph(
        raw.loop_face,
        raw.loop_outer,
        raw.coedge_loop,
        raw.coedge_edge,
        raw.coedge_reversed,
        raw.edge_vertices,
        raw.edge_degenerate,
        raw.face_reversed,
        raw.face_solid,
        n_vertices,
        edge_convexity,
    )


class SubGraph(NamedTuple):
    """Part of a graph as a graph of its own (:func:`sub_graph`) and, per entity type, the
    index in the whole graph of each of its entities."""

    graph: EntityGraph
    faces: np.ndarray
    loops: np.ndarray
    coedges: np.ndarray
    edges: np.ndarray
    vertices: np.ndarray


def _renumbered(keep: np.ndarray, n: int) -> np.ndarray:
    """(n + 1,) new index of each old one (-1 where dropped); entry ``n`` maps -1 to -1."""
    out = np.full(n + 1, -1, dtype=np.int64)
    out[keep] = np.arange(len(keep))
    return out


def sub_graph(g: EntityGraph, faces: np.ndarray, edges: np.ndarray, vertices: np.ndarray, solid: int) -> SubGraph:
    """The graph of ``faces`` with their loops and coedges, ``edges`` and ``vertices`` (sorted
    whole-graph indices; every edge a kept coedge uses and every vertex a kept edge ends at
    must be kept), renumbered in whole-graph order, as :func:`build_graph` makes it from
    those entities alone; ``solid``: the new ``face_solid`` of every face (0, or -1 for a sheet).
    Convexity is kept (it depends only on an edge's two faces)."""
    faces, edges, vertices = (np.asarray(x, dtype=np.int64) for x in (faces, edges, vertices))
    fmap = _renumbered(faces, g.n_faces)
    loops = np.flatnonzero(fmap[g.loop_face] >= 0)
    lmap = _renumbered(loops, g.n_loops)
    coedges = np.flatnonzero(lmap[g.coedge_loop] >= 0)
    emap, vmap = _renumbered(edges, g.n_edges), _renumbered(vertices, g.n_vertices)
    coedge_edge = emap[g.coedge_edge[coedges]]
    edge_vertices = vmap[g.edge_vertices[edges]]
    missing = (coedge_edge < 0).any() or (edge_vertices[g.edge_vertices[edges] >= 0] < 0).any()
    if missing:
        raise ValueError("a kept coedge or edge uses an entity that is not kept")
    sub = build_graph(
        fmap[g.loop_face[loops]],
        g.loop_outer[loops],
        lmap[g.coedge_loop[coedges]],
        coedge_edge,
        g.coedge_reversed[coedges],
        edge_vertices,
        g.edge_degenerate[edges],
        g.face_reversed[faces],
        np.full(len(faces), solid, dtype=np.int64),
        len(vertices),
        g.edge_convexity[edges],
    )
    return SubGraph(sub, faces, loops, coedges, edges, vertices)
