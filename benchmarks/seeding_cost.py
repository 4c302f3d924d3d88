"""What the default's overlap seeds cost: ``match`` with the learned matcher seeded as the default
seeds it (exact matches plus the faces that overlap one face of the other part and no other)
against the same seeded by exact matching alone (``model-exact``), on every revision pair in
``../shared/revisions``. Match time only (the parts are read once), best of ``--repeat``, one
thread; the ratio within one run is the figure (machines are shared and noisy).

    python benchmarks/seeding_cost.py [--repeat 2] [--base model-exact] [--method model-unclosed]

``--base`` / ``--method`` compare any two of ``evaluate``'s methods the same way (issue 16's
sixth round: ``--base model-unclosed --method model``, the cost of closing edges). The
defaults compare the seeds alone (``model-unclosed`` is the default without the edge closure).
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
    ap.add_argument("--base", default="model-exact", help="the method compared against")
    ap.add_argument("--method", default="model-unclosed", help="the method whose cost is measured")
    args = ap.parse_args()
    configure(1)
    total = {args.base: 0.0, args.method: 0.0}
    for p in sorted(q for q in REVISIONS.iterdir() if (q / "old.step").exists()):
        orig, upd = load(p / "old.step"), load(p / "new.step")
        (te, ne), (td, nd) = (best_time(orig, upd, m, args.repeat) for m in (args.base, args.method))
        total[args.base] += te
        total[args.method] += td
        print(
            f"{p.name[:40]:<40} faces {orig.counts()['faces']:>4}  {args.base} {te:6.2f} s  {args.method} {td:6.2f} s"
            f"  x{td / max(te, 1e-9):.2f}  entities matched {ne} -> {nd}"
        )
    e, d = total[args.base], total[args.method]
    print(f"all pairs: {e:.1f} s -> {d:.1f} s (x{d / max(e, 1e-9):.2f})")


if __name__ == "__main__":
    main()
