"""Per-stage timings of the foundation (read, graph, features, exact match) and the share of
entities exact matching settles on real revision pairs.

    python benchmarks/foundation_speed.py [--shared ../shared] [--largest 8]

Read = the safe (child-process) STEP read; "features" = the graph and features, computed in
the reading child right after the read; ratios are stage time / read time in the same run.
Where the package has the one-pass kernel read (``brepmatch.kernel.sampling``), the features'
stages are also timed in this process: topology walk, ``describe``, ``plan``, ``sample``, and
the numpy ``compute`` (``--stages``).
"""

from __future__ import annotations

import argparse
import json
import statistics
import time
from pathlib import Path

import numpy as np

from brepmatch.loading.part import load
from brepmatch.matching.exact import exact_match

ROOT = Path(__file__).resolve().parent.parent


def stages(shape: object, repeat: int) -> str:
    """Median seconds of the kernel pass's stages on ``shape``, in this process."""
    from brepmatch.features.compute import compute, plan
    from brepmatch.kernel import sampling
    from brepmatch.kernel.topology import extract

    runs = []
    for _ in range(repeat):
        t = [time.perf_counter()]
        index, raw = extract(shape)
        t.append(time.perf_counter())
        desc = sampling.describe(index, raw)
        t.append(time.perf_counter())
        todo = plan(desc, raw)
        t.append(time.perf_counter())
        got = sampling.sample(index, desc.curves, todo)
        t.append(time.perf_counter())
        compute(desc, got, raw, lambda which, faces=index.faces: sampling.tight_boxes(faces, which))
        t.append(time.perf_counter())
        runs.append(np.diff(t))
    return "   " + " / ".join(f"{v:.3f}" for v in np.median(runs, axis=0))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--shared", default=str(ROOT.parent / "shared"))
    ap.add_argument("--largest", type=int, default=8, help="how many of the largest corpus parts")
    ap.add_argument("--repeat", type=int, default=3, help="runs per part; the median is printed")
    ap.add_argument("--stages", action="store_true", help="also time the kernel pass's stages")
    args = ap.parse_args()
    shared = Path(args.shared)
    manifest = json.loads((shared / "corpus" / "MANIFEST.json").read_text())
    largest = sorted(manifest, key=lambda m: -m["faces"])[: args.largest]

    print(f"== largest {len(largest)} corpus parts (median of {args.repeat} runs) ==")
    head = f"{'part':<48} {'faces':>5} {'read s':>7} {'graph+features':>12} {'exact(self)':>12}"
    print(head + ("   walk / describe / plan / sample / compute s" if args.stages else ""))
    ratios = []
    for m in largest:
        runs = []
        for _ in range(args.repeat):
            p = load(shared / m["file"])
            t0 = time.perf_counter()
            exact_match(p, p)
            runs.append({**p.timings, "exact": time.perf_counter() - t0})
        med = {k: statistics.median(r[k] for r in runs) for k in runs[0]}
        r = med["read"]
        feats = med.get("graph", 0.0) + med["features"]  # (older code timed the graph apart)
        ratios.append(feats / r)
        name = Path(m["file"]).name[:48]
        print(
            f"{name:<48} {p.counts()['faces']:>5} {r:>7.3f} {feats:>6.3f} {feats / r:>4.2f}x "
            f"{med['exact']:>6.3f} {med['exact'] / r:>4.2f}x" + (stages(p.shape, args.repeat) if args.stages else "")
        )
    print(f"graph+features / read: median {statistics.median(ratios):.2f}, max {max(ratios):.2f}")

    print("\n== revision pairs: exact matching ==")
    print(f"{'pair':<52} {'faces':>9} {'read s':>7} {'exact s':>8} {'faces%':>7} {'edges%':>7} {'verts%':>7}")
    totals = {"faces": [0, 0], "edges": [0, 0], "vertices": [0, 0]}
    for d in sorted((shared / "revisions").iterdir()):
        if not (d / "old.step").exists():
            continue
        old, new = load(d / "old.step"), load(d / "new.step")
        t0 = time.perf_counter()
        res = exact_match(old, new)
        dt = time.perf_counter() - t0
        shares = []
        for kind in totals:
            n = new.counts()[kind]
            k = len(res.of(kind))
            totals[kind][0] += k
            totals[kind][1] += n
            shares.append(100.0 * k / max(n, 1))
        read = old.timings["read"] + new.timings["read"]
        faces = f"{old.counts()['faces']}/{new.counts()['faces']}"
        print(f"{d.name[:52]:<52} {faces:>9} {read:>7.3f} {dt:>8.4f} " + " ".join(f"{s:>7.1f}" for s in shares))
    print(
        "pooled share of updated entities exact-matched: "
        + ", ".join(f"{k} {100.0 * a / max(b, 1):.1f}%" for k, (a, b) in totals.items())
    )


if __name__ == "__main__":
    main()
