"""``brepmatch import-xt-pairs DIR --out DATASET``: released XT pairs as a test dataset."""

from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    import argparse

    from brepmatch.cli.types import Subparsers


def add_parser(sub: Subparsers) -> argparse.ArgumentParser:
    p = sub.add_parser(
        "import-xt-pairs",
        help="import XT variation pairs with BTI/ExportId truth as a dataset",
        description="Turn a folder in the released layout (BrepsWithReference/*.x_t, "
        "Matches/*.json) into the dataset layout (docs/datasets.md): STEP copies of both parts and "
        "truth.json from the id correspondences. Every pair goes to the test split.",
    )
    p.add_argument("dir", help="folder with BrepsWithReference/ and Matches/")
    p.add_argument("--out", required=True, help="dataset folder to write")
    p.add_argument(
        "--all-pairs",
        action="store_true",
        help="also pair every two variations Vi, Vj of a model (truth composed through V0): "
        "6 pairs per model instead of 3",
    )
    return p


def run(args: argparse.Namespace) -> int:
    # imported when the command runs: help and start-up load nothing (tests/cli/test_startup.py)
    from brepmatch.synthesis.xt_import import import_pairs

    card = import_pairs(args.dir, args.out, progress=not args.quiet, all_pairs=args.all_pairs, limits=args.limits)
    if not args.quiet:
        print(f"{card['pairs']} of {card['pairs_listed']} pairs imported -> {args.out}")
        for f in card["failed"]:
            print(f"  not converted: {f['pair']}: {f['reason']}")
    return 0
