"""``brepmatch generate-bodies --from DATASET --out DIR [--split test] [--pairs N]``."""

from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    import argparse

    from brepmatch.cli.types import Subparsers


def add_parser(sub: Subparsers) -> argparse.ArgumentParser:
    p = sub.add_parser(
        "generate-bodies",
        help="compose multi-body pairs with ground truth from a dataset's single-body pairs",
        description="Compose pairs of 3-7 bodies (edited, unchanged, moved on its own, removed, added, "
        "placed twice) from one split of a dataset made by 'generate', each from another source part, "
        "and write them twice: DIR/assembly (STEP assemblies, named products and instances) and "
        "DIR/multisolid (plain multi-solid STEP). Both are datasets 'evaluate' reads. Resumable.",
    )
    p.add_argument("--from", dest="dataset", required=True, help="a dataset made by 'generate' (its pairs and splits)")
    p.add_argument("--out", required=True, help="folder to write the two datasets in (or resume)")
    p.add_argument("--split", default="test", help="the split whose pairs are composed (default test)")
    p.add_argument("--pairs", type=int, default=40, help="pairs to compose (default 40)")
    p.add_argument("--seed", type=int, default=0, help="random seed of the roles and placements (default 0)")
    p.add_argument(
        "--edited-moved",
        action="store_true",
        help="give every pair a body both edited and moved on its own as well (another dataset: "
        "the draws of the other roles change too)",
    )
    return p


def run(args: argparse.Namespace) -> int:
    # imported when the command runs: help and start-up load nothing (tests/cli/test_startup.py)
    from brepmatch.errors import BadInputError
    from brepmatch.locking import output_lock
    from brepmatch.synthesis.bodies import compose

    if args.pairs < 1:
        raise BadInputError(f"--pairs must be at least 1, got {args.pairs}")
    with output_lock(args.out, "generate-bodies"):
        done = compose(
            args.dataset,
            args.out,
            args.split,
            args.pairs,
            args.seed,
            progress=not args.quiet,
            edited_moved=args.edited_moved,
        )
    if not args.quiet:
        print("wrote " + ", ".join(f"{n} pairs to {args.out}/{e}" for e, n in done.items()))
    return 0
