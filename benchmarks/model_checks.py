"""Checks of a trained model: recall of true pairs in the candidate sets; batched rounds
against one pair per round (quality and time, on small val pairs); lazy rescoring of
near-zero candidates against rescoring every changed one (matches that differ, time); and
matching time against read time for test pairs of about 50, 200 and 700 faces (the nearest
sizes the split has).

    python benchmarks/model_checks.py data/complete --model model.safetensors [--pairs 40] [--greedy 12]
        [--lazy 60 [--lazy-split val]] [--repeat 3] [--speed-only]
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

from brepmatch.inference.arrays import PairArrays
from brepmatch.inference.candidates import candidates
from brepmatch.inference.network import Network
from brepmatch.inference.search import model_match
from brepmatch.learning.inputs import load_pair
from brepmatch.loading.part import load
from brepmatch.matching.exact import exact_match
from brepmatch.matching.seeds import model_seeds

KINDS = ("faces", "edges", "vertices")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("dataset")
    ap.add_argument("--model", required=True)
    ap.add_argument("--pairs", type=int, default=40)
    ap.add_argument("--greedy", type=int, default=12, help="val pairs (<= 150 faces) for the batching check")
    ap.add_argument(
        "--extra",
        nargs="*",
        default=[],
        metavar="OLD:NEW",
        help="more pairs for the speed table (e.g. large revision pairs)",
    )
    ap.add_argument("--lazy", type=int, default=60, help="pairs for the lazy-rescoring check")
    ap.add_argument("--lazy-split", default="val", help="split for the lazy-rescoring check")
    ap.add_argument("--repeat", type=int, default=3, help="speed table: median of this many runs per pair")
    ap.add_argument("--speed-only", action="store_true", help="only the speed table")
    args = ap.parse_args()
    root = Path(args.dataset)
    model = Network.load(args.model)
    ids = [] if args.speed_only else json.loads((root / "splits.json").read_text())["val"][: args.pairs]
    hit = {k: 0 for k in KINDS}
    total = {k: 0 for k in KINDS}
    sizes = []
    if ids:
        from brepmatch.learning.train import build_cache

        build_cache(root, ids, workers=2, progress=True)  # the tensors training caches (made here if missing)
    for i in ids:
        f = root / ".cache" / f"{i}.safetensors"
        if not f.exists():
            continue
        p = load_pair(f)
        arr = PairArrays(p.a.arrays(), p.b.arrays())
        enc = model.encode(arr)
        for k in KINDS:
            c = candidates(arr.a.pos[k], arr.b.pos[k], enc.ha[k], enc.hb[k])
            nb = p.b.counts()[k]
            keys = set((c[:, 0] * nb + c[:, 1]).tolist())
            t = p.truth[k]
            hit[k] += sum(1 for a, b in t.tolist() if a * nb + b in keys)
            total[k] += t.shape[0]
        sizes.append((p.b.counts()["faces"], i))
    if not args.speed_only:
        print(
            f"candidate recall of true pairs ({len(sizes)} val pairs): "
            + ", ".join(f"{k} {100 * hit[k] / max(total[k], 1):.2f}%" for k in KINDS)
        )
        _batching(root, model, args.greedy)
        _lazy(root, model, args.lazy, args.lazy_split)
    targets = (50, 200, 700)
    all_ids = json.loads((root / "splits.json").read_text())["test"]
    print(
        f"{'pair':<44} {'faces':>6} {'read s':>7} {'graph+feat':>10} {'seeds s':>8} {'model s':>8} {'match/read':>10}"
    )
    sizes_test = {i: json.loads((root / "pairs" / i / "truth.json").read_text())["updated"]["faces"] for i in all_ids}
    jobs = []
    for target in targets:
        i = min(all_ids, key=lambda x: (abs(sizes_test[x] - target), x))
        jobs.append((i, root / "pairs" / i / "original.step", root / "pairs" / i / "updated.step"))
    for e in args.extra:
        old, new = e.split(":", 1)
        jobs.append((Path(new).parent.name or new, Path(old), Path(new)))
    for i, fa, fb in jobs:
        runs = []
        for _ in range(args.repeat):
            a, b = load(fa), load(fb)
            n = b.counts()["faces"]
            read = a.timings["read"] + b.timings["read"]
            prep = sum(p.timings[k] for p in (a, b) for k in p.timings if k != "read")
            t0 = time.perf_counter()
            ex = model_seeds(a, b)
            t1 = time.perf_counter()
            model_match(model, a, b, ex)
            dt = time.perf_counter() - t1
            runs.append((read, prep, t1 - t0, dt, (t1 - t0 + dt) / read))
        read, prep, ex_s, dt, ratio = np.median(np.array(runs), axis=0)  # each column's median
        print(f"{i[:44]:<44} {n:>6} {read:>7.3f} {prep:>10.3f} {ex_s:>8.3f} {dt:>8.3f} {ratio:>10.2f}")


def _lazy(root: Path, model, n: int, split: str = "val") -> None:
    """Default (lazy) rescoring against rescoring every candidate whose inputs changed."""
    ids = json.loads((root / "splits.json").read_text())[split][:n]
    differ, pairs_differ, total = 0, 0, 0
    secs = {"lazy": 0.0, "exact": 0.0}
    for i in ids:
        d = root / "pairs" / i
        a, b = load(d / "original.step"), load(d / "updated.step")
        ex = exact_match(a, b)
        got = {}
        for mode, lazy in (("lazy", None), ("exact", 0.0)):
            t0 = time.perf_counter()
            r = model_match(model, a, b, ex) if lazy is None else model_match(model, a, b, ex, lazy=lazy)
            secs[mode] += time.perf_counter() - t0
            got[mode] = {(k, m.original, m.updated) for k in KINDS for m in r.of(k)}
        diff = len(got["lazy"] ^ got["exact"])
        differ += diff
        pairs_differ += diff > 0
        total += len(got["exact"])
    print(
        f"lazy vs exact rescoring, {len(ids)} {split} pairs: {differ} of {total} matches differ "
        f"(in {pairs_differ} pairs); {secs['lazy']:.1f} s vs {secs['exact']:.1f} s"
    )


def _batching(root: Path, model, n: int) -> None:
    """Batched rounds (the default) against one pair per round, on the first ``n`` small val pairs."""
    from brepmatch.evaluation.metrics import classify
    from brepmatch.matching.result import read_json

    ids = json.loads((root / "splits.json").read_text())["val"]
    tot = {m: {k: np.zeros(5, dtype=np.int64) for k in KINDS} for m in ("batched", "one per round")}
    secs = {m: 0.0 for m in tot}
    used = 0
    for i in ids:
        if used >= n:
            break
        d = root / "pairs" / i
        if json.loads((d / "truth.json").read_text())["updated"]["faces"] > 150:
            continue
        a, b = load(d / "original.step"), load(d / "updated.step")
        truth, _ = read_json(d / "truth.json", counts=(a.counts(), b.counts()))
        ex = exact_match(a, b)
        for mode, batch in (("batched", None), ("one per round", 1)):
            t0 = time.perf_counter()
            r = model_match(model, a, b, ex, batch=batch)
            secs[mode] += time.perf_counter() - t0
            c = classify(r, truth, b.counts())
            for k in KINDS:
                tot[mode][k] += c[k].values
        used += 1
    print(f"batched rounds vs one pair per round, {used} val pairs of <= 150 faces, threshold 0.7 (correct / wrong %):")
    for mode, per in tot.items():
        cells = []
        for k in KINDS:
            v = per[k]
            cells.append(
                f"{k} {100 * (v[0] + v[1]) / max(v.sum(), 1):.2f} / {100 * (v[3] + v[4]) / max(v.sum(), 1):.2f}"
            )
        print(f"  {mode:<14} " + ", ".join(cells) + f"; {secs[mode] / max(used, 1):.2f} s per pair")


if __name__ == "__main__":
    main()
