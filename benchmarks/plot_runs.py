"""Draw one set of evaluation plots from several ``brepmatch evaluate --out`` folders (their
``pairs.csv`` files merged), e.g. the baselines' threshold sweep and the default model's, run
separately, in one correct-vs-wrong trade-off plot.

    python benchmarks/plot_runs.py OUT RUN[:a,b] [RUN ...] [--subset all|unsettled] [--methods a,b,...]

``RUN:a,b`` takes only methods a and b from that run (e.g. the baselines of an older run
beside a newer run of the model).
"""

from __future__ import annotations

import argparse
import csv
from pathlib import Path

from brepmatch.evaluation.harness import Record, pooled
from brepmatch.evaluation.report import plots

COLUMNS = ("true_positive", "true_negative", "missed", "incorrect", "false_positive")


def records(run: Path) -> list[Record]:
    """The per-pair records an evaluation wrote to ``run/pairs.csv``."""
    out = []
    with open(run / "pairs.csv", newline="") as f:
        for r in csv.DictReader(f):
            t = float(r["threshold"]) if r["threshold"] not in ("", "None") else None
            out.append(
                Record(
                    r["pair"],
                    r["method"],
                    t,
                    r["subset"],
                    r["entity"],
                    tuple(int(r[c]) for c in COLUMNS),
                    float(r["seconds"]),
                )
            )
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("out")
    ap.add_argument("runs", nargs="+")
    ap.add_argument("--subset", default="all", choices=("all", "unsettled"))
    ap.add_argument("--methods", default=None, help="only these methods (comma-separated)")
    args = ap.parse_args()
    recs = []
    for run in args.runs:
        path, _, only = run.partition(":")
        keep = set(only.split(",")) if only else None
        recs += [r for r in records(Path(path)) if keep is None or r.method in keep]
    if args.methods:
        keep = set(args.methods.split(","))
        recs = [r for r in recs if r.method in keep]
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    for p in plots(pooled(recs), out, args.subset):
        print(p)


if __name__ == "__main__":
    main()
