"""Iterative greedy inference with a trained model (``brepmatch match --method model``).

Seed with exact matches (and the user's seeds), encode both parts once, then repeat: condition
on the current matches (only the GAT and the scorers re-run), score the candidate pairs of
unmatched entities, and accept the best pair; stop when the best probability falls below the
threshold.

Each round re-runs only what the new matches can change: the conditioner's layers at the
nodes within reach of the new cross-part edges (:class:`~brepmatch.learning.model.ConditionState`)
and the scores of the candidates whose conditioned embeddings or neighbour shifts changed; the
other candidates keep their scores, which a full pass would reproduce exactly (to float
rounding). The candidates' match-independent score terms are computed once. By default a
candidate scoring below ``DEFAULT_LAZY`` is rescored only when a new match lands within
``LAZY_HOPS`` hops of it (a near-zero score rises when the matches next to it change, not
when a far one nudges its embedding); on 60 val pairs this changed no match.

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

import torch

from brepmatch.learning.candidates import candidates, shifted_candidates
from brepmatch.learning.defaults import DEFAULT_MARGIN, DEFAULT_THRESHOLD
from brepmatch.learning.inputs import pair_tensors
from brepmatch.learning.model import KINDS, Conditioner, MatchModel
from brepmatch.learning.ops import scatter
from brepmatch.matching.result import Match, Matches

ROUND_FRACTION = 0.1
MIN_BATCH = 4
MAX_ROUNDS = 10_000
#: candidates scoring below this are rescored only when a new match is within LAZY_HOPS of them
#: (0: rescore every candidate whose inputs changed); measured to change no match on val
DEFAULT_LAZY = 1e-3
LAZY_HOPS = 2


def _runner_up(p: torch.Tensor, idx: torch.Tensor, n: int) -> torch.Tensor:
    """For each candidate, the best score among the *other* candidates of its entity (0 if none)."""
    best = scatter(p, idx, n, "max")
    is_best = p >= best[idx]
    ties = scatter(is_best.float(), idx, n, "sum")
    second = scatter(torch.where(is_best, torch.zeros_like(p), p), idx, n, "max")
    second = torch.where(ties > 1, best, second)
    return torch.where(is_best, second[idx], best[idx])


class _Rows:
    """A tensor grown by appending rows (capacity doubles, so appends do not copy it all)."""

    def __init__(self, t: torch.Tensor) -> None:
        self.buf, self.n = t, t.shape[0]

    def append(self, x: torch.Tensor) -> None:
        if self.n + x.shape[0] > self.buf.shape[0]:
            grown = self.buf.new_empty((max(2 * self.buf.shape[0], self.n + x.shape[0], 16),) + self.buf.shape[1:])
            grown[: self.n] = self.buf[: self.n]
            self.buf = grown
        self.buf[self.n : self.n + x.shape[0]] = x
        self.n += x.shape[0]

    @property
    def t(self) -> torch.Tensor:
        """The rows so far (a view: writing into it writes the buffer)."""
        return self.buf[: self.n]


def _pairs(ms: list[Match]) -> torch.Tensor:
    return torch.tensor([(m.original, m.updated) for m in ms], dtype=torch.int64).reshape(-1, 2)


def _changed(old: tuple, new: tuple) -> torch.Tensor:
    """Rows whose neighbour-shift inputs (mean shift, has-neighbours flag) differ."""
    return (old[0] != new[0]).any(dim=1) | (old[1] != new[1])


def _mutual_best(p: torch.Tensor, i: torch.Tensor, j: torch.Tensor, na: int, nb: int) -> torch.Tensor:
    """Mask of candidates that are the highest-scoring free candidate of both their entities."""
    best_a = scatter(p, i, na, "max")
    best_b = scatter(p, j, nb, "max")
    return (p >= best_a[i]) & (p >= best_b[j])


def _eligible(
    p: torch.Tensor, c: torch.Tensor, na: int, nb: int, threshold: float, margin: float, mutual: bool
) -> torch.Tensor:
    """Mask of the candidates ``c`` (free pairs, scores ``p``) a round may accept: at least
    ``threshold``, ahead of every rival candidate of either entity by ``margin``, and (with
    ``mutual``) the best candidate of both entities. Dropping candidates below ``threshold -
    margin`` beforehand does not change the answer for the others."""
    keep = p >= threshold
    if margin > 0:
        keep &= p - torch.maximum(_runner_up(p, c[:, 0], na), _runner_up(p, c[:, 1], nb)) >= margin
    if mutual:
        keep &= _mutual_best(p, c[:, 0], c[:, 1], na, nb)
    return keep


class _Search:
    """The state of one iterative inference: candidates and their last scores per kind, which
    entities are taken, the matches so far and the conditioner's state on them. Its steps:
    :meth:`select` the pairs a round may accept, :meth:`accept` them, :meth:`rescore` what the
    new matches can change, :meth:`grow` the shift-predicted candidates."""

    def __init__(self, model: MatchModel, original, updated, base: Matches, threshold: float, condition: bool) -> None:
        model.eval()
        self.model, self.condition = model, condition
        self.pair = pair = pair_tensors(original, updated)
        self.enc = enc = model.encode(pair)
        ha, hb = enc[0], enc[1]
        self.counts = {k: (pair.a.counts()[k], pair.b.counts()[k]) for k in KINDS}
        self.cand = {k: candidates(pair.a.pos[k], pair.b.pos[k], ha[k], hb[k]) for k in KINDS}
        self.static = {k: model.static(k, pair, c[:, 0], c[:, 1]) for k, c in self.cand.items()}
        self.out = Matches(
            faces=list(base.faces),
            edges=list(base.edges),
            vertices=list(base.vertices),
            method="model",
            threshold=threshold,
        )
        self.used_a = {k: torch.zeros(self.counts[k][0], dtype=torch.bool) for k in KINDS}
        self.used_b = {k: torch.zeros(self.counts[k][1], dtype=torch.bool) for k in KINDS}
        for k in KINDS:
            for m in self.out.of(k):
                self.used_a[k][m.original] = True
                self.used_b[k][m.updated] = True
        self.prior = {k: _pairs(self.out.of(k)) for k in KINDS} if condition else {}
        self.state = model.condition_state(enc, self.prior)  # None when the model does not condition
        self.za, self.zb = self.state.outputs() if self.state is not None else (ha, hb)
        self.shifts = model.shifts(pair, self.prior)
        # scores of every candidate, kept across rounds; a round rescores only the candidates
        # whose inputs (conditioned embeddings or neighbour shifts) changed
        self.prob = {
            k: torch.sigmoid(model.score(k, self.za, self.zb, pair, c[:, 0], c[:, 1], self.shifts, self.static[k]))
            if c.shape[0]
            else torch.zeros(0)
            for k, c in self.cand.items()
        }
        self.grown: dict[str, tuple] = {}  # kind -> (candidate, static and score rows, set of pair keys)

    def grow(self, k: str, ask_a: torch.Tensor, ask_b: torch.Tensor) -> None:
        """Add (and score) the shift-predicted candidates of the asking entities."""
        sa, _, sb, _ = self.shifts[k]
        ua, ub = self.used_a[k], self.used_b[k]
        new = shifted_candidates(self.pair.a.pos[k], self.pair.b.pos[k], sa, sb, ask_a & ~ua, ask_b & ~ub, ~ua, ~ub)
        if new.shape[0] == 0:
            return
        nb = self.counts[k][1]
        if k not in self.grown:
            c = self.cand[k]
            keys = set((c[:, 0] * nb + c[:, 1]).tolist())
            self.grown[k] = (_Rows(c), _Rows(self.static[k]), _Rows(self.prob[k]), keys)
        rows_c, rows_s, rows_p, known = self.grown[k]
        key = (new[:, 0] * nb + new[:, 1]).tolist()
        fresh_pairs = torch.tensor([x not in known for x in key], dtype=torch.bool)
        if not fresh_pairs.any():
            return
        new = new[fresh_pairs]
        known.update(key)
        st = self.model.static(k, self.pair, new[:, 0], new[:, 1])
        p = torch.sigmoid(self.model.score(k, self.za, self.zb, self.pair, new[:, 0], new[:, 1], self.shifts, st))
        for rows, x in ((rows_c, new), (rows_s, st), (rows_p, p)):
            rows.append(x)
        self.cand[k], self.static[k], self.prob[k] = rows_c.t, rows_s.t, rows_p.t

    def select(self, threshold: float, margin: float, mutual: bool) -> tuple[list[tuple], int]:
        """The pairs a round may accept, as (score, kind, original, updated) rows best first,
        and the number of free updated entities (of kinds with candidates)."""
        scored = []  # (p, kind, i, j) tensors per kind
        free_total = 0
        for k in KINDS:
            c = self.cand[k]
            if c.shape[0] == 0:
                continue
            free_total += int((~self.used_b[k]).sum())
            # a candidate below threshold - margin can neither be accepted nor stop one that is
            # (it is beaten by at least the margin), so the selection looks only at the rest
            live = (self.prob[k] >= threshold - max(margin, 0.0)) & ~self.used_a[k][c[:, 0]] & ~self.used_b[k][c[:, 1]]
            c = c[live]
            if c.shape[0] == 0:
                continue
            p = self.prob[k][live]
            keep = _eligible(p, c, *self.counts[k], threshold, margin, mutual)
            if keep.any():
                scored.append((p[keep], k, c[keep, 0], c[keep, 1]))
        rows = [
            (float(s), k, int(i), int(j))
            for p, k, ci, cj in scored
            for s, i, j in zip(p.tolist(), ci.tolist(), cj.tolist())
        ]
        rows.sort(key=lambda t: (-t[0], KINDS.index(t[1]), t[3], t[2]))
        return rows, free_total

    def accept(self, rows: list[tuple], cap: int) -> dict[str, list[Match]]:
        """Accept up to ``cap`` of ``rows`` in order, skipping entities already taken."""
        new: dict[str, list[Match]] = {k: [] for k in KINDS}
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

    def rescore(self, new: dict[str, list[Match]], lazy: float, shifted: bool) -> None:
        """Condition on the ``new`` matches and rescore the free candidates whose inputs they
        changed (below ``lazy`` only within LAZY_HOPS of them); then grow the candidates of the
        entities whose neighbour shifts moved (with ``shifted``)."""
        ha, hb, off = self.enc[0], self.enc[1], self.enc[2]
        added = {k: _pairs(v) for k, v in new.items()}
        self.prior = {k: torch.cat([self.prior[k], added[k]]) for k in KINDS}
        dirty_a, dirty_b = Conditioner.split(self.state.add(added), ha, hb, off)  # per-type node masks
        near_a, near_b = Conditioner.split(self.state.reach[LAZY_HOPS], ha, hb, off)
        self.za, self.zb = self.state.outputs()
        fresh = self.model.shifts(self.pair, self.prior)
        old = self.shifts
        moved = (
            {k: (_changed(old[k][:2], fresh[k][:2]), _changed(old[k][2:], fresh[k][2:])) for k in KINDS}
            if fresh is not None
            else {}
        )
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
                i, j, st = c[redo, 0], c[redo, 1], self.static[k][redo]
                self.prob[k][redo] = torch.sigmoid(self.model.score(k, self.za, self.zb, self.pair, i, j, fresh, st))
        self.shifts = fresh
        if shifted:
            for k, (ask_a, ask_b) in moved.items():
                self.grow(k, ask_a & (fresh[k][1] > 0), ask_b & (fresh[k][3] > 0))


@torch.no_grad()
def model_match(
    model: MatchModel,
    original,
    updated,
    base: Matches,
    threshold: float = DEFAULT_THRESHOLD,
    iterate: bool = True,
    condition: bool = True,
    batch: int | None = None,
    margin: float = DEFAULT_MARGIN,
    lazy: float = DEFAULT_LAZY,
    shifted: bool = True,
    trace: dict | None = None,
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
    entity type, the final candidate pairs and their last scores (for diagnostics).
    """
    search = _Search(model, original, updated, base, threshold, condition)
    if search.shifts is not None and condition and shifted:
        for k in KINDS:
            search.grow(k, search.shifts[k][1] > 0, search.shifts[k][3] > 0)
    for _ in range(MAX_ROUNDS):
        rows, free_total = search.select(threshold, margin, iterate)
        if not rows:
            break
        cap = len(rows) if not iterate else (batch or max(MIN_BATCH, math.ceil(ROUND_FRACTION * free_total)))
        new = search.accept(rows, cap)
        if not iterate or not any(new.values()):
            break
        if search.state is None or not condition:
            continue  # nothing the model reads depends on the matches
        search.rescore(new, lazy, shifted)
    if trace is not None:
        trace.update({k: (search.cand[k], search.prob[k]) for k in KINDS})
    return search.out
