"""Load every part of a corpus folder: graph and features must build without error.

    python benchmarks/corpus_load.py [--corpus ../shared/corpus]

Prints one line per failure and a summary (parts, failures by message, entity totals, time).
"""

from __future__ import annotations

import argparse
import collections
import time
from pathlib import Path

import numpy as np
from tqdm import tqdm

from brepmatch.errors import BadInputError
from brepmatch.loading.part import load

ROOT = Path(__file__).resolve().parent.parent


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--corpus", default=str(ROOT.parent / "shared" / "corpus"))
    args = ap.parse_args()
    files = sorted(p for p in Path(args.corpus).rglob("*") if p.suffix.lower() in (".step", ".stp"))
    fails = collections.Counter()
    totals = collections.Counter()
    warn = 0
    t0 = time.perf_counter()
    ratio = []
    for f in tqdm(files, unit="part"):
        try:
            p = load(f)
        except BadInputError as exc:
            tqdm.write(f"FAIL {exc}")
            fails[str(exc).split(": ", 1)[-1]] += 1
            continue
        ok = all(np.isfinite(m).all() for m in (p.features.face, p.features.edge, p.features.loop, p.features.vertex))
        if not ok:
            tqdm.write(f"NONFINITE features: {f}")
            fails["non-finite features"] += 1
        warn += bool(p.warnings)
        totals.update(p.counts())
        ratio.append((p.timings["graph"] + p.timings["features"]) / p.timings["read"])
    dt = time.perf_counter() - t0
    print(
        f"parts {len(files)}, loaded {len(files) - sum(fails.values())}, failed {sum(fails.values())}, "
        f"with warnings {warn}, {dt:.1f} s"
    )
    for why, n in fails.most_common():
        print(f"  {n} x {why}")
    print("entities: " + ", ".join(f"{k} {v}" for k, v in totals.items()))
    if ratio:
        print(f"(graph+features)/read per part: median {np.median(ratio):.2f}, p90 {np.percentile(ratio, 90):.2f}")


if __name__ == "__main__":
    main()
