"""Iterative greedy inference with a trained model (``brepmatch match --method model``).

Seed with exact matches (and the user's seeds), encode both parts once, then repeat: condition
on the current matches (only the GAT and the scorers re-run), score the candidate pairs of
unmatched entities, and accept the best pairs; stop when the best probability falls below the
threshold.

Each round re-runs only what the new matches can change: the conditioner's layers at the
nodes within reach of the new cross-part edges (:class:`~brepmatch.inference.conditioner.ConditionState`)
and the scores of the candidates whose conditioned embeddings or neighbour shifts changed; the
other candidates keep their scores, which a full pass would reproduce (to float rounding). The
candidates' match-independent score terms are computed once. By default a candidate scoring
below ``DEFAULT_LAZY`` is rescored only when a new match lands within ``LAZY_HOPS`` hops of it
(a near-zero score rises when the matches next to it change, not when a far one nudges its
embedding); on 60 val pairs this changed no match.

Accepting one pair per round costs one GAT pass per accepted pair (thousands on a large part).
A round therefore accepts up to ``max(MIN_BATCH, ROUND_FRACTION × free entities)`` pairs, in
order of decreasing probability, taking only pairs that are *mutually best* (no other free
candidate of either entity scores higher), so a round never accepts a pair that an earlier
acceptance in the same round could have changed the ranking of by competing for the same
entity. ``batch=1`` gives the one-pair-per-round greedy of the paper;
``benchmarks/model_checks.py`` compares the two.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Literal

import numpy as np

from brepmatch.inference.arrays import pair_arrays
from brepmatch.inference.candidates import candidates, shifted_candidates
from brepmatch.inference.conditioner import split
from brepmatch.inference.defaults import DEFAULT_MARGIN, DEFAULT_THRESHOLD
from brepmatch.inference.network import Network
from brepmatch.inference.ops import scatter_max, scatter_sum
from brepmatch.inference.scorer import Shift
from brepmatch.matching.closure import edge_closure, vertex_closure
from brepmatch.matching.result import Match, Matches
from brepmatch.vocabulary import KINDS, Kind

#: a pair a round may accept: (score, kind, original, updated)
Row = tuple[float, Kind, int, int]
#: when the search matches the sole edge between two matched faces (:mod:`brepmatch.matching.closure`):
#: never, after every round (closed edges condition the later rounds), or once when it stops
Closure = Literal["off", "rounds", "end", "end-vertices"]

if TYPE_CHECKING:
    from brepmatch.loading.part import Part

ROUND_FRACTION = 0.1
MIN_BATCH = 4
MAX_ROUNDS = 10_000
#: candidates scoring below this are rescored only when a new match is within LAZY_HOPS of them
#: (0: rescore every candidate whose inputs changed); measured to change no match on val
DEFAULT_LAZY = 1e-3
LAZY_HOPS = 2


def runner_up(p: np.ndarray, idx: np.ndarray, n: int) -> np.ndarray:
    """For each candidate, the best score among the *other* candidates of its entity (0 if none)."""
    best = scatter_max(p, idx, n)
    is_best = p >= best[idx]
    ties = scatter_sum(is_best.astype(np.float32), idx, n)
    second = scatter_max(np.where(is_best, np.float32(0.0), p), idx, n)
    second = np.where(ties > 1, best, second)
    return np.where(is_best, second[idx], best[idx])


def _pairs(ms: list[Match]) -> np.ndarray:
    return np.array([(m.original, m.updated) for m in ms], dtype=np.int64).reshape(-1, 2)


def _moved(old: Shift, new: Shift) -> tuple[np.ndarray, np.ndarray]:
    """Entities of each part whose neighbour-shift inputs (mean shift, has-neighbours) differ."""
    a = (old.mean_a != new.mean_a).any(axis=1) | (old.has_a != new.has_a)
    b = (old.mean_b != new.mean_b).any(axis=1) | (old.has_b != new.has_b)
    return a, b


def _mutual_best(p: np.ndarray, i: np.ndarray, j: np.ndarray, na: int, nb: int) -> np.ndarray:
    """Mask of candidates that are the highest-scoring free candidate of both their entities."""
    return (p >= scatter_max(p, i, na)[i]) & (p >= scatter_max(p, j, nb)[j])


def eligible(
    p: np.ndarray, c: np.ndarray, na: int, nb: int, threshold: float, margin: float, mutual: bool
) -> np.ndarray:
    """Mask of the candidates ``c`` (free pairs, scores ``p``) a round may accept: at least
    ``threshold``, ahead of every rival candidate of either entity by ``margin``, and (with
    ``mutual``) the best candidate of both entities. Dropping candidates below ``threshold -
    margin`` beforehand does not change the answer for the others."""
    keep = p >= threshold
    if margin > 0:
        keep &= p - np.maximum(runner_up(p, c[:, 0], na), runner_up(p, c[:, 1], nb)) >= margin
    if mutual:
        keep &= _mutual_best(p, c[:, 0], c[:, 1], na, nb)
    return keep


class _Rows:
    """An array grown by appending rows (capacity doubles, so appends do not copy it all)."""

    def __init__(self, a: np.ndarray) -> None:
        self.buf, self.n = a, a.shape[0]

    def append(self, x: np.ndarray) -> None:
        if self.n + x.shape[0] > self.buf.shape[0]:
            size = max(2 * self.buf.shape[0], self.n + x.shape[0], 16)
            grown = np.empty((size,) + self.buf.shape[1:], dtype=self.buf.dtype)
            grown[: self.n] = self.buf[: self.n]
            self.buf = grown
        self.buf[self.n : self.n + x.shape[0]] = x
        self.n += x.shape[0]

    @property
    def a(self) -> np.ndarray:
        """The rows so far (a view: writing into it writes the buffer)."""
        return self.buf[: self.n]


class _Search:
    """The state of one iterative inference: candidates and their last scores per kind, which
    entities are taken, the matches so far and the conditioner's state on them. Its steps:
    :meth:`select` the pairs a round may accept, :meth:`accept` them, :meth:`rescore` what the
    new matches can change, :meth:`grow` the shift-predicted candidates."""

    def __init__(
        self,
        net: Network,
        original: Part,
        updated: Part,
        base: Matches,
        threshold: float,
        condition: bool,
        both_sides: bool = False,
    ):
        self.net, self.condition = net, condition
        self.parts = (original, updated)
        self.pair = pair = pair_arrays(original, updated)
        self.nbrs = net.neighbours(pair) if net.uses_shift else {}
        self.enc = enc = net.encode(pair)
        self.counts = {k: (pair.a.counts()[k], pair.b.counts()[k]) for k in KINDS}
        self.cand = {
            k: candidates(pair.a.pos[k], pair.b.pos[k], enc.ha[k], enc.hb[k], both_sides=both_sides) for k in KINDS
        }
        self.static = {k: net.static(k, pair, c[:, 0], c[:, 1]) for k, c in self.cand.items()}
        self.out = Matches(list(base.faces), list(base.edges), list(base.vertices), method="model", threshold=threshold)
        self.used_a = {k: np.zeros(self.counts[k][0], dtype=bool) for k in KINDS}
        self.used_b = {k: np.zeros(self.counts[k][1], dtype=bool) for k in KINDS}
        for k in KINDS:
            for m in self.out.of(k):
                self.used_a[k][m.original] = True
                self.used_b[k][m.updated] = True
        self.prior = {k: _pairs(self.out.of(k)) for k in KINDS} if condition else {}
        self.state = net.condition_state(enc, self.prior)  # None when the model does not condition
        self.za, self.zb = self.state.outputs() if self.state is not None else (enc.ha, enc.hb)
        self.shifts = net.shifts(pair, self.nbrs, self.prior)
        # scores of every candidate, kept across rounds; a round rescores only the candidates
        # whose inputs (conditioned embeddings or neighbour shifts) changed
        self.prob = {k: self._score(k, c[:, 0], c[:, 1], self.static[k]) for k, c in self.cand.items()}
        # kind -> (candidate, static and score rows, set of pair keys)
        self.grown: dict[Kind, tuple[_Rows, _Rows, _Rows, set[int]]] = {}

    def _score(self, k: Kind, i: np.ndarray, j: np.ndarray, static: np.ndarray) -> np.ndarray:
        if i.shape[0] == 0:
            return np.zeros(0, dtype=np.float32)
        return self.net.probability(k, self.za, self.zb, self.pair, i, j, self.shifts, static)

    def grow(self, k: Kind, ask_a: np.ndarray, ask_b: np.ndarray) -> None:
        """Add (and score) the shift-predicted candidates of the asking entities."""
        assert self.shifts is not None
        s = self.shifts[k]
        ua, ub = self.used_a[k], self.used_b[k]
        new = shifted_candidates(
            self.pair.a.pos[k], self.pair.b.pos[k], s.mean_a, s.mean_b, ask_a & ~ua, ask_b & ~ub, ~ua, ~ub
        )
        if new.shape[0] == 0:
            return
        nb = self.counts[k][1]
        if k not in self.grown:
            c = self.cand[k]
            keys = set((c[:, 0] * nb + c[:, 1]).tolist())
            self.grown[k] = (_Rows(c), _Rows(self.static[k]), _Rows(self.prob[k]), keys)
        rows_c, rows_s, rows_p, known = self.grown[k]
        key = (new[:, 0] * nb + new[:, 1]).tolist()
        fresh = np.array([x not in known for x in key], dtype=bool)
        if not fresh.any():
            return
        new = new[fresh]
        known.update(key)
        st = self.net.static(k, self.pair, new[:, 0], new[:, 1])
        p = self._score(k, new[:, 0], new[:, 1], st)
        for rows, x in ((rows_c, new), (rows_s, st), (rows_p, p)):
            rows.append(x)
        self.cand[k], self.static[k], self.prob[k] = rows_c.a, rows_s.a, rows_p.a

    def select(self, threshold: float, margin: float, mutual: bool) -> tuple[list[Row], int]:
        """The pairs a round may accept, as (score, kind, original, updated) rows best first,
        and the number of free updated entities (of kinds with candidates)."""
        rows: list[Row] = []
        free_total = 0
        for k in KINDS:
            c = self.cand[k]
            if c.shape[0] == 0:
                continue
            free_total += int((~self.used_b[k]).sum())
            # a candidate below threshold - margin can neither be accepted nor stop one that is
            # (it is beaten by at least the margin), so the selection looks only at the rest
            live = (self.prob[k] >= threshold - max(margin, 0.0)) & ~self.used_a[k][c[:, 0]] & ~self.used_b[k][c[:, 1]]
            c, p = c[live], self.prob[k][live]
            if c.shape[0] == 0:
                continue
            keep = eligible(p, c, *self.counts[k], threshold, margin, mutual)
            rows += [(float(s), k, int(i), int(j)) for s, i, j in zip(p[keep], c[keep, 0], c[keep, 1])]
        rows.sort(key=lambda t: (-t[0], KINDS.index(t[1]), t[3], t[2]))
        return rows, free_total

    def accept(self, rows: list[Row], cap: int) -> dict[Kind, list[Match]]:
        """Accept up to ``cap`` of ``rows`` in order, skipping entities already taken."""
        new: dict[Kind, list[Match]] = {k: [] for k in KINDS}
        accepted = 0
        for s, k, i, j in rows:
            if accepted >= cap:
                break
            if self.used_a[k][i] or self.used_b[k][j]:
                continue
            m = Match(i, j, round(s, 6), "model")
            self.out.of(k).append(m)
            new[k].append(m)
            self.used_a[k][i] = True
            self.used_b[k][j] = True
            accepted += 1
        return new

    def close(self) -> list[Match]:
        """Accept the edges that are the only edge between two matched faces on both sides
        (:func:`~brepmatch.matching.closure.edge_closure`), source ``closure``."""
        new = []
        for i, j, s in edge_closure(*self.parts, self.out):
            if self.used_a["edges"][i] or self.used_b["edges"][j]:
                continue  # taken by a match the closure cannot see (an ``also`` piece)
            m = Match(i, j, round(s, 6), "closure")
            self.out.edges.append(m)
            new.append(m)
            self.used_a["edges"][i] = self.used_b["edges"][j] = True
        return new

    def close_vertices(self) -> list[Match]:
        """Accept the free vertices matched edges meet whose partners meet at one free vertex
        (:func:`~brepmatch.matching.closure.vertex_closure`), source ``closure``."""
        new = []
        for i, j, s in vertex_closure(*self.parts, self.out):
            m = Match(i, j, round(s, 6), "closure")
            self.out.vertices.append(m)
            new.append(m)
            self.used_a["vertices"][i] = self.used_b["vertices"][j] = True
        return new

    def rescore(self, new: dict[Kind, list[Match]], lazy: float, shifted: bool) -> None:
        """Condition on the ``new`` matches and rescore the free candidates whose inputs they
        changed (below ``lazy`` only within LAZY_HOPS of them); then grow the candidates of the
        entities whose neighbour shifts moved (with ``shifted``)."""
        assert self.state is not None
        enc = self.enc
        added = {k: _pairs(v) for k, v in new.items()}
        self.prior = {k: np.concatenate([self.prior[k], added[k]]) for k in KINDS}
        dirty_a, dirty_b = split(self.state.add(added), enc.ha, enc.hb, enc.off)  # per-type node masks
        near_a, near_b = split(self.state.reach[LAZY_HOPS], enc.ha, enc.hb, enc.off)
        self.za, self.zb = self.state.outputs()
        fresh = self.net.shifts(self.pair, self.nbrs, self.prior)
        old = self.shifts
        moved = {k: _moved(old[k], fresh[k]) for k in KINDS} if fresh is not None and old is not None else {}
        self.shifts = fresh
        for k in KINDS:
            c = self.cand[k]
            if c.shape[0] == 0:
                continue
            chg_a, chg_b = dirty_a[k], dirty_b[k]
            if k in moved:
                chg_a, chg_b = chg_a | moved[k][0], chg_b | moved[k][1]
            redo = chg_a[c[:, 0]] | chg_b[c[:, 1]]
            if lazy > 0:
                redo &= (self.prob[k] >= lazy) | near_a[k][c[:, 0]] | near_b[k][c[:, 1]]
            redo &= ~self.used_a[k][c[:, 0]] & ~self.used_b[k][c[:, 1]]
            if redo.any():
                self.prob[k][redo] = self._score(k, c[redo, 0], c[redo, 1], self.static[k][redo])
        if shifted and fresh is not None:
            for k, (ask_a, ask_b) in moved.items():
                self.grow(k, ask_a & (fresh[k].has_a > 0), ask_b & (fresh[k].has_b > 0))


def model_match(
    net: Network,
    original: Part,
    updated: Part,
    base: Matches,
    threshold: float = DEFAULT_THRESHOLD,
    iterate: bool = True,
    condition: bool = True,
    batch: int | None = None,
    margin: float = DEFAULT_MARGIN,
    lazy: float = DEFAULT_LAZY,
    shifted: bool = True,
    trace: dict[Kind, tuple[np.ndarray, np.ndarray]] | None = None,
    both_sides: bool = False,
    closure: Closure = "off",
) -> Matches:
    """Grow ``base`` (exact + seeds) one-to-one with model-scored matches down to ``threshold``.

    ``iterate=False`` scores once and accepts every non-conflicting pair above the threshold
    (the single-shot ablation); ``condition=False`` hides the current matches from the model;
    ``batch`` caps the pairs accepted per round (None: the adaptive cap described above);
    ``margin`` > 0 only accepts a pair scoring at least that much above every rival candidate
    of either entity (ambiguous pairs are left unmatched; a later round may accept them once
    the matches around them have settled the ambiguity); ``lazy`` > 0 keeps the last score of a
    candidate below ``lazy`` until a new match comes within ``LAZY_HOPS`` of it (0: exact).
    Scores are the model's probabilities, in [threshold, 1]. A ``trace`` dict receives, per
    entity type, the final candidate pairs (k, 2) and their last scores (k,). ``both_sides``:
    the static candidates also hold each original's nearest updated entities. ``closure``: the edges
    that are the only edge between two matched faces on both sides are matched too (source
    ``closure``, scored as the lower of the two face matches): after every round (``"rounds"``:
    the search goes on while a round or its closure adds a match) or once at the end (``"end"``:
    nothing else changes; ``"end-vertices"``: then the vertices that matched edges meet,
    :func:`~brepmatch.matching.closure.vertex_closure`).
    """
    search = _Search(net, original, updated, base, threshold, condition, both_sides)
    if search.shifts is not None and condition and shifted:
        for k in KINDS:
            search.grow(k, search.shifts[k].has_a > 0, search.shifts[k].has_b > 0)
    for _ in range(MAX_ROUNDS):
        rows, free_total = search.select(threshold, margin, iterate)
        cap = len(rows) if not iterate else (batch or max(MIN_BATCH, math.ceil(ROUND_FRACTION * free_total)))
        new = search.accept(rows, cap)
        if closure == "rounds":
            new["edges"] += search.close()
        if not iterate or not any(new.values()):
            break
        if search.state is None or not condition:
            continue  # nothing the model reads depends on the matches
        search.rescore(new, lazy, shifted)
    if closure in ("end", "end-vertices"):
        search.close()
    if closure == "end-vertices":
        search.close_vertices()
    if trace is not None:
        trace.update({k: (search.cand[k], search.prob[k]) for k in KINDS})
    return search.out


def verified(net: Network, original: Part, updated: Part, result: Matches, proposals: Matches, floor: float) -> Matches:
    """``result`` with those of ``proposals`` (another method's matches) that the model, seeing
    ``result`` as its matches, scores at least ``floor`` for, where both entities are still free;
    best first, one-to-one. The others are dropped: the model vets the proposer's guesses."""
    search = _Search(net, original, updated, result, result.threshold or DEFAULT_THRESHOLD, True)
    rows: list[Row] = []
    for k in KINDS:
        ij = np.array([(m.original, m.updated) for m in proposals.of(k)], dtype=np.int64).reshape(-1, 2)
        free = ~search.used_a[k][ij[:, 0]] & ~search.used_b[k][ij[:, 1]] if len(ij) else np.zeros(0, bool)
        ij = ij[free]
        if len(ij) == 0:
            continue
        p = search._score(k, ij[:, 0], ij[:, 1], search.net.static(k, search.pair, ij[:, 0], ij[:, 1]))
        rows += [(float(s), k, int(i), int(j)) for s, i, j in zip(p, ij[:, 0], ij[:, 1]) if s >= floor]
    rows.sort(key=lambda t: (-t[0], KINDS.index(t[1]), t[3], t[2]))
    search.accept(rows, len(rows))
    return search.out
