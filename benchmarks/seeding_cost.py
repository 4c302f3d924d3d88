"""What the default's overlap seeds cost: ``match`` with the learned matcher seeded as the default
seeds it (exact matches plus the faces that overlap one face of the other part and no other)
against the same seeded by exact matching alone (``model-exact``), on every revision pair in
``../shared/revisions``. Match time only (the parts are read once), best of ``--repeat``, one
thread; the ratio within one run is the figure (machines are shared and noisy).

    python benchmarks/seeding_cost.py [--repeat 2]
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

from brepmatch.evaluation.ablations import EVALUATED
from brepmatch.loading.part import load
from brepmatch.methods import match
from brepmatch.threads import configure

REVISIONS = Path(__file__).resolve().parents[1].parent / "shared" / "revisions"


def best_time(orig, upd, method: str, repeat: int) -> tuple[float, int]:
    """(best seconds of ``repeat`` matches, entities matched) with ``method``'s matcher."""
    best, n = float("inf"), 0
    for _ in range(repeat):
        t0 = time.perf_counter()
        got = match(orig, upd, "model", matcher=EVALUATED[method])
        best = min(best, time.perf_counter() - t0)
        n = sum(len(got.of(k)) for k in ("faces", "edges", "vertices"))
    return best, n


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=2)
    args = ap.parse_args()
    configure(1)
    total = {"model-exact": 0.0, "model": 0.0}
    for p in sorted(q for q in REVISIONS.iterdir() if (q / "old.step").exists()):
        orig, upd = load(p / "old.step"), load(p / "new.step")
        (te, ne), (td, nd) = (best_time(orig, upd, m, args.repeat) for m in ("model-exact", "model"))
        total["model-exact"] += te
        total["model"] += td
        print(
            f"{p.name[:40]:<40} faces {orig.counts()['faces']:>4}  exact-seeded {te:6.2f} s  default {td:6.2f} s"
            f"  x{td / max(te, 1e-9):.2f}  entities matched {ne} -> {nd}"
        )
    e, d = total["model-exact"], total["model"]
    print(f"all pairs: {e:.1f} s -> {d:.1f} s (x{d / max(e, 1e-9):.2f})")


if __name__ == "__main__":
    main()
