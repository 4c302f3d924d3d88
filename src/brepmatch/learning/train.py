"""``brepmatch train DATASET``: fit the matcher on a generated dataset's train split.

Each step takes one pair and conditions on a random subset of its true matches (half the
time 50 %, otherwise a fraction drawn from [0, 0.9], plus a few wrong priors a third of the
time, so the model copes with its own mistakes); the remaining entities' candidate pairs are
scored with binary cross-entropy, negatives weighted 2. Validation uses fixed 50 % priors on
the val split; the best checkpoint by validation loss is kept. The learning rate decays along
a cosine to 5 % over the planned epochs. With ``seed_priors`` a share of the steps starts
from the matches inference starts from (exact + translated seeds, cached with the pair) plus
some of the true matches they leave free, as inference sees a pair a few rounds in.
``init`` fine-tunes an existing model (its validation loss is the one to beat). Pairs are cached as
safetensors tensors (``DATASET/.cache``) so epochs never re-read STEP files; training resumes
from its last epoch.
"""

from __future__ import annotations

import csv
import json
import multiprocessing as mp
import time
import zlib
from dataclasses import asdict, dataclass, fields
from pathlib import Path
from typing import Any, Literal

import numpy as np
import torch
from safetensors.torch import load_file, save_file
from tqdm import tqdm

from brepmatch.errors import BadInputError
from brepmatch.inference.candidates import candidates
from brepmatch.learning.clr import contrastive_loss
from brepmatch.learning.inputs import PairTensors, cache_is_current, input_dims, load_pair, pair_tensors, save_pair
from brepmatch.learning.model import MatchModel
from brepmatch.learning.reencode import reencoded
from brepmatch.learning.weights import load_model, save_model
from brepmatch.loading.part import load
from brepmatch.matching.result import read_for_parts
from brepmatch.matching.seeds import model_seeds
from brepmatch.vocabulary import KINDS


@dataclass(frozen=True)
class TrainConfig:
    """The network and training settings (``train --config`` overrides them by name); stored
    with the model as a plain dict beside the input widths (``dims``)."""

    network: str = "model"  # "model" (the paper's) or "clr" (the contrastive baseline)
    hidden: int = 64
    face_layers: int = 2
    gat_layers: int = 4
    heads: int = 8
    neg_weight: float = 2.0  # weight of the negative pairs in the loss
    lr: float = 1e-3  # peak learning rate (cosine decay to 5 % of it)
    condition: bool = True  # the conditioner sees the current matches
    contrastive: bool = False  # the CLR baseline's loss
    prior_frac: float | None = None  # share of true matches given as the prior (None: drawn)
    wrong_priors: float | None = None  # share of wrong pairs mixed into the prior
    shift: bool = True  # the scorer reads neighbour-shift agreement
    seed_priors: float = 0.0  # share of steps whose prior starts from inference's seeds
    hold: float = 0.0  # weight of holding the --init model's scores on the replayed (--mix) pairs

    @classmethod
    def of(cls, config: dict[Any, Any]) -> TrainConfig:
        """The settings of a stored or given config dict (``dims`` aside; unknown keys refused)."""
        known = {f.name for f in fields(cls)}
        if "kind" in config and "network" not in config:  # the name before the rename
            config = {("network" if k == "kind" else k): v for k, v in config.items()}
        unknown = sorted(set(config) - known - {"dims"})
        if unknown:
            raise BadInputError(f"unknown config keys: {', '.join(unknown)}")
        return cls(**{k: v for k, v in config.items() if k in known})


DEFAULT_CONFIG = asdict(TrainConfig())
#: a cached pair with an input (in its pair's frame; generated pairs stay under 50) larger than this
#: is refused: one broken face gave 2e12 and a loss of 1e7 for the epoch
MAX_INPUT = 1e4
#: the config keys that fix the network's shape (a model to fine-tune must agree on them)
NETWORK_KEYS = ("network", "hidden", "face_layers", "gat_layers", "heads", "condition", "contrastive", "shift", "dims")
CLR_CONFIG = asdict(TrainConfig(network="clr", contrastive=True, condition=False))


def _cache_one(args: Any) -> tuple[str, str | None]:
    """Cache one pair, as generated or re-encoded (``encoding``: :mod:`.reencode`); returns
    its cache name and an error message (None when cached)."""
    pair_dir, cache, encoding = args
    name = pair_dir.name + (f"~{encoding}" if encoding else "")
    try:
        a = load(pair_dir / "original.step", isolate=False, workers=1)
        b = load(pair_dir / "updated.step", isolate=False, workers=1)
        truth, raw, _ = read_for_parts(pair_dir / "truth.json", a, b)
        if encoding:
            got = reencoded(a, b, truth, raw, encoding, zlib.crc32(name.encode()))
            if got is None:
                return name, f"{name}: the {encoding} re-encoding could not be made or carried over"
            a, b, truth, raw = got.original, got.updated, got.truth, got.raw
        pair = pair_tensors(a, b, truth, seeds=model_seeds(a, b), raw=raw)
        worst = _largest_input(pair)
        if worst >= MAX_INPUT:
            return name, f"{name}: inputs out of range ({worst:.3g}; a broken face?)"
        save_pair(pair, cache / f"{name}.safetensors")
    except BadInputError as exc:
        return name, f"{name}: {exc}"
    return name, None


def _largest_input(pair: PairTensors) -> float:
    """The largest magnitude among both parts' float inputs (inf where one is not finite)."""
    values = [v for part in (pair.a, pair.b) for v in part.to_dict("").values() if v.is_floating_point() and v.numel()]
    return max((float(v.abs().max()) if bool(torch.isfinite(v).all()) else float("inf") for v in values), default=0.0)


def reencoded_ids(ids: list[str], shares: dict[str, float]) -> list[str]:
    """The cache names of the re-encoded copies to add: pair ``i`` gets encoding ``e`` when a
    hash of both falls below ``shares[e]`` (a fixed draw: the same pairs every run)."""
    return [f"{i}~{e}" for i in ids for e, share in shares.items() if zlib.crc32(f"{i}:{e}".encode()) / 2**32 < share]


def build_cache(dataset: Path, ids: list[str], workers: int, progress: bool) -> list[Path]:
    """Cache every listed pair (``NAME`` or ``NAME~ENCODING`` for a re-encoded copy, skipping
    those cached by this version); returns the cache files."""

    cache = dataset / ".cache"
    cache.mkdir(exist_ok=True)
    ready = {i for i in ids if cache_is_current(cache / f"{i}.safetensors")}
    jobs = [(dataset / "pairs" / i.split("~")[0], cache, i.partition("~")[2] or None) for i in ids if i not in ready]
    if jobs:
        ctx = mp.get_context("fork")
        with ctx.Pool(max(1, workers)) as pool:
            for name, msg in tqdm(
                pool.imap_unordered(_cache_one, jobs), total=len(jobs), disable=not progress, desc="cache", unit="pair"
            ):
                if msg:
                    tqdm.write(f"skipped {msg}")
                else:
                    ready.add(name)
    return [cache / f"{i}.safetensors" for i in ids if i in ready]


def sample_prior(
    truth: dict[str, torch.Tensor],
    counts_a: dict[Any, Any],
    counts_b: dict[Any, Any],
    rng: np.random.Generator,
    frac: float | None = None,
    wrong: bool | float | None = None,
    seeds: dict[str, torch.Tensor] | None = None,
) -> dict[str, torch.Tensor]:
    """A random subset of the true matches (fraction ``frac``), optionally with wrong pairs.

    With ``seeds`` (the matches inference starts from), the prior is those seeds plus the
    fraction ``frac`` of the true matches they leave free, as inference sees it a few rounds in."""
    if frac is None:
        frac = 0.5 if rng.random() < 0.5 else float(rng.uniform(0.0, 0.9))
    if wrong is None:
        wrong = rng.random() < 0.33
    out: dict[str, torch.Tensor] = {}
    for k in KINDS:
        t = truth[k]
        base = seeds[k] if seeds is not None else t[:0]
        if base.shape[0] and t.shape[0]:  # only the true pairs that touch no seed
            taken_a = torch.zeros(counts_a[k], dtype=torch.bool)
            taken_b = torch.zeros(counts_b[k], dtype=torch.bool)
            taken_a[base[:, 0]] = True
            taken_b[base[:, 1]] = True
            t = t[~taken_a[t[:, 0]] & ~taken_b[t[:, 1]]]
        n = int(round(frac * t.shape[0]))
        pick = torch.as_tensor(rng.permutation(t.shape[0])[:n], dtype=torch.int64)
        p = torch.cat([base, t[pick]])
        if wrong and truth[k].shape[0] > 4:
            nw = max(1, int(0.05 * truth[k].shape[0]))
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


def pair_loss(
    model: MatchModel,
    pair: PairTensors,
    prior: dict[str, torch.Tensor],
    neg_weight: float,
    teacher: MatchModel | None = None,
    hold: float = 0.0,
) -> Any:
    """Weighted BCE over candidate pairs of the entities the prior leaves free (true pairs are
    always included, so the model sees every positive). With a ``teacher``, ``hold`` times the
    same weighted BCE toward the teacher's probabilities on the same candidates is added."""
    enc = model.encode(pair)
    za, zb = model.condition(enc, prior)
    shifts = model.shifts(pair, prior)
    held = _Held.of(teacher, pair, prior) if teacher is not None and hold > 0 else None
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
        pos_a, pos_b = pair.a.pos[k].numpy(), pair.b.pos[k].numpy()
        c = torch.from_numpy(candidates(pos_a, pos_b, ha[k].detach().numpy(), hb[k].detach().numpy()))
        t = pair.truth[k]
        tfree = t[~taken_a[t[:, 0]] & ~taken_b[t[:, 1]]] if t.shape[0] else t
        c = torch.unique(torch.cat([c, tfree]), dim=0)
        c = c[~taken_a[c[:, 0]] & ~taken_b[c[:, 1]]]
        c = c[judged(c, pair, k)]
        if c.shape[0] == 0:
            continue
        key = c[:, 0] * nb + c[:, 1]
        pos_key = tfree[:, 0] * nb + tfree[:, 1]
        y = torch.isin(key, pos_key).float()
        logit = model.score(k, za, zb, pair, c[:, 0], c[:, 1], shifts)
        w = torch.where(y > 0, torch.ones_like(y), torch.full_like(y, neg_weight))
        loss = torch.nn.functional.binary_cross_entropy_with_logits(logit, y, weight=w)
        if held is not None:
            target = torch.sigmoid(held.logits(k, pair, c))
            loss = loss + hold * torch.nn.functional.binary_cross_entropy_with_logits(logit, target, weight=w)
        losses.append(loss)
        stats[k] = (int(y.sum()), int(c.shape[0]))
    if not losses:
        return None, stats
    return torch.stack(losses).mean(), stats


@dataclass(frozen=True)
class _Held:
    """A frozen teacher's view of one pair under one prior (what ``hold`` pulls scores toward)."""

    teacher: MatchModel
    za: dict[str, torch.Tensor]
    zb: dict[str, torch.Tensor]
    shifts: dict[Any, Any] | None

    @classmethod
    @torch.no_grad()
    def of(cls, teacher: MatchModel, pair: PairTensors, prior: dict[str, torch.Tensor]) -> _Held:
        enc = teacher.encode(pair)
        za, zb = teacher.condition(enc, prior)
        return cls(teacher, za, zb, teacher.shifts(pair, prior))

    @torch.no_grad()
    def logits(self, kind: str, pair: PairTensors, c: torch.Tensor) -> torch.Tensor:
        """The teacher's logits of the candidate pairs ``c`` (k, 2) of ``kind``."""
        return self.teacher.score(kind, self.za, self.zb, pair, c[:, 0], c[:, 1], self.shifts)


def judged(c: torch.Tensor, pair: PairTensors, kind: str) -> torch.Tensor:
    """Mask of the candidate pairs (k, 2) of ``kind`` that the truth can judge, as ``evaluate``
    scores them (see :class:`~brepmatch.learning.inputs.Unjudged`)."""
    na, nb = pair.a.counts()[kind], pair.b.counts()[kind]

    def flags(idx: torch.Tensor | None, n: int) -> torch.Tensor:
        out = torch.zeros(n, dtype=torch.bool)
        if idx is not None and idx.numel():
            out[idx] = True
        return out

    has_partner = flags(pair.truth[kind][:, 1], nb)
    never = flags(pair.pieces_a.get(kind), na)[c[:, 0]] | flags(pair.unjudged_b.get(kind), nb)[c[:, 1]]
    unknown = flags(pair.unlabelled_a.get(kind), na)[c[:, 0]] & ~has_partner[c[:, 1]]
    return ~(never | unknown)


@dataclass(frozen=True)
class Mix:
    """More training pairs from another dataset: its ``split``, at most ``limit`` of them."""

    dataset: str
    split: str = "train"
    limit: int | None = None

    def __str__(self) -> str:
        return f"{self.dataset}:{self.split}" + (f":{self.limit}" if self.limit else "")

    @classmethod
    def parse(cls, spec: str) -> Mix:
        """``DATASET[:SPLIT[:N]]``."""
        path, _, rest = spec.partition(":")
        split, _, n = rest.partition(":")
        try:
            return cls(path, split or "train", int(n) if n else None)
        except ValueError:
            raise BadInputError(f"--mix takes DATASET[:SPLIT[:N]], got {spec!r}") from None


def _mixed_files(mix: list[Mix], workers: int, progress: bool, reencode: dict[str, float]) -> list[Path]:
    """The cached pairs of every mixed-in dataset split (each cached in its own dataset), with
    their re-encoded copies (:func:`reencoded_ids`)."""
    files: list[Path] = []
    for m in mix:
        root = Path(m.dataset)
        splits_file = root / "splits.json"
        if not splits_file.exists():
            raise BadInputError("not a dataset (no splits.json)", m.dataset)
        splits = json.loads(splits_file.read_text())
        if m.split not in splits:
            raise BadInputError(f"no split {m.split!r}", m.dataset)
        ids = splits[m.split][: m.limit]
        files += build_cache(root, ids + reencoded_ids(ids, reencode), workers, progress)
    return files


def _split_ids(root: Path, max_pairs: int | None) -> tuple[list[str], list[str]]:
    """The train and val pair ids of a dataset (at most ``max_pairs`` and an eighth of it)."""
    splits_file = root / "splits.json"
    if not splits_file.exists():
        raise BadInputError("not a dataset (no splits.json)", str(root))
    splits = json.loads(splits_file.read_text())
    train_ids, val_ids = splits["train"][:max_pairs], splits["val"][: max(1, (max_pairs or 10**9) // 8)]
    if not train_ids:
        raise BadInputError("the train split is empty", str(root))
    return train_ids, val_ids


def _cached_files(
    root: Path, max_pairs: int | None, mix: list[Mix], workers: int, progress: bool, reencode: dict[str, float]
) -> tuple[list[Path], list[Path], int]:
    """The cached tensor files of the training pairs (the dataset's, then ``mix``'s, each with
    its re-encoded copies), of the validation pairs (as generated), and how many of the
    training files are the dataset's own, caching what is not cached yet."""
    train_ids, val_ids = _split_ids(root, max_pairs)
    train_ids = train_ids + reencoded_ids(train_ids, reencode)
    files = build_cache(root, train_ids + val_ids, workers, progress)
    fset = {f.stem: f for f in files}
    own = [fset[i] for i in train_ids if i in fset]
    return own + _mixed_files(mix, workers, progress, reencode), [fset[i] for i in val_ids if i in fset], len(own)


def _resumed(model: MatchModel, state_dir: Path, cfg: dict[Any, Any]) -> tuple[int, float]:
    """Load the last checkpoint of a run with the same config: (epochs done, best val loss)."""
    resume = state_dir / "last.safetensors"
    if resume.exists() and (state_dir / "state.json").exists():
        st = json.loads((state_dir / "state.json").read_text())
        if st.get("config") == cfg:
            model.load_state_dict(load_file(str(resume)))
            return st["epoch"], st["best"]
    return 0, float("inf")


def _started_from(
    init: str, model: MatchModel, cfg: dict[Any, Any], card: dict[Any, Any], outp: Path, log_path: Path, pairs_va: Any
) -> float:
    """Fine-tuning: load ``init``'s weights (same network required) and write them as the
    model to beat, so that fine-tuning never returns worse on val (epoch 0 of a fresh log;
    ``card``: the run's dataset and pair counts); returns their val loss."""
    start, _ = load_model(init, network=cfg["network"])
    differ = [k for k in NETWORK_KEYS if start.config.get(k) != cfg.get(k)]
    if differ:
        raise BadInputError(f"--init model has another network ({', '.join(differ)} differ)", init)
    model.load_state_dict(start.state_dict())
    best = validate(model, pairs_va, cfg)
    scores = {"epochs": 0, "val_loss": best, "best_val_loss": best, "seconds": 0.0}
    save_model(model, outp, {**card, **scores, "init": str(init), "dataset_card": _card(Path(card["dataset"]))})
    with open(log_path, "w", newline="") as fh:
        csv.writer(fh).writerows([["epoch", "train_loss", "val_loss", "seconds"], [0, "", f"{best:.5f}", "0.0"]])
    return best


@dataclass(frozen=True)
class Replay:
    """The training pairs from index ``start`` on are replayed (``--mix``); with ``hold`` in the
    config their steps also pull the scores toward ``teacher``'s (the ``--init`` model)."""

    start: int
    teacher: MatchModel | None = None

    def teacher_of(self, idx: int) -> MatchModel | None:
        return self.teacher if idx >= self.start else None


def _teacher(init: str | None, cfg: dict[Any, Any]) -> MatchModel | None:
    """The frozen ``--init`` model when the config holds scores to it (``hold`` > 0)."""
    if not cfg.get("hold"):
        return None
    if not init:
        raise BadInputError("the config's hold needs --init (the model whose scores to hold)")
    teacher, _ = load_model(init, network=cfg["network"])  # in eval mode; scored under no_grad (_Held)
    return teacher


def _epoch(
    model: MatchModel,
    opt: Any,
    pairs_tr: list[Any],
    rng: np.random.Generator,
    cfg: dict[Any, Any],
    epoch: int,
    epochs: int,
    progress: bool,
    replay: Replay,
) -> float:
    """One pass over the training pairs in a random order; returns the mean loss."""

    model.train()
    order = rng.permutation(len(pairs_tr))
    total, n = 0.0, 0
    total_steps = max(1, epochs * len(pairs_tr))
    bar = tqdm(order, disable=not progress, desc=f"epoch {epoch + 1}/{epochs}", unit="pair")
    for step, idx in enumerate(bar, start=epoch * len(pairs_tr)):
        for group in opt.param_groups:  # cosine decay to 5 % of the rate over the run
            group["lr"] = cfg["lr"] * (0.05 + 0.95 * 0.5 * (1 + np.cos(np.pi * step / total_steps)))
        loss = step_loss(model, pairs_tr[idx], rng, cfg, teacher=replay.teacher_of(int(idx)))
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
    return total / max(n, 1)


def _checkpoint(
    model: MatchModel, state_dir: Path, log_row: list[Any], epoch: int, best: float, cfg: dict[Any, Any]
) -> None:
    """Append the epoch's log row and save the resumable state."""

    log_path = state_dir / "log.csv"
    new_log = not log_path.exists()
    with open(log_path, "a", newline="") as fh:
        w = csv.writer(fh)
        if new_log:
            w.writerow(["epoch", "train_loss", "val_loss", "seconds"])
        w.writerow(log_row)
    save_file({k: v.contiguous() for k, v in model.state_dict().items()}, str(state_dir / "last.safetensors"))
    (state_dir / "state.json").write_text(json.dumps({"epoch": epoch, "best": best, "config": cfg}))


def _base_card(
    root: Path, n_train: int, n_val: int, mix: list[Mix] | None, reencode: dict[Any, Any] | None
) -> dict[Any, Any]:
    """What every epoch's training card starts with: the data trained and validated on."""
    return {
        "dataset": str(root),
        "train_pairs": n_train,
        "val_pairs": n_val,
        **({"mix": [str(m) for m in mix]} if mix else {}),
        **({"reencode": reencode} if reencode else {}),
    }


def train(
    dataset: str,
    out: str,
    epochs: int = 12,
    workers: int = 2,
    progress: bool = True,
    config: dict[Any, Any] | None = None,
    max_pairs: int | None = None,
    time_limit: float | None = None,
    seed: int = 0,
    init: str | None = None,
    mix: list[Mix] | None = None,
    reencode: dict[str, float] | None = None,
    keep: Literal["best", "last"] = "best",
) -> dict[Any, Any]:
    """Train (or resume) and write the best model to ``out``; returns the training card.

    ``init``: a model file to start from (fine-tuning) instead of random weights; its network
    (widths, layers, heads, inputs) must equal this run's; ignored when resuming but as ``hold``'s
    teacher. ``mix``: more training pairs from other datasets (validation: ``dataset``'s val split).
    ``reencode``: per encoding of :mod:`.reencode`, the share of training pairs that also train
    re-encoded so. ``keep="last"`` writes every epoch's weights, not only those that lower the
    val loss (a fixed recipe: the val split then chooses nothing). Validation stays as generated."""

    root = Path(dataset)
    torch.manual_seed(seed)
    torch.set_num_threads(max(1, workers))
    tr, va, n_own = _cached_files(root, max_pairs, mix or [], workers, progress, reencode or {})
    cfg = {**DEFAULT_CONFIG, **(config or {}), "dims": input_dims()}
    model = MatchModel(cfg)
    replay = Replay(n_own, _teacher(init, cfg))
    opt = torch.optim.AdamW(model.parameters(), lr=cfg["lr"], weight_decay=1e-4)
    outp = Path(out)
    (state_dir := outp.with_suffix(".training")).mkdir(parents=True, exist_ok=True)
    start_epoch, best = _resumed(model, state_dir, cfg)
    pairs_tr, pairs_va = [load_pair(f) for f in tr], [load_pair(f) for f in va]
    t_start = time.perf_counter()
    base_card = _base_card(root, len(pairs_tr), len(pairs_va), mix, reencode)
    if init and start_epoch == 0:
        best = _started_from(init, model, cfg, base_card, outp, state_dir / "log.csv", pairs_va)
        tqdm.write(f"start ({init}): val {best:.4f}") if progress else None
    rng = np.random.default_rng(seed + start_epoch)
    card = {}
    for epoch in range(start_epoch, epochs):
        train_loss = _epoch(model, opt, pairs_tr, rng, cfg, epoch, epochs, progress, replay)
        val = validate(model, pairs_va, cfg)
        elapsed = time.perf_counter() - t_start
        card = {**base_card, "epochs": epoch + 1, "val_loss": val, "best_val_loss": min(best, val)}
        card.update({"seconds": round(elapsed, 1), **({"init": str(init)} if init else {})})
        if val < best or keep == "last":
            best = min(best, val)
            save_model(model, outp, {**card, "keep": keep, "dataset_card": _card(root)})
        _checkpoint(
            model, state_dir, [epoch + 1, f"{train_loss:.5f}", f"{val:.5f}", f"{elapsed:.1f}"], epoch + 1, best, cfg
        )
        if progress:
            tqdm.write(f"epoch {epoch + 1}: train {train_loss:.4f}  val {val:.4f}  ({elapsed:.0f} s)")
        if time_limit and elapsed > time_limit:
            break
    return card


def step_loss(
    model: MatchModel,
    p: PairTensors,
    rng: np.random.Generator,
    cfg: dict[Any, Any],
    fixed: bool = False,
    seeded: bool | None = None,
    teacher: MatchModel | None = None,
) -> Any:
    """The training loss of one pair: contrastive for a CLR model, else prior-conditioned BCE.

    With ``seed_priors`` = q in the config, a share q of the steps (``seeded``) starts the prior
    from the cached seeds of inference (exact + translated) plus 0–70 % of the true matches they
    leave free; the others take a random subset of the true matches. ``fixed``: the validation
    prior (50 % of the true matches, or the seeds and 30 % of the rest, and no wrong ones).
    ``teacher``: the model whose scores ``hold`` pulls toward on this pair (replayed pairs)."""
    tc = TrainConfig.of(cfg)
    if tc.contrastive:
        return contrastive_loss(model, p)
    if seeded is None:
        seeded = not fixed and bool(p.seeds) and bool(tc.seed_priors) and rng.random() < tc.seed_priors
    frac: float | None
    if fixed:
        frac = tc.prior_frac or (0.3 if seeded else 0.5)
    else:
        frac = tc.prior_frac or (float(rng.uniform(0.0, 0.7)) if seeded else None)
    prior = sample_prior(
        p.truth,
        p.a.counts(),
        p.b.counts(),
        rng,
        frac=frac,
        wrong=False if fixed else tc.wrong_priors,
        seeds=p.seeds if seeded else None,
    )
    return pair_loss(model, p, prior, tc.neg_weight, teacher, tc.hold)[0]


@torch.no_grad()
def validate(model: MatchModel, pairs: list[PairTensors], cfg: dict[Any, Any]) -> float:
    """Mean loss over the val pairs with fixed priors (with ``seed_priors`` in the config, every
    second pair takes the seeded prior)."""
    model.eval()
    vals = []
    for k, p in enumerate(pairs):
        seeded = bool(TrainConfig.of(cfg).seed_priors) and k % 2 == 1 and bool(p.seeds)
        loss = step_loss(model, p, np.random.default_rng(1000 + k), cfg, fixed=True, seeded=seeded)
        if loss is not None:
            vals.append(float(loss))
    return float(np.mean(vals)) if vals else float("nan")


def _card(root: Path) -> dict[Any, Any]:
    f = root / "dataset.json"
    return json.loads(f.read_text()) if f.exists() else {}
