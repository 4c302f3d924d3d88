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
    model.eval()
    pair = pair_tensors(original, updated)
    enc = model.encode(pair)
    ha, hb = enc[0], enc[1]
    counts = {k: (pair.a.counts()[k], pair.b.counts()[k]) for k in KINDS}
    cand = {k: candidates(pair.a.pos[k], pair.b.pos[k], ha[k], hb[k]) for k in KINDS}
    static = {k: model.static(k, pair, c[:, 0], c[:, 1]) for k, c in cand.items()}
    out = Matches(
        faces=list(base.faces),
        edges=list(base.edges),
        vertices=list(base.vertices),
        method="model",
        threshold=threshold,
    )
    used_a = {k: torch.zeros(counts[k][0], dtype=torch.bool) for k in KINDS}
    used_b = {k: torch.zeros(counts[k][1], dtype=torch.bool) for k in KINDS}
    for k in KINDS:
        for m in out.of(k):
            used_a[k][m.original] = True
            used_b[k][m.updated] = True
    prior = {k: _pairs(out.of(k)) for k in KINDS} if condition else {}
    state = model.condition_state(enc, prior)  # None when the model does not condition
    za, zb = state.outputs() if state is not None else (ha, hb)
    shifts = model.shifts(pair, prior)
    # scores of every candidate, kept across rounds; a round rescores only the candidates
    # whose inputs (conditioned embeddings or neighbour shifts) changed
    prob = {
        k: torch.sigmoid(model.score(k, za, zb, pair, c[:, 0], c[:, 1], shifts, static[k]))
        if c.shape[0]
        else torch.zeros(0)
        for k, c in cand.items()
    }

    grown: dict[str, tuple] = {}  # kind -> (candidate, static and score rows, set of pair keys)

    def grow(k: str, ask_a: torch.Tensor, ask_b: torch.Tensor) -> None:
        """Add (and score) the shift-predicted candidates of the asking entities."""
        sa, _, sb, _ = shifts[k]
        new = shifted_candidates(
            pair.a.pos[k], pair.b.pos[k], sa, sb, ask_a & ~used_a[k], ask_b & ~used_b[k], ~used_a[k], ~used_b[k]
        )
        if new.shape[0] == 0:
            return
        nb = counts[k][1]
        if k not in grown:
            grown[k] = (
                _Rows(cand[k]),
                _Rows(static[k]),
                _Rows(prob[k]),
                set((cand[k][:, 0] * nb + cand[k][:, 1]).tolist()),
            )
        rows_c, rows_s, rows_p, known = grown[k]
        key = (new[:, 0] * nb + new[:, 1]).tolist()
        fresh_pairs = torch.tensor([x not in known for x in key], dtype=torch.bool)
        if not fresh_pairs.any():
            return
        new = new[fresh_pairs]
        known.update(key)
        st = model.static(k, pair, new[:, 0], new[:, 1])
        p = torch.sigmoid(model.score(k, za, zb, pair, new[:, 0], new[:, 1], shifts, st))
        for rows, x in ((rows_c, new), (rows_s, st), (rows_p, p)):
            rows.append(x)
        cand[k], static[k], prob[k] = rows_c.t, rows_s.t, rows_p.t

    if shifts is not None and condition and shifted:
        for k in KINDS:
            grow(k, shifts[k][1] > 0, shifts[k][3] > 0)
    for _ in range(MAX_ROUNDS):
        scored = []  # (p, kind, i, j) tensors per kind
        free_total = 0
        for k in KINDS:
            c = cand[k]
            if c.shape[0] == 0:
                continue
            free_total += int((~used_b[k]).sum())
            # a candidate below threshold - margin can neither be accepted nor stop one that is
            # (it is beaten by at least the margin), so the selection looks only at the rest
            live = (prob[k] >= threshold - max(margin, 0.0)) & ~used_a[k][c[:, 0]] & ~used_b[k][c[:, 1]]
            c = c[live]
            if c.shape[0] == 0:
                continue
            p = prob[k][live]
            keep = _eligible(p, c, *counts[k], threshold, margin, iterate)
            if keep.any():
                scored.append((p[keep], k, c[keep, 0], c[keep, 1]))
        if not scored:
            break
        rows = [
            (float(s), k, int(i), int(j))
            for p, k, ci, cj in scored
            for s, i, j in zip(p.tolist(), ci.tolist(), cj.tolist())
        ]
        rows.sort(key=lambda t: (-t[0], KINDS.index(t[1]), t[3], t[2]))
        cap = len(rows) if not iterate else (batch or max(MIN_BATCH, math.ceil(ROUND_FRACTION * free_total)))
        accepted = 0
        new = {k: [] for k in KINDS}
        for s, k, i, j in rows:
            if accepted >= cap:
                break
            if used_a[k][i] or used_b[k][j]:
                continue
            m = Match(i, j, round(s, 6), "model")
            out.of(k).append(m)
            new[k].append(m)
            used_a[k][i] = True
            used_b[k][j] = True
            accepted += 1
        if not iterate or accepted == 0:
            break
        if state is None or not condition:
            continue  # nothing the model reads depends on the matches
        added = {k: _pairs(v) for k, v in new.items()}
        prior = {k: torch.cat([prior[k], added[k]]) for k in KINDS}
        dirty_a, dirty_b = Conditioner.split(state.add(added), ha, hb, enc[2])  # per-type node masks
        near_a, near_b = Conditioner.split(state.reach[LAZY_HOPS], ha, hb, enc[2])
        za, zb = state.outputs()
        fresh = model.shifts(pair, prior)
        moved = (
            {k: (_changed(shifts[k][:2], fresh[k][:2]), _changed(shifts[k][2:], fresh[k][2:])) for k in KINDS}
            if fresh is not None
            else {}
        )
        for k in KINDS:
            c = cand[k]
            if c.shape[0] == 0:
                continue
            chg_a, chg_b = dirty_a[k], dirty_b[k]
            if k in moved:
                chg_a, chg_b = chg_a | moved[k][0], chg_b | moved[k][1]
            redo = chg_a[c[:, 0]] | chg_b[c[:, 1]]
            if lazy > 0:
                redo &= (prob[k] >= lazy) | near_a[k][c[:, 0]] | near_b[k][c[:, 1]]
            redo &= ~used_a[k][c[:, 0]] & ~used_b[k][c[:, 1]]
            if redo.any():
                prob[k][redo] = torch.sigmoid(
                    model.score(k, za, zb, pair, c[redo, 0], c[redo, 1], fresh, static[k][redo])
                )
        shifts = fresh
        if shifted:
            for k, (ask_a, ask_b) in moved.items():
                grow(k, ask_a & (fresh[k][1] > 0), ask_b & (fresh[k][3] > 0))
    if trace is not None:
        trace.update({k: (cand[k], prob[k]) for k in KINDS})
    return out
