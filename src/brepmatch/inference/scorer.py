"""The pair scorers' forward pass (:class:`brepmatch.learning.model.Scorer`): per entity kind,
an MLP on [x, y, |x − y|, x·y, pair features, neighbour-shift features] of a candidate pair,
evaluated in parts that add up to the MLP's first layer (the x and y columns once per
entity, the pair-feature columns and the bias once per candidate set)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from brepmatch.features import layout
from brepmatch.inference.arrays import PairArrays, PartArrays
from brepmatch.inference.encoder import edge_vertex_incidences
from brepmatch.inference.ops import linear, scatter_sum, silu
from brepmatch.inference.weights import PAIR_FEATURES, Params
from brepmatch.vocabulary import KINDS, Kind


@dataclass(frozen=True)
class Shift:
    """Per entity of each part, the mean displacement (updated − original, in the pair frame)
    of its matched same-kind neighbours, and 1.0 where it has any (else 0.0)."""

    mean_a: np.ndarray  # (na, 3)
    has_a: np.ndarray  # (na,)
    mean_b: np.ndarray  # (nb, 3)
    has_b: np.ndarray  # (nb,)


Shifts = dict[Kind, Shift]


def _unique_pairs(pairs: np.ndarray, n: int) -> np.ndarray:
    """Distinct columns of (2, k) ``pairs`` of indices < n, sorted by (first, second)."""
    key = np.unique(pairs[0] * max(n, 1) + pairs[1])
    return np.stack([key // max(n, 1), key % max(n, 1)])


def same_kind_neighbours(part: PartArrays, kind: Kind) -> np.ndarray:
    """(2, k) directed pairs of distinct neighbours of one kind: faces sharing an edge, edges
    sharing a vertex, vertices sharing an edge; sorted, without repeats."""
    ev = part.edge_vertices
    if kind == "faces":
        pairs, n = part.face_adjacency.T, part.x["faces"].shape[0]
    elif kind == "vertices":
        pairs, n = ev[(ev >= 0).all(axis=1)].T, part.x["vertices"].shape[0]
    else:  # edges sharing a vertex: every pair of the edges at each vertex
        e, v = edge_vertex_incidences(part)
        order = np.argsort(v, kind="stable")
        e, v = e[order], v[order]
        starts = np.searchsorted(v, v, side="left")
        reps = np.searchsorted(v, v, side="right") - starts
        src = np.repeat(e, reps)
        first = np.repeat(starts, reps)
        within = np.arange(int(reps.sum())) - np.repeat(np.cumsum(reps) - reps, reps)
        pairs, n = np.stack([src, e[first + within]]), part.x["edges"].shape[0]
    pairs = pairs.reshape(2, -1).astype(np.int64)
    pairs = np.concatenate([pairs, pairs[::-1]], axis=1)
    pairs = pairs[:, pairs[0] != pairs[1]]
    return _unique_pairs(pairs, n) if pairs.shape[1] else pairs


def _mean_shift(nbr: np.ndarray, disp: np.ndarray, has: np.ndarray, n: int) -> tuple[np.ndarray, np.ndarray]:
    src, dst = nbr[0], nbr[1]
    s = scatter_sum(disp[src] * has[src, None], dst, n)
    c = scatter_sum(has[src], dst, n)
    return s / np.maximum(c, 1.0)[:, None], (c > 0).astype(np.float32)


def neighbour_shifts(
    pair: PairArrays, neighbours: dict[Kind, tuple[np.ndarray, np.ndarray]], matches: dict[Kind, np.ndarray]
) -> Shifts:
    """Per kind, the :class:`Shift` of every entity given ``matches`` ((m, 2) pairs per kind);
    ``neighbours[kind]`` is the (a, b) pair of :func:`same_kind_neighbours`."""
    out: Shifts = {}
    for kind in KINDS:
        pa, pb = pair.a.pos[kind], pair.b.pos[kind]
        da, ha = np.zeros((pa.shape[0], 3), np.float32), np.zeros(pa.shape[0], np.float32)
        db, hb = np.zeros((pb.shape[0], 3), np.float32), np.zeros(pb.shape[0], np.float32)
        m = matches.get(kind)
        if m is not None and m.shape[0]:
            d = pb[m[:, 1]] - pa[m[:, 0]]
            da[m[:, 0]], ha[m[:, 0]] = d, 1.0
            db[m[:, 1]], hb[m[:, 1]] = d, 1.0
        sa, fa = _mean_shift(neighbours[kind][0], da, ha, pa.shape[0])
        sb, fb = _mean_shift(neighbours[kind][1], db, hb, pb.shape[0])
        out[kind] = Shift(sa, fa, sb, fb)
    return out


def _agree(dev: np.ndarray) -> np.ndarray:
    """1 where a displacement is within 1e-4 of the frame of its neighbours', 0 a frame apart."""
    return np.clip(-np.log10(dev + np.float32(1e-4)) / np.float32(4.0), 0.0, 1.0)


def shift_features(kind: Kind, pair: PairArrays, shifts: Shifts, i: np.ndarray, j: np.ndarray) -> np.ndarray:
    """(k, 4): for each side, whether the entity has matched neighbours and how well the
    candidate's displacement agrees with theirs."""
    s = shifts[kind]
    d = pair.b.pos[kind][j] - pair.a.pos[kind][i]
    ga = _agree(np.linalg.norm(d - s.mean_a[i], axis=1)) * s.has_a[i]
    gb = _agree(np.linalg.norm(d - s.mean_b[j], axis=1)) * s.has_b[j]
    return np.stack([s.has_a[i], ga, s.has_b[j], gb], axis=1).astype(np.float32)


def pair_features(kind: Kind, a: PartArrays, b: PartArrays, i: np.ndarray, j: np.ndarray) -> np.ndarray:
    """Geometric features of candidate pairs (k, PAIR_FEATURES[kind]), in the pair frame."""
    d = np.linalg.norm(a.pos[kind][i] - b.pos[kind][j], axis=1, keepdims=True)
    if kind == "vertices":
        return d.astype(np.float32)
    lay = layout.FACE if kind == "faces" else layout.EDGE
    size_col = lay["area"].start if kind == "faces" else lay["length"].start
    ax, origin = lay["axis"], lay["origin"]
    xa, xb = a.x[kind], b.x[kind]
    same = (a.code[kind][i] == b.code[kind][j]).astype(np.float32)[:, None]
    dot = np.abs((xa[i, ax] * xb[j, ax]).sum(axis=1, keepdims=True))
    eps = np.float32(1e-6)
    # sizes as magnitudes: a face whose area integrates negative (a re-encoded boundary) gets a
    # finite ratio, not NaN
    ratio = np.abs(np.log((np.abs(xa[i, size_col]) + eps) / (np.abs(xb[j, size_col]) + eps)))[:, None]
    do = np.linalg.norm(xa[i, origin] - xb[j, origin], axis=1, keepdims=True)
    return np.concatenate([d, same, dot, ratio, do], axis=1).astype(np.float32)


@dataclass(frozen=True)
class Scorer:
    """The per-kind scoring MLPs' weights (three linear layers each)."""

    layers: dict[Kind, tuple[tuple[np.ndarray, np.ndarray], ...]]
    hidden: int

    @classmethod
    def of(cls, p: Params, hidden: int) -> Scorer:
        lay = {
            k: tuple((p[f"scorer.mlps.{k}.{n}.weight"], p[f"scorer.mlps.{k}.{n}.bias"]) for n in (0, 2, 4))
            for k in KINDS
        }
        return cls(lay, hidden)

    def static(self, kind: Kind, feats: np.ndarray) -> np.ndarray:
        """(k, 2·hidden): the first layer's pair-feature columns and bias for ``feats``."""
        (w, b), h = self.layers[kind][0], self.hidden
        return linear(feats, w[:, 4 * h : 4 * h + PAIR_FEATURES[kind]], b)

    def logits(
        self,
        kind: Kind,
        za: np.ndarray,
        zb: np.ndarray,
        i: np.ndarray,
        j: np.ndarray,
        static: np.ndarray,
        dynamic: np.ndarray | None = None,
    ) -> np.ndarray:
        """Logits (k,) of pairs (za[i], zb[j]); ``dynamic`` the shift features, if any."""
        (w, _), h = self.layers[kind][0], self.hidden
        x, y = za[i], zb[j]
        rest = [np.abs(x - y), x * y] + ([] if dynamic is None else [dynamic])
        cols = (
            w[:, 2 * h : 4 * h]
            if dynamic is None
            else np.concatenate([w[:, 2 * h : 4 * h], w[:, 4 * h + PAIR_FEATURES[kind] :]], 1)
        )
        pre = static + np.concatenate(rest, axis=1) @ cols.T
        pre = pre + (za @ w[:, :h].T)[i] + (zb @ w[:, h : 2 * h].T)[j]
        (w1, b1), (w2, b2) = self.layers[kind][1], self.layers[kind][2]
        return linear(silu(linear(silu(pre), w1, b1)), w2, b2)[:, 0]
