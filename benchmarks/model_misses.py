"""Why the learned matcher misses true pairs: for every updated entity whose true partner it
did not match, the reason at the end of inference, counted per entity type, and the pairs with
the most misses, and the share of faces missed in the pairs each edit took part in; and its
wrong face labels, by whether the original it matched is one the truth calls lost or merged
into the face, as the search leaves them and after ``match``'s pieces step (splits, merges).

Reasons: ``taken`` (the true original went to another updated entity), ``no candidate`` (the
true pair never entered the candidate set), ``below threshold`` (its last score is under the
threshold), ``outscored`` (a rival candidate of either entity scores higher), ``margin`` (it is
the best of both entities' candidates but a rival is within the margin).

    python benchmarks/model_misses.py data/complete [--split test] [--limit N] [--threshold 0.7] \
        [--margin 0.2] [--model M] [--top 10]
"""

from __future__ import annotations

import json
from collections import Counter

import numpy as np
from _model_runs import arguments, model_runs

from brepmatch.matching.pieces import with_pieces
from brepmatch.matching.result import KINDS

REASONS = ("taken", "no candidate", "below threshold", "outscored", "margin")


def reasons(pred, truth, trace: dict, threshold: float, margin: float) -> dict[str, Counter]:
    """Per entity type, a Counter of the reasons true pairs were not matched."""
    out = {}
    for k in KINDS:
        got = {m.updated: m.original for m in pred.of(k)}
        taken = {m.original for m in pred.of(k)}
        cand, prob = trace.get(k, (np.zeros((0, 2), dtype=np.int64), np.zeros(0)))
        score = {(int(a), int(b)): float(p) for (a, b), p in zip(cand.tolist(), prob.tolist())}
        best_a, best_b = {}, {}
        for (a, b), p in score.items():
            if a not in taken and b not in got:
                best_a.setdefault(a, []).append(p)
                best_b.setdefault(b, []).append(p)
        c = Counter()
        for m in truth.of(k):
            o, u = m.original, m.updated
            if got.get(u) == o:
                continue
            if u in got:
                continue  # matched elsewhere: an incorrect label, not a miss
            if o in taken:
                c["taken"] += 1
                continue
            p = score.get((o, u))
            if p is None:
                c["no candidate"] += 1
                continue
            if p < threshold:
                c["below threshold"] += 1
                continue
            rivals = sorted(best_a.get(o, []) + best_b.get(u, []), reverse=True)
            rivals.remove(p)  # itself, once from each side
            rivals.remove(p)
            top = rivals[0] if rivals else 0.0
            c["outscored" if top > p else "margin"] += 1
        out[k] = c
    return out


def wrong_faces(pred, truth) -> Counter:
    """The wrong face labels by what the truth says of the updated face (a partner: incorrect;
    none: false positive) and of the original it was matched to: merged into it (the truth row
    of the face lists it in ``merged``: two originals became this face and the truth named the
    other), lost (no partner at all), or another partner."""
    partner = {m.updated: m.original for m in truth.faces} | {x: m.original for m in truth.faces for x in m.also}
    merged = {m.updated: set(m.merged) for m in truth.faces}
    kept = {m.original for m in truth.faces}
    out: Counter = Counter()
    for m in pred.faces:
        if partner.get(m.updated) not in (m.original, *m.merged):  # a merge naming the partner is right
            label = "incorrect" if m.updated in partner else "false positive"
            if m.original in merged.get(m.updated, ()):
                what = "was merged into it"
            else:
                what = "has another partner" if m.original in kept else "is lost"
            out[f"{label}, the original {what}"] += 1
    return out


def main() -> None:
    ap = arguments(__doc__, split="test", threshold=0.7)
    ap.add_argument("--top", type=int, default=10, help="list the pairs with the most missed faces")
    args = ap.parse_args()
    total = {k: Counter() for k in KINDS}
    n_upd = Counter()
    per_pair = []
    by_edit: dict[str, list[int]] = {}  # edit -> [missed faces, updated faces, pairs]
    wrong: Counter = Counter()
    wrong_p: Counter = Counter()  # after match's pieces step (splits and merges), as evaluate scores
    for run in model_runs(args):
        d, upd = run.pair, run.updated
        wrong += wrong_faces(run.pred, run.truth)
        wrong_p += wrong_faces(with_pieces(run.original, run.updated, run.pred), run.truth)
        r = reasons(run.pred, run.truth, run.trace, args.threshold, args.margin)
        skip = run.raw.get("unlabelled", {}).get("updated", {})  # released pairs: entities without an id
        for k in KINDS:
            total[k] += r[k]
            n_upd[k] += upd.counts()[k] - len(skip.get(k, ()))
        per_pair.append((sum(r["faces"].values()), d.name, upd.counts()["faces"], r["faces"]))
        edits = (
            {e["edit"] for e in json.loads((d / "edits.json").read_text()).get("edits", [])}
            if (d / "edits.json").exists()
            else set()
        )
        for e in edits:
            row = by_edit.setdefault(e, [0, 0, 0])
            row[0] += sum(r["faces"].values())
            row[1] += upd.counts()["faces"]
            row[2] += 1
    print(
        "missed true pairs by reason, % of the updated entities the truth judges "
        f"({args.split}, threshold {args.threshold}, "
        f"margin {args.margin})"
    )
    print(f"{'':>10}" + "".join(f"{x:>17}" for x in REASONS))
    for k in KINDS:
        print(f"{k:>10}" + "".join(f"{100 * total[k][x] / max(n_upd[k], 1):>16.2f}%" for x in REASONS))
    if by_edit:
        print("\nfaces missed in the pairs with each edit (a pair has one to four edits):")
        for e, (miss, nf, npairs) in sorted(by_edit.items(), key=lambda x: -x[1][0] / max(x[1][1], 1)):
            print(f"  {e:<14} {100 * miss / max(nf, 1):>5.2f}% of {nf:>6} faces in {npairs:>3} pairs")
    print("\nwrong face labels:", ", ".join(f"{w} {n}" for w, n in sorted(wrong.items())) or "none")
    print("  after the pieces step:", ", ".join(f"{w} {n}" for w, n in sorted(wrong_p.items())) or "none")
    print("\npairs with the most missed faces:")
    for n, name, nf, r in sorted(per_pair, reverse=True)[: args.top]:
        print(f"  {name:<40} {n:>4} of {nf:>4} faces  " + ", ".join(f"{x} {r[x]}" for x in REASONS if r[x]))


if __name__ == "__main__":
    main()
