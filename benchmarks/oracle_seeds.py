"""What the learned matcher would settle if it knew some types' true matches: the default's
search (``model_match`` as ``benchmarks/_model_runs.py`` runs it) against the same search seeded
also with the truth's face (or face and edge) matches, correct / wrong % per type. With
``--why-edges``, the true edge pairs still missed with the oracle seeds, by where they lie:
between two faces whose partners are each other's faces or not, how many edges the partners
share, and whether the model's last score of the pair reached the threshold.

A diagnosis, not a method: it reads the truth. The figures come from ``model_match`` without
the pieces step of ``match`` (as the other model benchmarks), so they can differ from
``evaluate``'s by a few entities.

    python benchmarks/oracle_seeds.py data/xt-onshape --split all [--oracle faces|faces,edges] \
        [--unclosed] [--why-edges]
"""

from __future__ import annotations

from collections import Counter

import numpy as np
from _model_runs import arguments

from brepmatch.evaluation.harness import dataset_pairs
from brepmatch.evaluation.metrics import Counts, classify
from brepmatch.inference.network import Network
from brepmatch.inference.search import model_match
from brepmatch.loading.part import load
from brepmatch.matching.result import Match, Matches, read_json
from brepmatch.matching.seeds import merge_seeds, model_seeds
from brepmatch.vocabulary import KINDS


def truth_seeds(truth: Matches, kinds: set[str]) -> Matches:
    """The truth's matches of ``kinds`` as seeds (score 1)."""
    out = Matches()
    for k in kinds:
        setattr(out, k, [Match(m.original, m.updated, 1.0, "seed") for m in truth.of(k)])
    return out


def why_edges(orig, upd, truth: Matches, pred: Matches, trace: dict, threshold: float, skip: set[int]) -> Counter:
    """The missed or wrong true edge pairs of one pair, by where they lie (see the module)."""
    partner = {m.original: m.updated for m in truth.faces}
    fa, fb = orig.graph.edge_faces(), upd.graph.edge_faces()
    between = Counter(tuple(sorted(f)) for f in fb.tolist())
    cand, prob = trace.get("edges", (np.zeros((0, 2), dtype=np.int64), np.zeros(0)))
    score = {(int(a), int(b)): float(p) for (a, b), p in zip(cand.tolist(), prob.tolist())}
    got = {m.updated: m.original for m in pred.edges}
    out: Counter = Counter()
    for m in truth.edges:
        a, b = m.original, m.updated
        if b in skip or got.get(b) == a:
            continue
        faces = tuple(sorted(partner.get(int(x), -2) for x in fa[a]))
        alike = faces == tuple(sorted(fb[b].tolist()))
        p = score.get((a, b))
        why = "no candidate" if p is None else "scored under threshold" if p < threshold else "scored above"
        where = f"faces alike, {between[faces]} edge(s) between the partners" if alike else "faces not alike"
        out[f"{'wrong' if b in got else 'missed'}: {where}, {why}"] += 1
    return out


def main() -> None:
    ap = arguments(__doc__, split="test", threshold=0.7)
    ap.add_argument("--oracle", default="faces", help="types whose true matches seed the search")
    ap.add_argument("--unclosed", action="store_true", help="without the default's closing of edges")
    ap.add_argument("--why-edges", action="store_true")
    args = ap.parse_args()
    model = Network.load(args.model)
    kinds = set(args.oracle.split(","))
    opts = dict(threshold=args.threshold, margin=args.margin, closure="off" if args.unclosed else "end")
    total = {name: {k: Counts() for k in KINDS} for name in ("default", "oracle")}
    reasons: Counter = Counter()
    for d in dataset_pairs(args.dataset, args.split)[: args.limit]:
        orig, upd = load(d / "original.step", isolate=False), load(d / "updated.step", isolate=False)
        truth, raw = read_json(d / "truth.json", counts=(orig.counts(), upd.counts()))
        seeds = model_seeds(orig, upd, overlaps=True)
        trace: dict = {}
        runs = {
            "default": model_match(model, orig, upd, seeds, **opts),
            "oracle": model_match(model, orig, upd, merge_seeds(truth_seeds(truth, kinds), seeds), trace=trace, **opts),
        }
        kw = dict(unlabelled=raw.get("unlabelled"), split_original=raw.get("split_original"))
        for name, pred in runs.items():
            c = classify(pred, truth, upd.counts(), **kw)
            total[name] = {k: total[name][k] + c[k] for k in KINDS}
        skip = set(raw.get("unlabelled", {}).get("updated", {}).get("edges", ()))
        reasons += why_edges(orig, upd, truth, runs["oracle"], trace, args.threshold, skip)
    print(f"correct / wrong %, {args.dataset} {args.split}, threshold {args.threshold}, oracle {args.oracle}")
    for name, c in total.items():
        print(f"{name:>8} " + "  ".join(f"{k} {100 * c[k].correct():.2f} / {100 * c[k].wrong():.2f}" for k in KINDS))
    if args.why_edges:
        print("\ntrue edge pairs not matched with the oracle seeds:")
        for why, n in sorted(reasons.items(), key=lambda x: -x[1]):
            print(f"  {n:>5}  {why}")


if __name__ == "__main__":
    main()
