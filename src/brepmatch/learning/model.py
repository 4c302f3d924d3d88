"""The networks: SB-GCN encoder, match-conditioned GAT, and per-type pair scorers.

* :class:`Encoder` — per-type input layers (faces also read their UV grid with a small CNN,
  edges their samples) to ``hidden`` features, then message passing up the hierarchy
  (vertex→edge→loop→face), face–face layers over adjacency, and back down
  (face→loop→edge→vertex); every step residual.
* :class:`Conditioner` — one joint graph of both parts: incidence edges (typed) plus one
  cross-part edge per current match (typed by entity kind), a part flag on every node, and
  ``layers`` graph-attention layers (``heads`` heads) with edge-type messages.
* :class:`Scorer` — per entity type, an MLP on symmetric pair features (the two embeddings,
  their absolute difference and product) plus a few geometric pair features, giving a logit.
  With ``config["shift"]`` it also reads how well a candidate's displacement agrees with the
  displacement of the entity's already-matched neighbours (a stretched or moved region moves
  together; a look-alike feature next door does not).
"""

from __future__ import annotations

from typing import Any, cast

import torch
from torch import nn

from brepmatch.features import layout
from brepmatch.inference import conditioner as np_graph
from brepmatch.inference.conditioner import offsets
from brepmatch.inference.encoder import edge_vertex_incidences as np_edge_vertex_incidences
from brepmatch.inference.scorer import same_kind_neighbours as np_same_kind_neighbours
from brepmatch.inference.weights import EDGE_TYPES, PAIR_FEATURES, SHIFT_FEATURES
from brepmatch.learning.inputs import TYPES, PairTensors, PartTensors
from brepmatch.learning.ops import GATParameters, scatter, softmax
from brepmatch.vocabulary import KINDS, Kind


def mlp(i: int, h: int, o: int) -> nn.Sequential:
    return nn.Sequential(nn.Linear(i, h), nn.SiLU(), nn.Linear(h, o))


def edge_vertex_incidences(p: PartTensors) -> tuple[torch.Tensor, torch.Tensor]:
    """(edge, vertex) index pairs of a part's edge ends, missing ends (-1) left out (see
    :func:`brepmatch.inference.encoder.edge_vertex_incidences`)."""
    e, v = np_edge_vertex_incidences(p.arrays())
    return torch.from_numpy(e), torch.from_numpy(v)


class GridCNN(nn.Module):
    """Reads a face's UV grid (7 × G × G) into a vector."""

    def __init__(self, out: int) -> None:
        super().__init__()
        self.net = nn.Sequential(
            nn.Conv2d(7, 16, 3, padding=1),
            nn.SiLU(),
            nn.Conv2d(16, 32, 3, padding=1, stride=2),
            nn.SiLU(),
            nn.AdaptiveAvgPool2d(1),
            nn.Flatten(),
            nn.Linear(32, out),
        )

    def forward(self, g: torch.Tensor) -> torch.Tensor:
        if g.shape[0] == 0:
            return g.new_zeros((0, cast(nn.Linear, self.net[-1]).out_features))
        return self.net(g)


class Step(nn.Module):
    """h_dst += MLP([h_dst, mean of messages from src])."""

    def __init__(self, h: int) -> None:
        super().__init__()
        self.f = mlp(2 * h, h, h)
        self.norm = nn.LayerNorm(h)

    def forward(
        self, h_src: torch.Tensor, h_dst: torch.Tensor, src_idx: torch.Tensor, dst_idx: torch.Tensor
    ) -> torch.Tensor:
        agg = scatter(h_src[src_idx], dst_idx, h_dst.shape[0], "mean")
        return self.norm(h_dst + self.f(torch.cat([h_dst, agg], dim=1)))


class Encoder(nn.Module):
    def __init__(self, dims: dict[str, int], hidden: int = 64, face_layers: int = 2) -> None:
        super().__init__()
        self.inp = nn.ModuleDict(
            {
                "faces": mlp(dims["faces"], hidden, hidden),
                "loops": mlp(dims["loops"], hidden, hidden),
                "edges": mlp(dims["edges"] + dims["samples"], hidden, hidden),
                "vertices": mlp(dims["vertices"], hidden, hidden),
            }
        )
        self.grid = GridCNN(hidden)
        names = ["v2e", "e2l", "l2f"] + [f"ff{k}" for k in range(face_layers)] + ["f2l", "l2e", "e2v"]
        self.steps = nn.ModuleDict({n: Step(hidden) for n in names})
        self.face_layers = face_layers
        self.hidden = hidden

    def forward(self, p: PartTensors) -> dict[str, torch.Tensor]:
        h = {
            "faces": self.inp["faces"](p.x["faces"]) + self.grid(p.grid),
            "loops": self.inp["loops"](p.x["loops"]),
            "edges": self.inp["edges"](torch.cat([p.x["edges"], p.samples], dim=1)),
            "vertices": self.inp["vertices"](p.x["vertices"]),
        }
        e_of, v_of = edge_vertex_incidences(p)
        s = self.steps
        h["edges"] = s["v2e"](h["vertices"], h["edges"], v_of, e_of)
        h["loops"] = s["e2l"](h["edges"], h["loops"], p.coedge_edge, p.coedge_loop)
        h["faces"] = s["l2f"](h["loops"], h["faces"], torch.arange(p.loop_face.shape[0]), p.loop_face)
        adj = p.face_adjacency
        for k in range(self.face_layers):
            h["faces"] = s[f"ff{k}"](h["faces"], h["faces"], adj[:, 1], adj[:, 0])
        h["loops"] = s["f2l"](h["faces"], h["loops"], p.loop_face, torch.arange(p.loop_face.shape[0]))
        h["edges"] = s["l2e"](h["loops"], h["edges"], p.coedge_loop, p.coedge_edge)
        h["vertices"] = s["e2v"](h["edges"], h["vertices"], e_of, v_of)
        return h


def incidence_edges(p: PartTensors, off: dict[Any, Any], side: str) -> tuple[torch.Tensor, torch.Tensor]:
    """(2, k) edges and (k,) type ids of one part's incidences, both directions (the integer
    bookkeeping is inference's, :func:`brepmatch.inference.conditioner.incidence_edges`)."""
    edges, types = np_graph.incidence_edges(p.arrays(), off, side)
    return torch.from_numpy(edges), torch.from_numpy(types)


def typed_gat(
    conv: GATParameters,
    x: torch.Tensor,
    src: torch.Tensor,
    dst: torch.Tensor,
    etype: torch.Tensor,
) -> torch.Tensor:
    """What PyTorch Geometric's ``GATConv(..., edge_dim=len(EDGE_TYPES), add_self_loops=True,
    fill_value="mean")`` with ``conv``'s parameters computes as ``conv(x, edges,
    one_hot(etype))``, on edges without self loops.

    The same function with the same parameters, computed faster: an edge's attributes are a
    one-hot type, so its attention term ``att_edge · lin_edge(one_hot)`` is a per-type table
    (types × heads) instead of a (edges × 64) product per layer, and a self loop's term (whose
    attributes are the mean of the node's incoming ones) is the mean of its incoming edges'
    terms, as ``lin_edge`` is linear. ``tests/learning/test_model.py`` checks it against
    ``conv``; :func:`brepmatch.inference.conditioner.typed_gat` is the NumPy twin inference
    runs (also on a subset of nodes).
    """
    heads, ch = conv.heads, conv.out_channels
    n = x.shape[0]
    loops = torch.arange(n)
    xs = conv.lin(x).view(n, heads, ch)
    a_src = (xs * conv.att_src).sum(-1)
    a_dst = (xs * conv.att_dst).sum(-1)
    table = (conv.lin_edge.weight.T.reshape(-1, heads, ch) * conv.att_edge).sum(-1)  # (types, heads)
    a_edge = table.index_select(0, etype)
    a_loop = scatter(a_edge, dst, n, "mean")
    s, d = torch.cat([src, loops]), torch.cat([dst, loops])
    alpha = a_src.index_select(0, s) + a_dst.index_select(0, d) + torch.cat([a_edge, a_loop])
    alpha = softmax(nn.functional.leaky_relu(alpha, conv.negative_slope), d, n)
    alpha = nn.functional.dropout(alpha, p=conv.dropout, training=conv.training)
    out = scatter(xs.index_select(0, s) * alpha.unsqueeze(-1), d, n, "sum")
    out = out.view(-1, heads * ch)
    return out if conv.bias is None else out + conv.bias


def match_edges(off: dict[Any, Any], matches: dict[str, torch.Tensor]) -> tuple[torch.Tensor, torch.Tensor]:
    """(2, 2m) joint-graph edges (both directions) and their types for ``matches`` (see
    :func:`brepmatch.inference.conditioner.match_edges`)."""
    edges, types = np_graph.match_edges(off, {cast(Kind, k): v.numpy() for k, v in matches.items()})
    return torch.from_numpy(edges), torch.from_numpy(types)


class Conditioner(nn.Module):
    def __init__(self, hidden: int = 64, layers: int = 4, heads: int = 8) -> None:
        super().__init__()
        self.type_emb = nn.Embedding(len(TYPES), hidden)
        self.side_emb = nn.Embedding(2, hidden)
        self.convs = nn.ModuleList(
            GATParameters(hidden, hidden // heads, heads=heads, edge_dim=len(EDGE_TYPES)) for _ in range(layers)
        )
        self.norms = nn.ModuleList(nn.LayerNorm(hidden) for _ in range(layers))
        self.act = nn.SiLU()

    def initial(self, ha: dict[Any, Any], hb: dict[Any, Any]) -> torch.Tensor:
        """Joint-graph node inputs: a's types then b's, each with its type and part embedding."""
        xs = []
        for side, h in (("a", ha), ("b", hb)):
            for ti, t in enumerate(TYPES):
                xs.append(h[t] + self.type_emb.weight[ti] + self.side_emb.weight[0 if side == "a" else 1])
        return torch.cat(xs)

    def layer(self, k: int, x: torch.Tensor, src: torch.Tensor, dst: torch.Tensor, et: torch.Tensor) -> torch.Tensor:
        """Layer ``k``: residual GAT, SiLU, LayerNorm."""
        return self.norms[k](x + self.act(typed_gat(cast(GATParameters, self.convs[k]), x, src, dst, et)))

    @staticmethod
    def split(
        x: torch.Tensor, ha: dict[Any, Any], hb: dict[Any, Any], off: dict[Any, Any]
    ) -> tuple[dict[Any, Any], dict[Any, Any]]:
        out_a: dict[Any, Any] = {}
        out_b: dict[Any, Any] = {}
        for side, out in (("a", out_a), ("b", out_b)):
            for t in TYPES:
                start = off[(side, t)]
                out[t] = x[start : start + (ha if side == "a" else hb)[t].shape[0]]
        return out_a, out_b

    def forward(
        self,
        ha: dict[Any, Any],
        hb: dict[Any, Any],
        base_edges: torch.Tensor,
        base_types: torch.Tensor,
        off: dict[Any, Any],
        matches: dict[str, torch.Tensor],
    ) -> tuple[dict[Any, Any], dict[Any, Any]]:
        me, mt = match_edges(off, matches)
        edges, types = torch.cat([base_edges, me], dim=1), torch.cat([base_types, mt])
        keep = edges[0] != edges[1]  # as GATConv does (a seam edge makes a face its own neighbour)
        src, dst, et = edges[0, keep], edges[1, keep], types[keep]
        x = self.initial(ha, hb)
        for k in range(len(self.convs)):
            x = self.layer(k, x, src, dst, et)
        return self.split(x, ha, hb, off)


def same_kind_neighbours(p: PartTensors, kind: Kind) -> torch.Tensor:
    """(2, k) directed pairs of distinct neighbours of one kind (see
    :func:`brepmatch.inference.scorer.same_kind_neighbours`). Cached on ``p``."""
    cache = p.__dict__.setdefault("_neighbours", {})
    if kind not in cache:
        cache[kind] = torch.from_numpy(np_same_kind_neighbours(p.arrays(), kind))
    return cache[kind]


def _mean_shift(nbr: torch.Tensor, disp: torch.Tensor, has: torch.Tensor, n: int) -> tuple[torch.Tensor, torch.Tensor]:
    src, dst = nbr[0], nbr[1]
    s = scatter(disp[src] * has[src, None], dst, n, "sum")
    c = scatter(has[src], dst, n, "sum")
    return s / c.clamp(min=1.0)[:, None], (c > 0).float()


def neighbour_shifts(pair: PairTensors, matches: dict[str, torch.Tensor]) -> dict[str, tuple[Any, ...]]:
    """Per kind, for every entity of each part: the mean displacement (updated − original, in
    the pair frame) of its matched same-kind neighbours, and whether it has any."""
    out: dict[str, tuple[Any, ...]] = {}
    for kind in KINDS:
        na, nb = pair.a.pos[kind].shape[0], pair.b.pos[kind].shape[0]
        da, ha = torch.zeros(na, 3), torch.zeros(na)
        db, hb = torch.zeros(nb, 3), torch.zeros(nb)
        m = matches.get(kind)
        if m is not None and m.shape[0]:
            d = pair.b.pos[kind][m[:, 1]] - pair.a.pos[kind][m[:, 0]]
            da[m[:, 0]], ha[m[:, 0]] = d, 1.0
            db[m[:, 1]], hb[m[:, 1]] = d, 1.0
        sa, fa = _mean_shift(same_kind_neighbours(pair.a, kind), da, ha, na)
        sb, fb = _mean_shift(same_kind_neighbours(pair.b, kind), db, hb, nb)
        out[kind] = (sa, fa, sb, fb)
    return out


def shift_features(
    kind: str, pair: PairTensors, shifts: dict[Any, Any], i: torch.Tensor, j: torch.Tensor
) -> torch.Tensor:
    """(k, 4): for each side, whether the entity has matched neighbours and how well the
    candidate's displacement agrees with theirs (1 = within 1e-4 of the frame, 0 = a frame apart)."""
    sa, fa, sb, fb = shifts[kind]
    d = pair.b.pos[kind][j] - pair.a.pos[kind][i]
    agree = lambda dev: (-torch.log10(dev + 1e-4) / 4.0).clamp(0.0, 1.0)  # noqa: E731
    ga = agree((d - sa[i]).norm(dim=1)) * fa[i]
    gb = agree((d - sb[j]).norm(dim=1)) * fb[j]
    return torch.stack([fa[i], ga, fb[j], gb], dim=1)


def pair_features(kind: str, a: PartTensors, b: PartTensors, i: torch.Tensor, j: torch.Tensor) -> torch.Tensor:
    """Geometric features of candidate pairs (k, PAIR_FEATURES[kind]), in the pair frame."""
    d = (a.pos[kind][i] - b.pos[kind][j]).norm(dim=1, keepdim=True)
    if kind == "vertices":
        return d
    lay = layout.FACE if kind == "faces" else layout.EDGE
    size_col = lay["area"].start if kind == "faces" else lay["length"].start
    ax = lay["axis"]
    same = (a.code[kind][i] == b.code[kind][j]).float().unsqueeze(1)
    dot = (a.x[kind][i, ax] * b.x[kind][j, ax]).sum(dim=1, keepdim=True).abs()
    sa, sb = a.x[kind][i, size_col], b.x[kind][j, size_col]
    # sizes as magnitudes: a face whose area integrates negative (a re-encoded boundary) gets a
    # finite ratio, not NaN
    ratio = (torch.log((sa.abs() + 1e-6) / (sb.abs() + 1e-6))).abs().unsqueeze(1)
    origin = lay["origin"]
    do = (a.x[kind][i, origin] - b.x[kind][j, origin]).norm(dim=1, keepdim=True)
    return torch.cat([d, same, dot, ratio, do], dim=1)


class Scorer(nn.Module):
    """Per kind, an MLP on [x, y, |x − y|, x·y, pair features, shift features] of a candidate pair.

    Evaluated in parts that add up to the MLP's first layer: the x and y columns once per entity
    (not once per pair), the pair-feature columns and the bias once per candidate set
    (:meth:`static`; they do not depend on the matches), the rest per call."""

    def __init__(self, hidden: int = 64, extra: int = 0) -> None:
        super().__init__()
        self.hidden = hidden
        self.mlps = nn.ModuleDict(
            {
                k: nn.Sequential(
                    nn.Linear(4 * hidden + PAIR_FEATURES[k] + extra, 2 * hidden),
                    nn.SiLU(),
                    nn.Linear(2 * hidden, hidden),
                    nn.SiLU(),
                    nn.Linear(hidden, 1),
                )
                for k in KINDS
            }
        )

    def _mlp(self, kind: str) -> nn.Sequential:
        return cast(nn.Sequential, self.mlps[kind])

    def static(self, kind: str, feats: torch.Tensor) -> torch.Tensor:
        """(k, 2·hidden): the first layer's pair-feature columns and bias for ``feats``."""
        first, h = cast(nn.Linear, self._mlp(kind)[0]), self.hidden
        return nn.functional.linear(feats, first.weight[:, 4 * h : 4 * h + PAIR_FEATURES[kind]], first.bias)

    def forward(
        self,
        kind: str,
        za: torch.Tensor,
        zb: torch.Tensor,
        i: torch.Tensor,
        j: torch.Tensor,
        static: torch.Tensor,
        dynamic: torch.Tensor | None = None,
    ) -> torch.Tensor:
        """Logits of pairs (za[i], zb[j]); ``static`` from :meth:`static`, ``dynamic`` the shift features."""
        net, h = self._mlp(kind), self.hidden
        w = cast(nn.Linear, net[0]).weight
        x, y = za.index_select(0, i), zb.index_select(0, j)
        rest = [(x - y).abs(), x * y] + ([] if dynamic is None else [dynamic])
        cols = (
            w[:, 2 * h : 4 * h]
            if dynamic is None
            else torch.cat([w[:, 2 * h : 4 * h], w[:, 4 * h + PAIR_FEATURES[kind] :]], 1)
        )
        pre = torch.addmm(static, torch.cat(rest, dim=1), cols.T)
        pre = pre + (za @ w[:, :h].T).index_select(0, i) + (zb @ w[:, h : 2 * h].T).index_select(0, j)
        return net[1:](pre).squeeze(1)


class MatchModel(nn.Module):
    """Encoder + conditioner + scorer; ``config`` is stored beside the weights."""

    def __init__(self, config: dict[Any, Any]) -> None:
        super().__init__()
        self.config = dict(config)
        h = config["hidden"]
        self.encoder = Encoder(config["dims"], h, config.get("face_layers", 2))
        self.conditioner = Conditioner(h, config.get("gat_layers", 4), config.get("heads", 8))
        self.scorer = Scorer(h, SHIFT_FEATURES if config.get("shift") else 0)

    def encode(self, pair: PairTensors) -> Any:
        ha, hb = self.encoder(pair.a), self.encoder(pair.b)
        off = offsets(pair.a, pair.b)
        ea, ta = incidence_edges(pair.a, off, "a")
        eb, tb = incidence_edges(pair.b, off, "b")
        return ha, hb, off, torch.cat([ea, eb], dim=1), torch.cat([ta, tb])

    def condition(self, enc: torch.Tensor, matches: dict[str, torch.Tensor]) -> Any:
        ha, hb, off, edges, types = enc
        if not self.config.get("condition", True):
            return ha, hb
        return self.conditioner(ha, hb, edges, types, off, matches)

    def shifts(self, pair: PairTensors, matches: dict[str, torch.Tensor]) -> dict[Any, Any] | None:
        """Neighbour-shift inputs for :meth:`score` (None when the model does not use them)."""
        if not self.config.get("shift"):
            return None
        return neighbour_shifts(pair, matches if self.config.get("condition", True) else {})

    def static(self, kind: str, pair: PairTensors, i: torch.Tensor, j: torch.Tensor) -> torch.Tensor:
        """The part of the scores of candidates (i, j) that does not depend on the matches; pass
        it to :meth:`score` to score the same candidates over many rounds."""
        return self.scorer.static(kind, pair_features(kind, pair.a, pair.b, i, j))

    def score(
        self,
        kind: str,
        za: dict[str, torch.Tensor],
        zb: dict[str, torch.Tensor],
        pair: PairTensors,
        i: torch.Tensor,
        j: torch.Tensor,
        shifts: dict[Any, Any] | None = None,
        static: torch.Tensor | None = None,
    ) -> torch.Tensor:
        """Logits of candidates (i, j) of ``kind`` given conditioned embeddings and shift inputs."""
        if static is None:
            static = self.static(kind, pair, i, j)
        dyn = None
        if self.config.get("shift"):
            dyn = shift_features(kind, pair, shifts or neighbour_shifts(pair, {}), i, j)
        return self.scorer(kind, za[kind], zb[kind], i, j, static, dyn)
