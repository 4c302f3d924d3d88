"""Shared by the model benchmarks: the command-line options and a loop that runs the shipped (or
a given) model on each pair of a dataset split."""

from __future__ import annotations

import argparse
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path

from brepmatch.evaluation.harness import dataset_pairs
from brepmatch.inference.defaults import DEFAULT_MARGIN
from brepmatch.inference.network import Network
from brepmatch.inference.search import model_match
from brepmatch.inference.weights import SHIPPED
from brepmatch.loading.part import load
from brepmatch.matching.result import Matches, read_json
from brepmatch.matching.seeds import model_seeds


def arguments(doc: str, split: str, threshold: float) -> argparse.ArgumentParser:
    """dataset, --split, --limit, --threshold, --margin, --model."""
    ap = argparse.ArgumentParser(description=doc.splitlines()[0])
    ap.add_argument("dataset")
    ap.add_argument("--split", default=split)
    ap.add_argument("--limit", type=int, default=None)
    ap.add_argument("--threshold", type=float, default=threshold)
    ap.add_argument("--margin", type=float, default=DEFAULT_MARGIN)
    ap.add_argument("--model", default=str(SHIPPED))
    ap.add_argument("--exact-seeds", action="store_true", help="seed with exact matching alone (the old default)")
    return ap


@dataclass
class Run:
    pair: Path
    original: object
    updated: object
    truth: Matches
    raw: dict  # the truth file as read
    pred: Matches
    trace: dict = field(default_factory=dict)  # model_match's final candidates and scores


def model_runs(args: argparse.Namespace) -> Iterator[Run]:
    """The model (one thread) on each pair of ``args.split``, seeded as ``--method model`` seeds it
    (exact matches, faces that overlap one face and no other, translated matches; without the
    overlaps with ``--exact-seeds``), closing the sole edge between two matched faces as the
    default does (not with ``--exact-seeds``)."""
    from tqdm import tqdm

    model = Network.load(args.model)
    for d in tqdm(dataset_pairs(args.dataset, args.split)[: args.limit], unit="pair"):
        orig, upd = load(d / "original.step", isolate=False), load(d / "updated.step", isolate=False)
        truth, raw = read_json(d / "truth.json", counts=(orig.counts(), upd.counts()))
        trace: dict = {}
        seeds = model_seeds(orig, upd, overlaps=not args.exact_seeds)
        closure = "off" if args.exact_seeds else "end"  # the old default closed no edges
        pred = model_match(
            model, orig, upd, seeds, threshold=args.threshold, margin=args.margin, trace=trace, closure=closure
        )
        yield Run(d, orig, upd, truth, raw, pred, trace)
