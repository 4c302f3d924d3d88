"""``brepmatch train DATASET``: fit the learned matcher (or the contrastive baseline)."""

from __future__ import annotations

import json
from pathlib import Path
from typing import TYPE_CHECKING

from brepmatch.errors import BadInputError

if TYPE_CHECKING:
    import argparse

    from brepmatch.cli.types import Subparsers


def add_parser(sub: Subparsers) -> argparse.ArgumentParser:
    p = sub.add_parser(
        "train",
        help="train the learned matcher on a generated dataset",
        description="Train on the dataset's train split, validate on val, keep the best "
        "checkpoint; resumable (rerun the same command to continue).",
    )
    p.add_argument("dataset", help="a dataset made by 'generate' (its train and val splits)")
    p.add_argument("--out", default="model.safetensors", help="the weights file to write (default model.safetensors)")
    p.add_argument("--epochs", type=int, default=12, help="passes over the training pairs (default 12)")
    p.add_argument("--workers", type=int, default=2, help="processes for caching, threads for training")
    p.add_argument("--clr", action="store_true", help="train the contrastive (CLR) baseline instead")
    p.add_argument("--max-pairs", type=int, default=None, help="use at most N training pairs")
    p.add_argument("--time-limit", type=float, default=None, help="stop after the epoch that passes N seconds")
    p.add_argument("--config", default=None, help="JSON overrides, e.g. '{\"neg_weight\": 1.0}'")
    p.add_argument("--seed", type=int, default=0, help="random seed of the weights and pair order (default 0)")
    p.add_argument(
        "--init",
        default=None,
        metavar="MODEL",
        help="start from this model file's weights (fine-tuning; same network required)",
    )
    p.add_argument(
        "--mix",
        action="append",
        default=[],
        metavar="DATASET[:SPLIT[:N]]",
        help="also train on this dataset's split (default train), at most N pairs; repeatable",
    )
    p.add_argument(
        "--keep",
        choices=("best", "last"),
        default="best",
        help="write the epoch with the lowest val loss (default; fine-tuning then never returns worse on val "
        "than its start) or every epoch's weights (a fixed recipe that val does not choose)",
    )
    p.add_argument(
        "--reencode",
        default=None,
        metavar="ENC=SHARE[,...]",
        help="also train on re-encoded copies of this share of the training pairs' updated parts: "
        "bspline (NURBS-converted), split (closed faces cut in two), turned (turned, moved and registered back); "
        "e.g. bspline=0.2,split=0.1",
    )
    return p


def parse_reencode(spec: str | None) -> dict[str, float]:
    """``ENC=SHARE[,...]`` as {encoding: share}; refuses unknown encodings and shares outside [0, 1]."""
    # imported when the command runs: help and start-up load nothing (tests/cli/test_startup.py)
    from brepmatch.learning.reencode import ENCODINGS

    out: dict[str, float] = {}
    for item in (spec or "").split(","):
        if not item.strip():
            continue
        name, _, share = item.partition("=")
        try:
            value = float(share)
        except ValueError:
            raise BadInputError(f"--reencode takes ENC=SHARE, got {item!r}") from None
        if name.strip() not in ENCODINGS or not 0.0 <= value <= 1.0:
            raise BadInputError(f"--reencode: {item!r} (encodings {', '.join(ENCODINGS)}; shares 0 to 1)")
        out[name.strip()] = value
    return out


def run(args: argparse.Namespace) -> int:
    # imported when the command runs: help and start-up load nothing (tests/cli/test_startup.py)
    from brepmatch.extras import need

    need("train", "train")
    # imported when the command runs: help and start-up load nothing (tests/cli/test_startup.py)
    from brepmatch.learning.train import CLR_CONFIG, DEFAULT_CONFIG, Mix, TrainConfig, train

    try:
        extra = json.loads(args.config) if args.config else {}
    except json.JSONDecodeError as exc:
        raise BadInputError(f"--config is not JSON ({exc})") from None
    base = CLR_CONFIG if args.clr else DEFAULT_CONFIG
    TrainConfig.of({**base, **extra})  # unknown keys: one line, exit 2
    reencode = parse_reencode(args.reencode)

    # imported when the command runs: help and start-up load nothing (tests/cli/test_startup.py)
    from brepmatch.locking import output_lock

    with output_lock(Path(args.out).with_suffix(".training"), "train"):  # the run folder beside the model
        card = train(
            args.dataset,
            args.out,
            epochs=args.epochs,
            workers=args.workers,
            progress=not args.quiet,
            config={**base, **extra},
            max_pairs=args.max_pairs,
            time_limit=args.time_limit,
            seed=args.seed,
            init=args.init,
            mix=[Mix.parse(m) for m in args.mix],
            reencode=reencode,
            keep=args.keep,
        )
    if not args.quiet:
        print(
            f"best val loss {card.get('best_val_loss', float('nan')):.4f} after {card.get('epochs')} epochs "
            f"({card.get('seconds')} s, {card.get('train_pairs')} train pairs) -> {args.out}"
        )
    return 0
