"""``brepmatch evaluate``: run matching methods on a dataset's pairs and score them.

Each pair is loaded once; exact matching is run once to know which updated entities it
settles (the "unsettled" figures are restricted to the rest, where methods differ); then
every method (every threshold of a thresholded method) runs and is scored with
:func:`~brepmatch.evaluation.metrics.classify`. Pairs run in parallel worker processes.
"""

from __future__ import annotations

import json
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from tqdm import tqdm

from brepmatch.distributed import dask_client, run_ordered
from brepmatch.errors import BadInputError
from brepmatch.evaluation.ablations import EVALUATED, EVALUATED_THRESHOLDED
from brepmatch.evaluation.metrics import Counts, classify
from brepmatch.loading.part import load
from brepmatch.matching.exact import exact_match
from brepmatch.matching.prepare import aligned
from brepmatch.matching.registration import register
from brepmatch.matching.result import read_for_parts
from brepmatch.methods import match, use_weights
from brepmatch.settings import ReadLimits
from brepmatch.threads import configure
from brepmatch.vocabulary import KINDS


@dataclass(frozen=True)
class Record:
    pair: str
    method: str
    threshold: float | None
    subset: str  # "all" or "unsettled"
    kind: str
    counts: tuple[int, ...]
    seconds: float


def dataset_pairs(dataset: str, split: str | None) -> list[Path]:
    """Pair folders of ``split`` (all pairs when None) in sorted order."""
    root = Path(dataset)
    if not (root / "pairs").is_dir():
        raise BadInputError("not a dataset (no pairs/ folder)", dataset)
    if split is None or split == "all":
        ids = sorted(p.name for p in (root / "pairs").iterdir() if (p / "truth.json").exists())
    else:
        splits_file = root / "splits.json"
        if not splits_file.exists():
            raise BadInputError("dataset has no splits.json", dataset)
        splits = json.loads(splits_file.read_text())
        if split not in splits:
            raise BadInputError(f"no split {split!r} (have {', '.join(splits)})", dataset)
        ids = sorted(splits[split])
    return [root / "pairs" / i for i in ids]


def evaluate_pair(
    pair: Path, methods: list[str], thresholds: list[float], limits: ReadLimits = ReadLimits()
) -> list[Record]:
    """Score every method on one pair (its files read within ``limits``)."""
    orig = load(pair / "original.step", isolate=False, workers=1, limits=limits)
    upd = load(pair / "updated.step", isolate=False, workers=1, limits=limits)
    truth, raw, _ = read_for_parts(pair / "truth.json", orig, upd)
    alignment = register(orig, upd)  # once per pair; every method is given it (and its regions)
    _, placed_upd, _ = aligned(orig, upd, alignment)
    skip, split = raw.get("unlabelled"), raw.get("split_original")
    n = upd.counts()
    settled = exact_match(orig, placed_upd)
    unsettled = {k: set(range(n[k])) - {m.updated for m in settled.of(k)} for k in KINDS}
    out = []
    for method in methods:
        for t in thresholds if method in EVALUATED_THRESHOLDED else [None]:
            t0 = time.perf_counter()
            pred = match(orig, upd, method, threshold=t, align=alignment, matcher=EVALUATED[method])
            dt = time.perf_counter() - t0
            for subset, sel in (("all", None), ("unsettled", unsettled)):
                for kind, c in classify(pred, truth, n, sel, skip, split).items():
                    out.append(Record(pair.name, method, t, subset, kind, tuple(int(x) for x in c.values), dt))
    return out


def _run_one_thread(args: tuple[Any, ...]) -> list[Record] | str:
    """:func:`_run` in a worker process: one thread for the model (no oversubscription), and
    the weights files the caller chose."""

    configure(1)
    use_weights(*args[3])
    return _run(args)


def _run(args: tuple[Any, ...]) -> list[Record] | str:
    pair, methods, thresholds, _, limits = args
    try:
        return evaluate_pair(pair, methods, thresholds, limits)
    except BadInputError as exc:
        return f"{pair.name}: {exc}"


def evaluate(
    dataset: str,
    split: str | None,
    methods: list[str],
    thresholds: list[float],
    workers: int = 1,
    progress: bool = True,
    limit: int | None = None,
    cluster: str | None = None,
    weights: tuple[str | None, str | None] = (None, None),
    limits: ReadLimits = ReadLimits(),
) -> tuple[list[Record], list[str]]:
    """Records for every pair × method × threshold × subset × entity type, and skipped pairs.

    ``cluster`` (a Dask scheduler address) or ``workers`` > 1 (a local Dask cluster) spread the
    pairs over processes (:mod:`brepmatch.distributed`); the records are the same and in the
    same order either way. ``weights``: the weights files of the learned matcher and the
    contrastive baseline in worker processes (None: the shipped ones; this process keeps its
    own, :func:`~brepmatch.methods.use_weights`). ``limits``: how each pair's files are read (the
    largest file, the farthest geometry, strict or not)."""
    unknown = [m for m in methods if m not in EVALUATED]
    if unknown:
        raise BadInputError(f"unknown method(s) {', '.join(unknown)} (available: {', '.join(sorted(EVALUATED))})")
    pairs = dataset_pairs(dataset, split)[:limit]
    if not pairs:
        raise BadInputError(f"no pairs in split {split!r}", dataset)

    jobs = [(p, methods, thresholds, weights, limits) for p in pairs]
    records: list[Record] = []
    failed: list[str] = []
    bar = tqdm(total=len(jobs), unit="pair", disable=not progress, desc="evaluate")
    with dask_client(cluster, workers) as client:
        fn = _run_one_thread if client is not None else _run
        for res in run_ordered(client, fn, jobs, lambda: bar.update(1)):
            (failed.append(res) if isinstance(res, str) else records.extend(res))
    bar.close()
    return records, failed


def pooled(records: list[Record]) -> dict[tuple[Any, ...], tuple[Counts, int, float]]:
    """(method, threshold, subset, kind) -> (summed counts, pairs, mean seconds per pair)."""
    acc: dict[tuple[Any, ...], list[Any]] = {}
    for r in records:
        key = (r.method, r.threshold, r.subset, r.kind)
        a = acc.setdefault(key, [Counts(), set(), {}])
        a[0] = a[0] + Counts(np.asarray(r.counts))
        a[1].add(r.pair)
        a[2][r.pair] = r.seconds
    return {k: (c, len(p), sum(s.values()) / max(len(s), 1)) for k, (c, p, s) in acc.items()}
