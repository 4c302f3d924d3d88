"""``brepmatch generate``: synthetic variations with kernel-history ground truth."""

from __future__ import annotations

import os
from typing import TYPE_CHECKING

from brepmatch.errors import BadInputError
from brepmatch.vocabulary import DATASET_RECIPES

if TYPE_CHECKING:
    import argparse

    from brepmatch.cli.types import Subparsers


def _range(text: str) -> tuple[int, int]:
    try:
        lo, _, hi = text.partition("-")
        return int(lo), int(hi or lo)
    except ValueError:
        raise BadInputError(f"--variations must look like 4-18, got {text!r}") from None


def add_parser(sub: Subparsers) -> argparse.ArgumentParser:
    p = sub.add_parser(
        "generate",
        help="make a dataset of part variations with ground-truth matches",
        description="Edit every source part in the kernel (geometric deformations and/or "
        "constructive operations) and write (original, updated, truth) pairs in the dataset "
        "layout (docs/datasets.md). Resumable: rerun the same command to continue.",
    )
    p.add_argument("--corpus", default=None, help="folder of source STEP files (e.g. ../shared/corpus)")
    p.add_argument("--out", required=True, help="dataset folder to write (or resume)")
    p.add_argument(
        "--recipe",
        "--kind",  # the name before 2026-12 (kind now means the entity type only)
        dest="recipe",
        default="complete",
        choices=DATASET_RECIPES,
        help="which edits the variations apply (default complete)",
    )
    p.add_argument("--variations", default="4-18", help="variations per part, MIN-MAX (default 4-18)")
    p.add_argument(
        "--seed",
        type=int,
        default=0,
        help="random seed of the edits and of the split (default 0; another seed, another dataset)",
    )
    p.add_argument(
        "--workers", type=int, default=os.cpu_count() or 1, help="worker processes (a local Dask cluster when > 1)"
    )
    p.add_argument("--cluster", metavar="tcp://HOST:8786", help="generate the parts on this Dask scheduler's workers")
    p.add_argument("--limit", type=int, default=None, help="use only the first N source parts")
    p.add_argument("--every", type=int, default=1, help="use every K-th source part (a spread-out subset)")
    p.add_argument("--procedural", type=int, default=0, help="add N procedural parts to the sources")
    p.add_argument(
        "--splits",
        default=None,
        help="generate only the parts of these splits, e.g. val,test (the same pairs as in the full "
        "dataset; rerun without it to add the rest)",
    )
    p.add_argument(
        "--time-limit",
        type=float,
        default=None,
        help="start no new part after N seconds (the card covers what is done; rerun to continue)",
    )
    p.add_argument("--max-faces", type=int, default=None, help="skip source parts with more faces than this")
    p.add_argument(
        "--shapes",
        default="plate,bracket,housing",
        help="procedural kinds to draw the --procedural parts from: plate, bracket, housing, shaft, flange, "
        "rounded, sheet, bar, all (the first six) or thin (sheet and bar), comma-separated "
        "(default plate,bracket,housing)",
    )
    p.add_argument("--part-timeout", type=float, default=600.0, help="seconds allowed per source part")
    return p


def run(args: argparse.Namespace) -> int:
    if args.corpus is None and args.procedural == 0:
        raise BadInputError("give --corpus DIR and/or --procedural N")
    # imported when the command runs: help and start-up load nothing (tests/cli/test_startup.py)
    from brepmatch.locking import output_lock

    with output_lock(args.out, "generate"):
        # imported when the command runs: help and start-up load nothing (tests/cli/test_startup.py)
        from brepmatch.synthesis.dataset import generate

        card = generate(
            args.corpus,
            args.out,
            recipe=args.recipe,
            variations=_range(args.variations),
            seed=args.seed,
            workers=args.workers,
            limit=args.limit,
            procedural_count=args.procedural,
            part_timeout=args.part_timeout,
            progress=not args.quiet,
            every=args.every,
            splits=tuple(x for x in args.splits.split(",") if x) if args.splits is not None else None,
            time_limit=args.time_limit,
            max_faces=args.max_faces,
            cluster=args.cluster,
            shapes=_shapes(args.shapes),
            limits=args.limits,
        )
    if not args.quiet:
        print(
            f"{card['pairs']} pairs from {card['parts']['used']} parts ({card['parts']['skipped']} skipped, "
            f"{card['rejected_total']} variations rejected) -> {args.out}"
        )
        print("  splits: " + ", ".join(f"{k} {v}" for k, v in card["split_pairs"].items()))
        print(
            "  share of updated entities with a true match: "
            + ", ".join(f"{k} {100 * v:.1f}%" for k, v in card["share_with_true_match"].items())
        )
        print(
            "  share of true matches exact matching finds: "
            + ", ".join(f"{k} {100 * v:.1f}%" for k, v in card["share_of_truth_found_by_exact"].items())
        )
    return 0


def _shapes(text: str) -> tuple[str, ...]:
    """The names of ``--shapes``, ``all`` and ``thin`` expanded (each name once, in order)."""
    # imported when the command runs: help and start-up load nothing (tests/cli/test_startup.py)
    from brepmatch.synthesis.procedural import ALL_SHAPES, THIN_SHAPES

    groups = {"all": ALL_SHAPES, "thin": THIN_SHAPES}
    names = [y for x in text.split(",") if x for y in groups.get(x, (x,))]
    return tuple(dict.fromkeys(names))
