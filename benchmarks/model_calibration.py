"""Are the learned matcher's scores probabilities? Run it down to a low threshold, bin the pairs
it accepts by score and print, per bin and entity type, the share that the truth confirms (a
calibrated score of 0.75 is right three times in four), with the expected calibration error.

    python benchmarks/model_calibration.py data/complete [--split val] [--limit N] [--threshold 0.3] \
        [--margin 0.2] [--model M]
"""

from __future__ import annotations

import numpy as np
from _model_runs import arguments, model_runs

from brepmatch.matching.result import KINDS

EDGES = np.array([0.0, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 0.95, 1.0001])


def judged(pred, truth, raw: dict) -> dict[str, list[tuple[float, bool]]]:
    """(score, right) for each model-made match the truth can judge."""
    skip_u = raw.get("unlabelled") or {}
    same_of = raw.get("split_original") or {}
    out = {}
    for k in KINDS:
        same = {int(a): int(b) for a, b in same_of.get(k, ())}
        skip = set(skip_u.get("updated", {}).get(k, ()))
        skip_o = set(skip_u.get("original", {}).get(k, ()))
        partner = {m.updated: m.original for m in truth.of(k)}
        partner.update({u: m.original for m in truth.of(k) for u in m.also})
        rows = []
        for m in pred.of(k):
            if m.source != "model" or m.updated in skip or (m.original in skip_o and m.updated not in partner):
                continue
            rows.append((m.score, partner.get(m.updated) == same.get(m.original, m.original)))
        out[k] = rows
    return out


def main() -> None:
    args = arguments(__doc__, split="val", threshold=0.3).parse_args()
    rows = {k: [] for k in KINDS}
    for run in model_runs(args):
        for k, r in judged(run.pred, run.truth, run.raw).items():
            rows[k] += r
    print(f"accepted model pairs by score: share right (count), {args.split}, run down to {args.threshold}")
    lo = [b for b in EDGES[:-1] if b >= args.threshold - 1e-9]
    print(f"{'bin':>12}" + "".join(f"{k:>18}" for k in KINDS))
    for a in lo:
        b = EDGES[EDGES > a][0]
        cells = []
        for k in KINDS:
            s = np.array([r[0] for r in rows[k]])
            ok = np.array([r[1] for r in rows[k]], dtype=bool)
            sel = (s >= a) & (s < b)
            cells.append(f"{100 * ok[sel].mean():>10.1f}% ({sel.sum():>5})" if sel.any() else f"{'-':>18}")
        print(f"{f'{a:.2f}-{min(b, 1):.2f}':>12}" + "".join(cells))
    for k in KINDS:
        s = np.array([r[0] for r in rows[k]])
        ok = np.array([r[1] for r in rows[k]], dtype=float)
        idx = np.digitize(s, EDGES) - 1
        ece = sum(abs(s[idx == i].mean() - ok[idx == i].mean()) * (idx == i).sum() for i in np.unique(idx)) / max(
            len(s), 1
        )
        print(
            f"{k}: {len(s)} pairs, mean score {s.mean():.3f}, share right {ok.mean():.3f}, "
            f"expected calibration error {ece:.3f}"
        )


if __name__ == "__main__":
    main()
