"""Iterative greedy inference with a trained model (``brepmatch match --method model``).

Seed with exact matches (and the user's seeds), encode both parts once, then repeat: condition
on the current matches, score the candidate pairs of unmatched entities, and accept the best
pair; stop when the best probability falls below the threshold. To keep it fast, a round
accepts every non-conflicting pair scoring at least :data:`BATCH_ACCEPT` (and at least the
threshold), and only the single best when none does.
"""

from __future__ import annotations

import torch

from brepmatch.learning.candidates import candidates
from brepmatch.learning.inputs import pair_tensors
from brepmatch.learning.model import KINDS, MatchModel
from brepmatch.matching.result import Match, Matches

DEFAULT_THRESHOLD = 0.7
BATCH_ACCEPT = 0.95
MAX_ROUNDS = 400


@torch.no_grad()
def model_match(model: MatchModel, original, updated, base: Matches, threshold: float = DEFAULT_THRESHOLD,
                iterate: bool = True, condition: bool = True) -> Matches:
    """Grow ``base`` (exact + seeds) with model-scored matches down to ``threshold``.

    ``iterate=False`` scores once and accepts every non-conflicting pair above the threshold
    (the single-shot ablation); ``condition=False`` hides the current matches from the model.
    """
    model.eval()
    pair = pair_tensors(original, updated)
    enc = model.encode(pair)
    ha, hb = enc[0], enc[1]
    cand = {k: candidates(pair.a.pos[k], pair.b.pos[k], ha[k], hb[k]) for k in KINDS}
    out = Matches(faces=list(base.faces), edges=list(base.edges), vertices=list(base.vertices), method="model",
                  threshold=threshold)
    used_a = {k: {m.original for m in out.of(k)} for k in KINDS}
    used_b = {k: {m.updated for m in out.of(k)} for k in KINDS}
    for _ in range(MAX_ROUNDS):
        prior = {k: torch.tensor([(m.original, m.updated) for m in out.of(k)], dtype=torch.int64).reshape(-1, 2)
                 for k in KINDS} if condition else {}
        za, zb = model.condition(enc, prior)
        scored = []
        for k in KINDS:
            c = cand[k]
            if c.shape[0] == 0:
                continue
            free = torch.tensor([int(i) not in used_a[k] and int(j) not in used_b[k] for i, j in c.tolist()],
                                dtype=torch.bool)
            c = c[free]
            if c.shape[0] == 0:
                continue
            p = torch.sigmoid(model.score(k, za, zb, pair, c[:, 0], c[:, 1]))
            keep = p >= threshold
            scored += [(float(s), k, int(i), int(j)) for s, (i, j) in zip(p[keep].tolist(), c[keep].tolist())]
        if not scored:
            break
        scored.sort(key=lambda t: (-t[0], t[1], t[3], t[2]))
        accepted = 0
        for s, k, i, j in scored:
            if i in used_a[k] or j in used_b[k]:
                continue
            if iterate and accepted and s < BATCH_ACCEPT:
                break
            out.of(k).append(Match(i, j, round(s, 6), "model"))
            used_a[k].add(i)
            used_b[k].add(j)
            accepted += 1
        if not iterate or accepted == 0:
            break
    return out
