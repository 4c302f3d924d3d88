"""Write the matches of some methods on a dataset split, one file per pair and method, and print
a digest of them all: the check that a change keeps (or how far it moves) every match.

Uses only ``load``, ``match`` and ``to_json``, so it also runs against an older checkout of the
package (``PYTHONPATH=OLD/src python benchmarks/val_matches.py ...``); compare two runs with
``diff -r A B`` or by their digests.

    python benchmarks/val_matches.py data/complete --split val --methods adjacency,model --out runs/val-matches
"""

from __future__ import annotations

import argparse
import hashlib
import json
import multiprocessing as mp
from pathlib import Path

from brepmatch.evaluation.harness import dataset_pairs
from brepmatch.loading.part import load
from brepmatch.matching.methods import match
from brepmatch.matching.result import KINDS, to_json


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
    args = ap.parse_args()
    methods = args.methods.split(",")
    jobs = [(str(p), methods, args.out) for p in dataset_pairs(args.dataset, args.split)[:args.limit]]
    digest = {m: hashlib.sha256() for m in methods}
    with mp.get_context("fork").Pool(args.workers, initializer=_one_thread) as pool:
        for res in pool.imap(_pair, jobs):  # in pair order, so the digest is reproducible
            for m, h in res:
                digest[m].update(h.encode())
    for m in methods:
        print(f"{m:<12} {len(jobs)} pairs  sha256 {digest[m].hexdigest()}")


if __name__ == "__main__":
    main()
