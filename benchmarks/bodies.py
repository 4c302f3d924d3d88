"""Multi-body pairs (``brepmatch generate-bodies``): body pairs against their truth, and what a
pair of N bodies costs against its body pairs matched alone, per encoding.

    brepmatch generate --corpus ../shared/corpus --out data/complete --recipe complete --splits val,test
    brepmatch generate-bodies --from data/complete --split test --out data/bodies-test
    python benchmarks/bodies.py data/bodies-test --split test [--limit N] [--skip-timing]

Entity figures come from ``brepmatch evaluate data/bodies-test/assembly --split test`` (and
``.../multisolid``); this script adds what ``evaluate`` does not score: every body pair, and
the cost. Cost: the whole pair (load both files, match) against the sum, over its body pairs,
of the same work on each body pair written as files of its own, in the same run (a ratio).
"""

from __future__ import annotations

import argparse
import json
import tempfile
import time
from pathlib import Path

from brepmatch.evaluation.bodies import BodyScore, score_bodies
from brepmatch.evaluation.harness import dataset_pairs
from brepmatch.kernel.io import write_step
from brepmatch.loading.part import body_part, load
from brepmatch.methods import match
from brepmatch.threads import configure


def _timed_whole(pair: Path) -> tuple[float, list]:
    t0 = time.perf_counter()
    a, b = load(pair / "original.step"), load(pair / "updated.step")
    got = match(a, b)
    return time.perf_counter() - t0, got.bodies


def _timed_alone(pair: Path, rows: list, tmp: Path) -> float:
    """Each body pair of the truth written as two files of its own, loaded and matched."""
    a, b = load(pair / "original.step"), load(pair / "updated.step")
    total = 0.0
    for k, row in enumerate(rows):
        if row["original"] is None or row["updated"] is None:
            continue
        pa, pb = tmp / f"{k}a.step", tmp / f"{k}b.step"
        write_step(body_part(a, row["original"]).part.shape, pa, fixed_time=True)
        write_step(body_part(b, row["updated"]).part.shape, pb, fixed_time=True)
        t0 = time.perf_counter()
        match(load(pa), load(pb))
        total += time.perf_counter() - t0
    return total


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("root", type=Path, help="the folder generate-bodies wrote (assembly/, multisolid/)")
    ap.add_argument("--split", default="test")
    ap.add_argument("--limit", type=int, default=None)
    ap.add_argument("--skip-timing", action="store_true")
    args = ap.parse_args()
    configure(1)
    for encoding in ("assembly", "multisolid"):
        pairs = dataset_pairs(str(args.root / encoding), args.split)[: args.limit]
        score, whole_s, alone_s = BodyScore(), 0.0, 0.0
        with tempfile.TemporaryDirectory() as tmp:
            for pair in pairs:
                truth = json.loads((pair / "truth.json").read_text())["body_truth"]
                seconds, rows = _timed_whole(pair)
                score += score_bodies(rows, truth, pair.name)
                if not args.skip_timing:
                    whole_s += seconds
                    alone_s += _timed_alone(pair, truth, Path(tmp))
        print(f"== {encoding}: {len(pairs)} pairs, {score.bodies} updated bodies ==")
        print(
            f"  body pairs right {score.tp}, added said added {score.tn}, identical instances ambiguous "
            f"{score.ambiguous}, missed {score.missed}, wrong partner {score.incorrect}, added paired {score.fp}; "
            f"removed said removed {score.removed_right}, removed paired {score.removed_paired}"
        )
        for line in score.wrong:
            print(f"  WRONG {line}")
        if not args.skip_timing and alone_s > 0:
            print(
                f"  cost: whole pairs {whole_s:.1f} s, body pairs alone {alone_s:.1f} s, ratio {whole_s / alone_s:.2f}"
            )


if __name__ == "__main__":
    main()
