"""Checks of a trained model: recall of true pairs in the candidate sets, and matching time
against read time for parts of about 50, 200 and 700 faces.

    python benchmarks/model_checks.py data/complete --model model.safetensors [--pairs 40]
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import torch

from brepmatch.learning.candidates import candidates
from brepmatch.learning.infer import model_match
from brepmatch.learning.inputs import load_pair
from brepmatch.learning.weights import load_model
from brepmatch.loading.part import load
from brepmatch.matching.exact import exact_match

KINDS = ("faces", "edges", "vertices")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("dataset")
    ap.add_argument("--model", required=True)
    ap.add_argument("--pairs", type=int, default=40)
    args = ap.parse_args()
    root = Path(args.dataset)
    model, _ = load_model(args.model)
    ids = json.loads((root / "splits.json").read_text())["val"][: args.pairs]
    hit = {k: 0 for k in KINDS}
    total = {k: 0 for k in KINDS}
    sizes = []
    with torch.no_grad():
        for i in ids:
            f = root / ".cache" / f"{i}.safetensors"
            if not f.exists():
                continue
            p = load_pair(f)
            ha, hb = model.encoder(p.a), model.encoder(p.b)
            for k in KINDS:
                c = candidates(p.a.pos[k], p.b.pos[k], ha[k], hb[k])
                nb = p.b.counts()[k]
                keys = set((c[:, 0] * nb + c[:, 1]).tolist())
                t = p.truth[k]
                hit[k] += sum(1 for a, b in t.tolist() if a * nb + b in keys)
                total[k] += t.shape[0]
            sizes.append((p.b.counts()["faces"], i))
    print("candidate recall of true pairs (val): " +
          ", ".join(f"{k} {100 * hit[k] / max(total[k], 1):.2f}%" for k in KINDS))
    targets = (50, 200, 700)
    all_ids = json.loads((root / "splits.json").read_text())["test"]
    print(f"{'pair':<52} {'faces':>6} {'read s':>7} {'model s':>8} {'ratio':>6}")
    for target in targets:
        best = None
        for i in all_ids:
            truth = json.loads((root / "pairs" / i / "truth.json").read_text())
            n = truth["updated"]["faces"]
            if best is None or abs(n - target) < abs(best[0] - target):
                best = (n, i)
        n, i = best
        d = root / "pairs" / i
        a, b = load(d / "original.step"), load(d / "updated.step")
        read = a.timings["read"] + b.timings["read"]
        t0 = time.perf_counter()
        model_match(model, a, b, exact_match(a, b))
        dt = time.perf_counter() - t0
        print(f"{i[:52]:<52} {n:>6} {read:>7.3f} {dt:>8.3f} {dt / read:>6.2f}")


if __name__ == "__main__":
    main()
