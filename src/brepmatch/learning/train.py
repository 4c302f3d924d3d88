"""``brepmatch train DATASET``: fit the matcher on a generated dataset's train split.

Each step takes one pair and conditions on a random subset of its true matches (half the
time 50 %, otherwise a fraction drawn from [0, 0.9], plus a few wrong priors a third of the
time, so the model copes with its own mistakes); the remaining entities' candidate pairs are
scored with binary cross-entropy, negatives weighted 2. Validation uses fixed 50 % priors on
the val split; the best checkpoint by validation loss is kept. The learning rate decays along
a cosine to 5 % over the planned epochs. Pairs are cached as
safetensors tensors (``DATASET/.cache``) so epochs never re-read STEP files; training resumes
from its last epoch.
"""

from __future__ import annotations

import csv
import json
import multiprocessing as mp
import time
from pathlib import Path

import numpy as np
import torch

from brepmatch.errors import BadInputError
from brepmatch.learning.candidates import candidates
from brepmatch.learning.inputs import PairTensors, input_dims, load_pair, pair_tensors, save_pair
from brepmatch.learning.model import KINDS, MatchModel

DEFAULT_CONFIG = {"kind": "model", "hidden": 64, "face_layers": 2, "gat_layers": 4, "heads": 8,
                  "neg_weight": 2.0, "lr": 1e-3, "condition": True, "contrastive": False,
                  "prior_frac": None, "wrong_priors": None, "shift": True}
CLR_CONFIG = {**DEFAULT_CONFIG, "kind": "clr", "contrastive": True, "condition": False}


def _cache_one(args) -> str | None:
    pair_dir, cache = args
    from brepmatch.loading.part import load
    from brepmatch.matching.result import read_json

    out = cache / f"{pair_dir.name}.safetensors"
    if out.exists():
        return None
    try:
        a = load(pair_dir / "original.step", isolate=False)
        b = load(pair_dir / "updated.step", isolate=False)
        truth, _ = read_json(pair_dir / "truth.json", counts=(a.counts(), b.counts()))
        save_pair(pair_tensors(a, b, truth), out)
    except BadInputError as exc:
        return f"{pair_dir.name}: {exc}"
    return None


def build_cache(dataset: Path, ids: list[str], workers: int, progress: bool) -> list[Path]:
    """Cache every listed pair (skipping cached ones); returns the cache files."""
    from tqdm import tqdm

    cache = dataset / ".cache"
    cache.mkdir(exist_ok=True)
    jobs = [(dataset / "pairs" / i, cache) for i in ids if not (cache / f"{i}.safetensors").exists()]
    if jobs:
        ctx = mp.get_context("fork")
        with ctx.Pool(max(1, workers)) as pool:
            for msg in tqdm(pool.imap_unordered(_cache_one, jobs), total=len(jobs), disable=not progress,
                            desc="cache", unit="pair"):
                if msg:
                    tqdm.write(f"skipped {msg}")
    return [cache / f"{i}.safetensors" for i in ids if (cache / f"{i}.safetensors").exists()]


def sample_prior(truth: dict[str, torch.Tensor], counts_a: dict, counts_b: dict, rng: np.random.Generator,
                 frac: float | None = None, wrong: bool | None = None) -> dict[str, torch.Tensor]:
    """A random subset of the true matches (fraction ``frac``), optionally with wrong pairs."""
    if frac is None:
        frac = 0.5 if rng.random() < 0.5 else float(rng.uniform(0.0, 0.9))
    if wrong is None:
        wrong = rng.random() < 0.33
    out = {}
    for k in KINDS:
        t = truth[k]
        n = int(round(frac * t.shape[0]))
        pick = torch.as_tensor(rng.permutation(t.shape[0])[:n], dtype=torch.int64)
        p = t[pick]
        if wrong and t.shape[0] > 4:
            nw = max(1, int(0.05 * t.shape[0]))
            used_a, used_b = set(p[:, 0].tolist()), set(p[:, 1].tolist())
            extra = []
            for _ in range(nw):
                i, j = int(rng.integers(counts_a[k])), int(rng.integers(counts_b[k]))
                if i not in used_a and j not in used_b:
                    extra.append((i, j))
                    used_a.add(i)
                    used_b.add(j)
            if extra:
                p = torch.cat([p, torch.tensor(extra, dtype=torch.int64)])
        out[k] = p
    return out


def pair_loss(model: MatchModel, pair: PairTensors, prior: dict[str, torch.Tensor], neg_weight: float):
    """Weighted BCE over candidate pairs of the entities the prior leaves free (true pairs are
    always included, so the model sees every positive)."""
    enc = model.encode(pair)
    za, zb = model.condition(enc, prior)
    shifts = model.shifts(pair, prior)
    ha, hb = enc[0], enc[1]
    losses, stats = [], {}
    for k in KINDS:
        na, nb = pair.a.counts()[k], pair.b.counts()[k]
        if na == 0 or nb == 0:
            continue
        taken_a = torch.zeros(na, dtype=torch.bool)
        taken_b = torch.zeros(nb, dtype=torch.bool)
        if prior[k].shape[0]:
            taken_a[prior[k][:, 0]] = True
            taken_b[prior[k][:, 1]] = True
        c = candidates(pair.a.pos[k], pair.b.pos[k], ha[k].detach(), hb[k].detach())
        t = pair.truth[k]
        tfree = t[~taken_a[t[:, 0]] & ~taken_b[t[:, 1]]] if t.shape[0] else t
        c = torch.unique(torch.cat([c, tfree]), dim=0)
        c = c[~taken_a[c[:, 0]] & ~taken_b[c[:, 1]]]
        if c.shape[0] == 0:
            continue
        key = c[:, 0] * nb + c[:, 1]
        pos_key = tfree[:, 0] * nb + tfree[:, 1]
        y = torch.isin(key, pos_key).float()
        logit = model.score(k, za, zb, pair, c[:, 0], c[:, 1], shifts)
        w = torch.where(y > 0, torch.ones_like(y), torch.full_like(y, neg_weight))
        losses.append(torch.nn.functional.binary_cross_entropy_with_logits(logit, y, weight=w))
        stats[k] = (int(y.sum()), int(c.shape[0]))
    if not losses:
        return None, stats
    return torch.stack(losses).mean(), stats


def train(dataset: str, out: str, epochs: int = 12, workers: int = 2, progress: bool = True,
          config: dict | None = None, max_pairs: int | None = None, time_limit: float | None = None,
          seed: int = 0) -> dict:
    """Train (or resume) and write the best model to ``out``; returns the training card."""
    from tqdm import tqdm

    from brepmatch.learning.weights import save_model

    root = Path(dataset)
    splits_file = root / "splits.json"
    if not splits_file.exists():
        raise BadInputError("not a dataset (no splits.json)", dataset)
    splits = json.loads(splits_file.read_text())
    train_ids, val_ids = splits["train"][:max_pairs], splits["val"][: max(1, (max_pairs or 10**9) // 8)]
    if not train_ids:
        raise BadInputError("the train split is empty", dataset)
    torch.manual_seed(seed)
    torch.set_num_threads(max(1, workers))
    files = build_cache(root, train_ids + val_ids, workers, progress)
    fset = {f.stem: f for f in files}
    tr = [fset[i] for i in train_ids if i in fset]
    va = [fset[i] for i in val_ids if i in fset]
    cfg = {**DEFAULT_CONFIG, **(config or {}), "dims": input_dims()}
    model = MatchModel(cfg)
    opt = torch.optim.AdamW(model.parameters(), lr=cfg["lr"], weight_decay=1e-4)
    outp = Path(out)
    state_dir = outp.with_suffix(".training")
    state_dir.mkdir(parents=True, exist_ok=True)
    log_path = state_dir / "log.csv"
    start_epoch, best = 0, float("inf")
    resume = state_dir / "last.safetensors"
    if resume.exists() and (state_dir / "state.json").exists():
        from safetensors.torch import load_file

        st = json.loads((state_dir / "state.json").read_text())
        if st.get("config") == cfg:
            model.load_state_dict(load_file(str(resume)))
            start_epoch, best = st["epoch"], st["best"]
    pairs_tr = [load_pair(f) for f in tr]
    pairs_va = [load_pair(f) for f in va]
    t_start = time.perf_counter()
    rng = np.random.default_rng(seed + start_epoch)
    card = {}
    total_steps = max(1, epochs * len(pairs_tr))
    for epoch in range(start_epoch, epochs):
        model.train()
        order = rng.permutation(len(pairs_tr))
        total, n = 0.0, 0
        bar = tqdm(order, disable=not progress, desc=f"epoch {epoch + 1}/{epochs}", unit="pair")
        for step, idx in enumerate(bar, start=epoch * len(pairs_tr)):
            for group in opt.param_groups:  # cosine decay to 5 % of the rate over the run
                group["lr"] = cfg["lr"] * (0.05 + 0.95 * 0.5 * (1 + np.cos(np.pi * step / total_steps)))
            loss = step_loss(model, pairs_tr[idx], rng, cfg)
            if loss is None:
                continue
            opt.zero_grad()
            loss.backward()
            torch.nn.utils.clip_grad_norm_(model.parameters(), 1.0)
            opt.step()
            total += float(loss.detach())
            n += 1
            if n % 20 == 0:
                bar.set_postfix(loss=f"{total / n:.4f}")
        val = validate(model, pairs_va, cfg)
        elapsed = time.perf_counter() - t_start
        new_log = not log_path.exists()
        with open(log_path, "a", newline="") as fh:
            w = csv.writer(fh)
            if new_log:
                w.writerow(["epoch", "train_loss", "val_loss", "seconds"])
            w.writerow([epoch + 1, f"{total / max(n, 1):.5f}", f"{val:.5f}", f"{elapsed:.1f}"])
        card = {"dataset": str(root), "train_pairs": len(pairs_tr), "val_pairs": len(pairs_va), "epochs": epoch + 1,
                "val_loss": val, "best_val_loss": min(best, val), "seconds": round(elapsed, 1)}
        if val < best:
            best = val
            save_model(model, outp, {**card, "dataset_card": _card(root)})
        from safetensors.torch import save_file

        save_file({k: v.contiguous() for k, v in model.state_dict().items()}, str(resume))
        (state_dir / "state.json").write_text(json.dumps({"epoch": epoch + 1, "best": best, "config": cfg}))
        if progress:
            tqdm.write(f"epoch {epoch + 1}: train {total / max(n, 1):.4f}  val {val:.4f}  ({elapsed:.0f} s)")
        if time_limit and elapsed > time_limit:
            break
    return card


def step_loss(model: MatchModel, p: PairTensors, rng: np.random.Generator, cfg: dict, fixed: bool = False):
    """The training loss of one pair: contrastive for a CLR model, else prior-conditioned BCE
    (``fixed``: the validation prior, 50 % of the true matches and no wrong ones)."""
    if cfg.get("contrastive"):
        from brepmatch.learning.clr import contrastive_loss

        return contrastive_loss(model, p)
    prior = sample_prior(p.truth, p.a.counts(), p.b.counts(), rng, frac=cfg.get("prior_frac") or (0.5 if fixed else None),
                         wrong=False if fixed else cfg.get("wrong_priors"))
    return pair_loss(model, p, prior, cfg["neg_weight"])[0]


@torch.no_grad()
def validate(model: MatchModel, pairs: list[PairTensors], cfg: dict) -> float:
    model.eval()
    vals = []
    for k, p in enumerate(pairs):
        loss = step_loss(model, p, np.random.default_rng(1000 + k), cfg, fixed=True)
        if loss is not None:
            vals.append(float(loss))
    return float(np.mean(vals)) if vals else float("nan")


def _card(root: Path) -> dict:
    f = root / "dataset.json"
    return json.loads(f.read_text()) if f.exists() else {}
