"""Write the matches of some methods on a dataset split, one file per pair and method, and print
a digest of them all: the check that a change keeps (or how far it moves) every match.

Uses only ``load``, ``match`` and ``to_json``, so it also runs against an older checkout of the
package (``PYTHONPATH=OLD/src python benchmarks/val_matches.py ...``). ``--compare OTHER`` (a
folder an earlier run wrote) counts the pairs whose matches differ and scores both runs on
them against the truth.

    PYTHONPATH=/tmp/old/src python benchmarks/val_matches.py data/complete --out runs/val-old
    python benchmarks/val_matches.py data/complete --out runs/val-new --compare runs/val-old
    python benchmarks/val_matches.py compare data/complete runs/val-new runs/val-old
"""

from __future__ import annotations

import argparse
import hashlib
import json
import multiprocessing as mp
from pathlib import Path

import numpy as np

from brepmatch import match  # the top-level name: this script also runs against older checkouts
from brepmatch.evaluation.harness import dataset_pairs
from brepmatch.evaluation.metrics import classify
from brepmatch.loading.part import load
from brepmatch.matching.result import KINDS, from_json, read_json, to_json


def _pair(job: tuple[str, list[str], str]) -> list[tuple[str, str]]:
    pair, methods, out = Path(job[0]), job[1], Path(job[2])
    orig = load(pair / "original.step", isolate=False)
    upd = load(pair / "updated.step", isolate=False)
    written = []
    for m in methods:
        data = to_json(match(orig, upd, m), orig, upd)
        body = json.dumps({k: data[k] for k in KINDS}, indent=0, sort_keys=True) + "\n"
        path = out / m / f"{pair.name}.json"
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(body)
        written.append((m, hashlib.sha256(body.encode()).hexdigest()))
    return written


def _one_thread() -> None:
    import torch

    torch.set_num_threads(1)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("dataset")
    ap.add_argument("--split", default="val")
    ap.add_argument("--methods", default="adjacency,model")
    ap.add_argument("--out", required=True)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--limit", type=int, default=None)
    ap.add_argument("--compare", help="an earlier run's --out folder: count and score the pairs that differ")
    args = ap.parse_args()
    methods = args.methods.split(",")
    jobs = [(str(p), methods, args.out) for p in dataset_pairs(args.dataset, args.split)[: args.limit]]
    digest = {m: hashlib.sha256() for m in methods}
    with mp.get_context("fork").Pool(args.workers, initializer=_one_thread) as pool:
        for res in pool.imap(_pair, jobs):  # in pair order, so the digest is reproducible
            for m, h in res:
                digest[m].update(h.encode())
    for m in methods:
        print(f"{m:<12} {len(jobs)} pairs  sha256 {digest[m].hexdigest()}")
    if args.compare:
        for m in methods:
            compare(m, [Path(j[0]) for j in jobs], Path(args.out) / m, Path(args.compare) / m)


def _scored(pair: Path, path: Path) -> np.ndarray:
    """(TP, TN, missed, incorrect, FP) over all entity types of one written matches file."""
    truth, raw = read_json(pair / "truth.json")
    pred = from_json(json.loads(path.read_text()))
    c = classify(pred, truth, _counts(pair), None, raw.get("unlabelled"), raw.get("split_original"))
    return sum(v.values for v in c.values())


def _counts(pair: Path) -> dict[str, int]:
    from brepmatch.kernel.io import read_shape
    from brepmatch.kernel.topology import extract

    index, raw = extract(read_shape(pair / "updated.step", "step"))
    return {"faces": len(index.faces), "edges": len(index.edges), "vertices": len(index.vertices)}


def _matched(path: Path) -> list:
    """The pairs a matches file holds (with ``also`` and ``merged``), whatever its version."""
    data = json.loads(path.read_text())
    return [
        (k, r["original"], r["updated"], tuple(r.get("also", ())), tuple(r.get("merged", ())))
        for k in KINDS
        for r in sorted(data[k], key=lambda r: (r["updated"], r["original"]))
    ]


def main_compare() -> None:
    """``python benchmarks/val_matches.py compare DATASET NEW OLD [--split S] [--methods ...]``:
    compare two earlier runs without matching again."""
    ap = argparse.ArgumentParser()
    ap.add_argument("cmd")
    ap.add_argument("dataset")
    ap.add_argument("new")
    ap.add_argument("old")
    ap.add_argument("--split", default="val")
    ap.add_argument("--methods", default="adjacency,model")
    args = ap.parse_args()
    pairs = dataset_pairs(args.dataset, args.split)
    for m in args.methods.split(","):
        compare(m, [Path(p) for p in pairs], Path(args.new) / m, Path(args.old) / m)


def compare(method: str, pairs: list[Path], new: Path, old: Path) -> None:
    """Print how many pairs' matches differ between two runs (the matched pairs, not the files'
    other keys: a newer format adds some), and both runs' scores on them."""
    differ = [p for p in pairs if _matched(new / f"{p.name}.json") != _matched(old / f"{p.name}.json")]
    line = f"{method:<12} {len(differ)} of {len(pairs)} pairs differ"
    if differ:
        a = sum(_scored(p, new / f"{p.name}.json") for p in differ)
        b = sum(_scored(p, old / f"{p.name}.json") for p in differ)
        share = lambda c: f"{100 * (c[0] + c[1]) / c.sum():.2f} % correct, {100 * (c[3] + c[4]) / c.sum():.2f} % wrong"  # noqa: E731
        line += f"; on them, this run {share(a)} ({a.tolist()}), the other {share(b)} ({b.tolist()})"
    print(line)


if __name__ == "__main__":
    import sys

    main_compare() if sys.argv[1:2] == ["compare"] else main()
