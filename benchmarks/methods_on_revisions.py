"""Every matching method on the real revision pairs: share of updated entities matched, and
time per pair (no ground truth exists for these; figures say how much each method dares).

    python benchmarks/methods_on_revisions.py [--methods exact,overlap,adjacency]
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

from brepmatch.loading.part import load
from brepmatch.methods import match

ROOT = Path(__file__).resolve().parent.parent
KINDS = ("faces", "edges", "vertices")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--revisions", default=str(ROOT.parent / "shared" / "revisions"))
    ap.add_argument("--methods", default="exact,overlap,adjacency")
    args = ap.parse_args()
    methods = args.methods.split(",")
    pairs = sorted(d for d in Path(args.revisions).iterdir() if (d / "old.step").exists())
    tot = {m: {k: [0, 0] for k in KINDS} for m in methods}
    secs = {m: 0.0 for m in methods}
    read = 0.0
    print(f"{'pair':<46}" + "".join(f"{m:>24}" for m in methods))
    for d in pairs:
        old, new = load(d / "old.step"), load(d / "new.step")
        read += old.timings["read"] + new.timings["read"]
        cells = []
        for m in methods:
            t0 = time.perf_counter()
            r = match(old, new, m)
            secs[m] += time.perf_counter() - t0
            share = []
            for k in KINDS:
                tot[m][k][0] += len(r.of(k))
                tot[m][k][1] += new.counts()[k]
                share.append(100 * len(r.of(k)) / max(new.counts()[k], 1))
            cells.append("/".join(f"{s:.0f}" for s in share))
        print(f"{d.name[:46]:<46}" + "".join(f"{c:>24}" for c in cells))
    print(f"\n{len(pairs)} pairs; read time {read / len(pairs):.3f} s per pair (both files)")
    for m in methods:
        shares = ", ".join(f"{k} {100 * a / max(b, 1):.1f}%" for k, (a, b) in tot[m].items())
        print(f"{m:<10} matched {shares}; {secs[m] / len(pairs):.3f} s per pair")


if __name__ == "__main__":
    main()
