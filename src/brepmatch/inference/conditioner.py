"""The match-conditioned GAT's forward pass (:class:`brepmatch.learning.model.Conditioner`):
one joint graph of both parts (typed incidence edges, one cross-part edge per current match),
residual multi-head graph-attention layers, and :class:`ConditionState`, which recomputes only
what new matches can change."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np

from brepmatch.inference.arrays import TYPES, PartArrays
from brepmatch.inference.encoder import edge_vertex_incidences
from brepmatch.inference.ops import group_softmax, layer_norm, leaky_relu, scatter_mean, scatter_sum, silu
from brepmatch.inference.weights import EDGE_TYPES, Params
from brepmatch.vocabulary import KINDS, Kind

Embeddings = dict[str, np.ndarray]
#: per entity kind, (m, 2) int64 (original, updated) pairs
PerKind = dict[Kind, np.ndarray]
#: (side, type) → first row of that block in the joint graph; ("end", "") → the node count
Offsets = dict[tuple[str, str], int]


class Counted(Protocol):
    """A part's inputs that can say how many nodes of each type it has (arrays or tensors)."""

    def counts(self) -> dict[str, int]: ...


def offsets(a: Counted, b: Counted) -> Offsets:
    """Node offsets of (part, type) in the joint graph: a's types, then b's."""
    off, at = {}, 0
    for side, part in (("a", a), ("b", b)):
        for t in TYPES:
            off[(side, t)] = at
            at += part.counts()[t]
    off[("end", "")] = at
    return off


def incidence_edges(part: PartArrays, off: Offsets, side: str) -> tuple[np.ndarray, np.ndarray]:
    """(2, k) edges and (k,) type ids of one part's incidences, both directions."""
    o = {t: off[(side, t)] for t in TYPES}
    lf = part.loop_face
    loops = np.arange(lf.shape[0])
    e, v = edge_vertex_incidences(part)
    adj = part.face_adjacency
    ce, cl = part.coedge_edge, part.coedge_loop
    pairs = [
        (loops + o["loops"], lf + o["faces"]),
        (lf + o["faces"], loops + o["loops"]),
        (ce + o["edges"], cl + o["loops"]),
        (cl + o["loops"], ce + o["edges"]),
        (v + o["vertices"], e + o["edges"]),
        (e + o["edges"], v + o["vertices"]),
        (adj[:, 0] + o["faces"], adj[:, 1] + o["faces"]),
    ]
    src = np.concatenate([s for s, _ in pairs])
    dst = np.concatenate([d for _, d in pairs])
    typ = np.concatenate([np.full(s.shape[0], t, dtype=np.int64) for t, (s, _) in enumerate(pairs)])
    return np.stack([src, dst]).astype(np.int64), typ


def match_edges(off: Offsets, matches: PerKind) -> tuple[np.ndarray, np.ndarray]:
    """(2, 2m) joint-graph edges (both directions) and their types for ``matches``
    ((m, 2) (original, updated) pairs per kind)."""
    edges, types = [np.zeros((2, 0), dtype=np.int64)], [np.zeros(0, dtype=np.int64)]
    for kind in KINDS:
        m = matches.get(kind)
        if m is not None and m.shape[0]:
            s = m[:, 0] + off[("a", kind)]
            d = m[:, 1] + off[("b", kind)]
            edges.append(np.stack([np.concatenate([s, d]), np.concatenate([d, s])]))
            types.append(np.full(2 * m.shape[0], EDGE_TYPES.index(f"match:{kind}"), dtype=np.int64))
    return np.concatenate(edges, axis=1), np.concatenate(types)


@dataclass(frozen=True)
class Gat:
    """One graph-attention layer's weights (PyTorch Geometric's ``GATConv`` names)."""

    lin: np.ndarray  # (heads·ch, in)
    att_src: np.ndarray  # (in, heads): the source attention term of x is x @ att_src
    att_dst: np.ndarray  # (in, heads)
    table: np.ndarray  # (edge types, heads): att_edge · lin_edge(one_hot(type))
    bias: np.ndarray  # (heads·ch,)
    heads: int
    negative_slope: float = 0.2

    @classmethod
    def of(cls, p: Params, k: int, heads: int) -> Gat:
        c = f"conditioner.convs.{k}"
        ch = p[f"{c}.lin.weight"].shape[0] // heads
        lin = p[f"{c}.lin.weight"]
        table = (p[f"{c}.lin_edge.weight"].T.reshape(-1, heads, ch) * p[f"{c}.att_edge"]).sum(-1)
        # (x lin^T)[h, c] · att[h, c] summed over c is x · (lin^T att): one (in, heads) matrix
        att = [(lin.T.reshape(-1, heads, ch) * p[f"{c}.{a}"]).sum(-1) for a in ("att_src", "att_dst")]
        return cls(lin, att[0], att[1], table, p[f"{c}.bias"], heads)


def _local(nodes: np.ndarray, src: np.ndarray, dst: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, int]:
    """Renumber the rows a subset of nodes needs (the nodes, then their sources) 0..n-1:
    (rows, local src, local dst, n), for the edges into ``nodes`` only."""
    extra = np.zeros_like(nodes)
    extra[src] = True
    extra &= ~nodes
    rows = np.concatenate([np.flatnonzero(nodes), np.flatnonzero(extra)])
    local = np.empty(nodes.shape[0], dtype=np.int64)
    local[rows] = np.arange(rows.shape[0])
    return rows, local[src], local[dst], rows.shape[0]


def typed_gat(
    conv: Gat, x: np.ndarray, src: np.ndarray, dst: np.ndarray, etype: np.ndarray, nodes: np.ndarray | None = None
) -> np.ndarray:
    """What ``GATConv(..., edge_dim=len(EDGE_TYPES), add_self_loops=True, fill_value="mean")``
    computes on edges without self loops (see :func:`brepmatch.learning.model.typed_gat`);
    with ``nodes`` (a boolean mask) only those nodes' rows, in index order."""
    heads = conv.heads
    if nodes is None:
        n = x.shape[0]
        loops = np.arange(n)
        xn = x
    else:
        keep = nodes[dst]
        etype = etype[keep]
        rows, src, dst, n = _local(nodes, src[keep], dst[keep])
        loops = np.arange(int(nodes.sum()))
        xn = x[rows]
    xs = (xn @ conv.lin.T).reshape(n, heads, -1)
    a_src, a_dst = xn @ conv.att_src, xn @ conv.att_dst
    a_edge = conv.table[etype]
    a_loop = scatter_mean(a_edge, dst, n)[loops]
    s, d = np.concatenate([src, loops]), np.concatenate([dst, loops])
    alpha = a_src[s] + a_dst[d] + np.concatenate([a_edge, a_loop])
    alpha = group_softmax(leaky_relu(alpha, conv.negative_slope), d, n)
    out = scatter_sum(xs[s] * alpha[:, :, None], d, loops.shape[0])
    return out.reshape(out.shape[0], -1) + conv.bias


@dataclass(frozen=True)
class Conditioner:
    """The conditioner's weights: type and part embeddings, GAT layers, layer norms."""

    type_emb: np.ndarray  # (len(TYPES), hidden)
    side_emb: np.ndarray  # (2, hidden)
    convs: tuple[Gat, ...]
    norms: tuple[tuple[np.ndarray, np.ndarray], ...]

    @classmethod
    def of(cls, p: Params, layers: int, heads: int) -> Conditioner:
        convs = tuple(Gat.of(p, k, heads) for k in range(layers))
        norms = tuple((p[f"conditioner.norms.{k}.weight"], p[f"conditioner.norms.{k}.bias"]) for k in range(layers))
        return cls(p["conditioner.type_emb.weight"], p["conditioner.side_emb.weight"], convs, norms)

    def initial(self, ha: Embeddings, hb: Embeddings) -> np.ndarray:
        """Joint-graph node inputs: a's types then b's, each with its type and part embedding."""
        xs = [
            h[t] + self.type_emb[ti] + self.side_emb[si] for si, h in enumerate((ha, hb)) for ti, t in enumerate(TYPES)
        ]
        return np.concatenate(xs).astype(np.float32, copy=False)

    def layer(
        self, k: int, x: np.ndarray, src: np.ndarray, dst: np.ndarray, et: np.ndarray, nodes: np.ndarray | None = None
    ) -> np.ndarray:
        """Layer ``k`` (residual GAT, SiLU, LayerNorm); with ``nodes``, only those rows, in order."""
        out = typed_gat(self.convs[k], x, src, dst, et, nodes)
        if nodes is not None:
            x = x[nodes]
        return layer_norm(x + silu(out), *self.norms[k])


def split(x: np.ndarray, ha: Embeddings, hb: Embeddings, off: Offsets) -> tuple[Embeddings, Embeddings]:
    """The rows of joint-graph array ``x`` per type of each part."""
    out_a: Embeddings = {}
    out_b: Embeddings = {}
    for side, out, h in (("a", out_a, ha), ("b", out_b, hb)):
        for t in TYPES:
            start = off[(side, t)]
            out[t] = x[start : start + h[t].shape[0]]
    return out_a, out_b


@dataclass(frozen=True)
class Encoding:
    """Both parts encoded: embeddings per type, joint-graph offsets and incidence edges."""

    ha: Embeddings
    hb: Embeddings
    off: Offsets
    edges: np.ndarray  # (2, k)
    types: np.ndarray  # (k,)


class ConditionState:
    """The conditioner's layer outputs for a growing set of matches, for iterative inference.

    :meth:`add` takes the matches added since the last call and recomputes only what they can
    change: adding the edge u–v changes layer 1 at u and v, and layer k at the nodes within
    k − 1 hops of them (a node's output depends only on its inputs and the edges into it), so
    the outputs equal a full pass on all the matches so far (to float rounding;
    ``tests/inference/test_network.py`` checks it). A round that adds a few matches then costs
    only the nodes they reach (on a 500-face pair about half the joint graph, since a large
    face neighbours many others).
    """

    def __init__(self, cond: Conditioner, enc: Encoding, matches: PerKind) -> None:
        self.cond, self.enc = cond, enc
        me, mt = match_edges(enc.off, matches)
        edges, types = np.concatenate([enc.edges, me], axis=1), np.concatenate([enc.types, mt])
        keep = edges[0] != edges[1]  # as GATConv does (a seam edge makes a face its own neighbour)
        self.src, self.dst, self.et = edges[0, keep], edges[1, keep], types[keep]
        self.xs = [cond.initial(enc.ha, enc.hb)]
        for k in range(len(cond.convs)):
            self.xs.append(cond.layer(k, self.xs[-1], self.src, self.dst, self.et))
        self.reach: list[np.ndarray] = []

    def add(self, matches: PerKind) -> np.ndarray:
        """Condition also on ``matches`` (new pairs per kind); returns the mask of joint-graph
        nodes whose output changed. ``self.reach[h]`` is then the mask of the nodes within
        ``h`` hops of the new matches (``h`` < the number of layers)."""
        n = self.xs[0].shape[0]
        me, mt = match_edges(self.enc.off, matches)
        dirty = np.zeros(n, dtype=bool)
        self.reach = [dirty] * len(self.cond.convs)
        if me.shape[1] == 0:
            return dirty
        self.src = np.concatenate([self.src, me[0]])
        self.dst = np.concatenate([self.dst, me[1]])
        self.et = np.concatenate([self.et, mt])
        dirty = dirty.copy()
        dirty[me.reshape(-1)] = True
        for k in range(len(self.cond.convs)):
            if k:  # the nodes fed by a node whose input to this layer changed
                grown = dirty.copy()
                grown[self.dst[dirty[self.src]]] = True
                dirty = grown
            self.reach[k] = dirty
            x = self.xs[k + 1].copy()
            x[dirty] = self.cond.layer(k, self.xs[k], self.src, self.dst, self.et, dirty)
            self.xs[k + 1] = x
        return dirty

    def outputs(self) -> tuple[Embeddings, Embeddings]:
        """(za, zb): the conditioned embeddings per type of each part."""
        return split(self.xs[-1], self.enc.ha, self.enc.hb, self.enc.off)
