"""Two ``evaluate --out`` runs on the same pairs, pair by pair: per entity type the wrong and
correct counts of each and the paired bootstrap interval of the difference (run b - run a;
``brepmatch.evaluation.compare``). For a validation rule that needs a tolerance in counts.

    python benchmarks/compare_runs.py runs/A runs/B [--method model] [--threshold 0.7] [--draws 2000]
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from brepmatch.errors import BadInputError
from brepmatch.evaluation.compare import compare, read_counts


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("a", type=Path, help="the first run's folder (holds pairs.csv)")
    ap.add_argument("b", type=Path, help="the second run's folder")
    ap.add_argument("--method", default="model")
    ap.add_argument("--threshold", default="0.7", help='the threshold as pairs.csv writes it ("" for none)')
    ap.add_argument("--draws", type=int, default=2000)
    ap.add_argument("--level", type=float, default=0.95)
    args = ap.parse_args()
    try:
        rows = compare(
            read_counts(args.a / "pairs.csv", args.method, args.threshold),
            read_counts(args.b / "pairs.csv", args.method, args.threshold),
            args.draws,
            args.level,
        )
    except (BadInputError, OSError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    print(f"{args.method} @ {args.threshold or 'none'}: b = {args.b}, a = {args.a}; counts of entities")
    print(f"{'type':9s} {'measure':8s} {'a':>8s} {'b':>8s} {'b - a':>7s}  {args.level:.0%} interval")
    for d in rows:
        print(f"{d.kind:9s} {d.measure:8s} {d.a:8d} {d.b:8d} {d.b - d.a:+7d}  [{d.low:+.0f}, {d.high:+.0f}]")
    return 0


if __name__ == "__main__":
    sys.exit(main())
