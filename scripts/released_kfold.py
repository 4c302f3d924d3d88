"""Train with the released Onshape pairs, k-fold by source model (issue 16, item 4).

    python scripts/released_kfold.py [--folds 4] [--epochs 2] [--repeat 4] [--out runs/kfold] \
        [--recipe ft3a|ft7|ft8] [--lr LR] [--keep best|last]

The released pairs (``data/xt-all``: every Vi↔Vj of 16 source models, ``data/xt-onshape``: their
V0→Vk) are split by source model into ``--folds`` folds (model i → fold i mod k, models sorted by
id). For each fold, the shipped model is fine-tuned on the ft3a recipe (``data/direct3`` with
``direct2:train`` and ``complete:train`` twice; its validation loss on ``direct3`` val picks the
epoch) plus every pair of the other folds' models, ``--repeat`` times; it is then evaluated at
threshold 0.7 on the held-out models' V0→Vk pairs and all their pairs. No released pair of a
fold's own models is trained on or chooses anything for that fold, so the pooled figures are a
held-out estimate. ``--recipe ft7`` fine-tunes on the shipped ft7's recipe instead (``data/across``
with ``direct3:train`` once and ``complete:train`` three times, negatives weighted 3, lr 3e-4
unless ``--lr`` says otherwise; ``across`` val loss picks the epoch); ``--recipe ft8`` on ft8's
(``data/grow`` with ``across:train``, ``direct3:train`` and ``complete:train`` three times). ``--keep last`` keeps the
last epoch instead of the one with the lowest val loss (a fixed recipe, nothing chosen on val).
``--all`` then trains the same recipe on every released model (the model to ship if it passes the validation rule of
``docs/released-pairs.md``; it has no held-out released figures of its own).

Resumable: a fold whose model or metrics exist is not redone. Prints per fold and pooled correct /
wrong %, and the shipped model's on the same pairs.
"""

from __future__ import annotations

import argparse
import csv
import json
import os
import re
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SHIPPED = ROOT / "src" / "brepmatch" / "learning" / "weights" / "model.safetensors"
KINDS = ("faces", "edges", "vertices")
#: fine-tuning recipes: (dataset, mixed-in splits, training config) of the shipped models
RECIPES = {
    "ft3a": ("data/direct3", ["data/direct2:train"] + ["data/complete:train"] * 2, {"seed_priors": 0.5, "lr": 2e-4}),
    "ft7": (
        "data/across",
        ["data/direct3:train"] + ["data/complete:train"] * 3,
        {"seed_priors": 0.5, "lr": 3e-4, "neg_weight": 3.0},
    ),
    "ft8": (
        "data/grow",
        ["data/across:train", "data/direct3:train"] + ["data/complete:train"] * 3,
        {"seed_priors": 0.5, "lr": 3e-4, "neg_weight": 3.0},
    ),
}


def model_of(pair: str) -> str:
    """The source model of a released pair (its name without the trailing version digits)."""
    return re.sub(r"V\d\d$", "", pair)


def _dataset(root: Path, source: Path, pairs: list[str], split: str, cache: Path | None = None) -> Path:
    """A dataset folder of symlinks to ``source``'s pairs, all in ``split``."""
    (root / "pairs").mkdir(parents=True, exist_ok=True)
    for p in pairs:
        link = root / "pairs" / p
        if not link.exists():
            link.symlink_to((source / "pairs" / p).resolve())
    splits = {"train": [], "val": [], "test": []}
    splits[split] = sorted(pairs)
    (root / "splits.json").write_text(json.dumps(splits, indent=1) + "\n")
    if cache is not None and not (root / ".cache").exists():
        cache.mkdir(parents=True, exist_ok=True)
        (root / ".cache").symlink_to(cache.resolve())  # a pair's tensors do not depend on the fold
    return root


def _run(argv: list[str], env: dict[str, str] | None = None) -> None:
    print("+", " ".join(argv), flush=True)
    subprocess.run(argv, check=True, cwd=ROOT, env={**os.environ, **(env or {})})


def train(out: Path, mix_released: Path | None, args: argparse.Namespace) -> Path:
    model, done = out / "model.safetensors", out / "trained"
    if done.exists():  # (the model file appears at the start: training resumes from its own folder)
        return model
    data, mixes, cfg = RECIPES[args.recipe]
    cfg = json.dumps({**cfg, "lr": args.lr or cfg["lr"]})
    argv = [sys.executable, "-m", "brepmatch.cli.main", "train", data, "--out", str(model)]
    argv += ["--init", str(SHIPPED), "--epochs", str(args.epochs), "--workers", "2", "--config", cfg, "--quiet"]
    argv += [x for m in mixes for x in ("--mix", m)] + ["--keep", args.keep]
    if mix_released is not None:
        argv += ["--mix", f"{mix_released}:train"] * args.repeat
    _run(argv)
    done.write_text("")
    return model


def evaluate(model: Path, dataset: Path, out: Path) -> Path:
    metrics = out / "metrics.csv"
    if not metrics.exists():
        argv = [sys.executable, "-m", "brepmatch.cli.main", "evaluate", str(dataset), "--split", "test"]
        argv += ["--methods", "model", "--thresholds", "0.7", "--workers", "2", "--out", str(out), "--quiet"]
        _run(argv, {"BREPMATCH_MODEL": str(model)})
    return metrics


def counts(metrics: Path) -> dict[str, tuple[float, float, int]]:
    """Per kind, (correct, wrong, entities) counts from a metrics.csv."""
    out = {}
    for row in csv.DictReader(metrics.open()):
        n = int(row["entities"])
        ok = float(row["true_positive"]) + float(row["true_negative"])
        bad = float(row["incorrect"]) + float(row["false_positive"])
        out[row["entity"]] = (ok * n, bad * n, n)
    return out


def _line(label: str, c: dict[str, list[float]]) -> str:
    ok = "/".join(f"{100 * c[k][0] / max(c[k][2], 1):.1f}" for k in KINDS)
    bad = "/".join(f"{100 * c[k][1] / max(c[k][2], 1):.1f}" for k in KINDS)
    return f"{label:<40} {ok:>18}  {bad:>14}"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--folds", type=int, default=4)
    ap.add_argument("--epochs", type=int, default=2)
    ap.add_argument("--repeat", type=int, default=4, help="times the released training pairs are mixed in")
    ap.add_argument("--lr", type=float, default=None, help="peak learning rate (default: the recipe's)")
    ap.add_argument("--recipe", choices=sorted(RECIPES), default="ft3a")
    ap.add_argument("--keep", choices=("best", "last"), default="best", help="which epoch the fine-tune keeps")
    ap.add_argument("--out", default="runs/kfold")
    ap.add_argument("--all", action="store_true", help="also train on every released model (to ship)")
    args = ap.parse_args()
    out = ROOT / args.out
    every, v0k = ROOT / "data" / "xt-all", ROOT / "data" / "xt-onshape"
    names = json.loads((every / "splits.json").read_text())["test"]
    firsts = json.loads((v0k / "splits.json").read_text())["test"]
    models = sorted({model_of(p) for p in names})
    fold = {m: i % args.folds for i, m in enumerate(models)}
    cache = out / "cache"
    pooled = {who: {s: {k: [0.0, 0.0, 0] for k in KINDS} for s in ("V0k", "all")} for who in ("fine-tuned", "shipped")}
    print(f"{len(models)} source models, {len(names)} pairs, {args.folds} folds")
    for f in range(args.folds):
        held = {m for m in models if fold[m] == f}
        base = out / f"f{f}"
        tr = _dataset(base / "train", every, [p for p in names if model_of(p) not in held], "train", cache)
        sets = {
            "V0k": _dataset(base / "held-v0k", v0k, [p for p in firsts if model_of(p) in held], "test"),
            "all": _dataset(base / "held-all", every, [p for p in names if model_of(p) in held], "test"),
        }
        model = train(base, tr, args)
        for s, ds in sets.items():
            for who, m in (("fine-tuned", model), ("shipped", SHIPPED)):
                c = counts(evaluate(m, ds, base / f"eval-{who}-{s}"))
                for k in KINDS:
                    for i in range(3):
                        pooled[who][s][k][i] += c[k][i]
                print(_line(f"fold {f} {who} {s}", {k: list(c[k]) for k in KINDS}), flush=True)
    print(f"\npooled over {args.folds} folds (held out by model), correct % and wrong %, faces/edges/vertices")
    for s in ("V0k", "all"):
        for who in ("shipped", "fine-tuned"):
            print(_line(f"{who} {s}", pooled[who][s]))
    if args.all:
        tr = _dataset(out / "all" / "train", every, names, "train", cache)
        print("trained on every released model:", train(out / "all", tr, args))


if __name__ == "__main__":
    main()
