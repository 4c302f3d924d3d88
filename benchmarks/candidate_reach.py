"""How far the learned matcher's static candidate search reaches: for every true edge pair that
exact matching does not settle, the rank of the true original among the originals by centroid
distance to the updated edge (the search proposes the ``K_SPACE`` nearest, per updated edge),
and the rank of the updated edge among the updated ones for the original (what a symmetric
search would use). Counts pairs outside the reach of each.

    python benchmarks/candidate_reach.py data/xt-all [--split test] [--limit N]
"""

from __future__ import annotations

import argparse
from collections import Counter

import numpy as np

from brepmatch.evaluation.harness import dataset_pairs
from brepmatch.features import layout
from brepmatch.inference.candidates import K_SPACE
from brepmatch.loading.part import load
from brepmatch.matching.exact import exact_match
from brepmatch.matching.result import read_json


def reach(pair_dir, k: int) -> Counter:
    """Counts for one pair: changed true edge pairs, and those outside ``k`` nearest each way."""
    a, b = load(pair_dir / "original.step", isolate=False), load(pair_dir / "updated.step", isolate=False)
    truth, _ = read_json(pair_dir / "truth.json", counts=(a.counts(), b.counts()))
    settled = {(m.original, m.updated) for m in exact_match(a, b).edges}
    pa, pb = a.features.edge[:, layout.EDGE["centroid"]], b.features.edge[:, layout.EDGE["centroid"]]
    d = np.linalg.norm(pb[:, None] - pa[None], axis=-1)  # (updated, original) mm
    c: Counter = Counter()
    for m in truth.edges:
        if (m.original, m.updated) in settled:
            continue
        far_b = int((d[m.updated] < d[m.updated, m.original]).sum()) >= k
        far_a = int((d[:, m.original] < d[m.updated, m.original]).sum()) >= k
        c["changed true pairs"] += 1
        c["outside the updated edge's k nearest"] += far_b
        c["  of them inside the original's k nearest"] += far_b and not far_a
        c["  outside both"] += far_b and far_a
    return c


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("dataset")
    ap.add_argument("--split", default="test")
    ap.add_argument("--limit", type=int, default=None)
    args = ap.parse_args()
    total: Counter = Counter()
    for p in dataset_pairs(args.dataset, args.split)[: args.limit]:
        total.update(reach(p, K_SPACE))
    n = max(total["changed true pairs"], 1)
    for key in (
        "changed true pairs",
        "outside the updated edge's k nearest",
        "  of them inside the original's k nearest",
        "  outside both",
    ):
        print(f"{key:<45} {total[key]:>6}  {total[key] / n:6.1%}")


if __name__ == "__main__":
    main()
