"""``brepmatch generate``: build a dataset of (original, updated, truth) pairs (SPEC layout).

Work is split by source part. Each part runs in its own forked worker with a time limit, so a
pathological part cannot hang or crash the run. Every variation draws from its own random
stream (seed, part, variation number), so the output does not depend on the number of
workers or on interruptions: a rerun skips finished pairs and finished parts, and recomputes
the rest identically. Pairs appear atomically (written in a scratch folder, then renamed).
"""

from __future__ import annotations

import faulthandler
import json
import os
import shutil
import time
import zlib
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from tqdm import tqdm

from brepmatch import __version__
from brepmatch.child import call_in_child
from brepmatch.distributed import dask_client, run_ordered
from brepmatch.errors import BadInputError
from brepmatch.kernel import ops
from brepmatch.kernel.io import quiet_kernel, write_step
from brepmatch.loading.part import Part, from_shape, load
from brepmatch.matching.exact import exact_match
from brepmatch.matching.result import FORMAT, TRUTH_VERSION, write_json_atomic
from brepmatch.settings import ReadLimits
from brepmatch.synthesis import procedural
from brepmatch.synthesis.variation import Rejected, make_variation, round_trip_map, truth
from brepmatch.vocabulary import DATASET_RECIPES, KINDS

if TYPE_CHECKING:
    from collections.abc import Callable

    from brepmatch.kernel.types import Shape

#: one variation normally takes 0.1–10 s; one that runs past this is rejected ("time limit")
VARIATION_TIMEOUT_S = 30.0
CAD_SUFFIXES = (".step", ".stp")


@dataclass(frozen=True)
class Source:
    id: str  # unique, file-name safe
    key: str  # split key: all versions of one part share it
    path: str | None  # corpus file, or None for a procedural part
    seed: int = 0  # procedural seed
    shapes: tuple[str, ...] = procedural.SHAPES  # procedural shapes drawn from


def list_sources(
    corpus: str | None, procedural_count: int = 0, shapes: tuple[str, ...] = procedural.SHAPES
) -> list[Source]:
    """Every STEP file under ``corpus`` (split key repo + path from its MANIFEST.json when there
    is one) and ``procedural_count`` procedural parts drawn from the shapes ``shapes``, in a
    fixed order."""
    out: list[Source] = []
    if corpus:
        root = Path(corpus)
        if not root.is_dir():
            raise BadInputError("corpus is not a directory", str(corpus))
        keys = {}
        manifest = root / "MANIFEST.json"
        if manifest.exists():
            for m in json.loads(manifest.read_text()):
                keys[str(Path(m["file"]).name)] = f"{m.get('repo', '')}/{m.get('path', m['file'])}"
        for p in sorted(q for q in root.rglob("*") if q.suffix.lower() in CAD_SUFFIXES and q.is_file()):
            rel = p.relative_to(root).as_posix()
            sid = "".join(ch if ch.isalnum() or ch in "-_." else "_" for ch in p.stem)[:80]
            out.append(Source(id=sid, key=keys.get(p.name, rel), path=str(p)))
        ids = [s.id for s in out]
        if len(set(ids)) != len(ids):  # disambiguate equal stems in different folders
            out = [Source(id=f"{s.id}_{zlib.crc32(str(s.path).encode()):08x}", key=s.key, path=s.path) for s in out]
    out += [
        Source(id=f"proc{k:04d}", key=f"procedural/{k}", path=None, seed=k, shapes=shapes)
        for k in range(procedural_count)
    ]
    return out


def _stream(*parts: Any) -> np.random.Generator:
    return np.random.default_rng(
        [int(p) if isinstance(p, (int, np.integer)) else zlib.crc32(str(p).encode()) for p in parts]
    )


def variation_count(faces: int, lo: int, hi: int, rng: np.random.Generator) -> int:
    """Variations per part in [lo, hi], more for larger parts (log of the face count)."""
    bias = float(np.clip(np.log(max(faces, 1) / 10.0) / np.log(100.0), 0.0, 1.0))
    return int(lo + round((hi - lo) * bias * rng.uniform(0.6, 1.0)))


def _pair_stats(orig_disk: Any, upd_disk: Any, rows: dict[Any, Any]) -> dict[Any, Any]:
    """Per kind: updated entities, those with a true match, and true matches exact matching finds."""
    ex = exact_match(orig_disk, upd_disk)
    out: dict[str, list[int]] = {}
    for kind in KINDS:
        t = {(r["original"], r["updated"]) for r in rows[kind]}
        e = {(m.original, m.updated) for m in ex.of(kind)}
        out[kind] = [upd_disk.counts()[kind], len(t), len(t & e), len(e - t)]
    return out


def truth_document(rows: dict[Any, Any], orig: Any, upd: Any) -> dict[Any, Any]:
    """A truth file (version 1) for a pair written as ``original.step`` / ``updated.step``:
    both headers, the method ``truth``, and ``rows`` (the lists per entity type, and any more keys)."""

    def head(p: Part, name: str) -> dict[str, Any]:
        return {"path": name, "sha256": p.sha256, **{k: p.counts()[k] for k in KINDS}}

    return {
        "format": FORMAT,
        "version": TRUTH_VERSION,
        "original": head(orig, "original.step"),
        "updated": head(upd, "updated.step"),
        "method": "truth",
        "threshold": None,
        **rows,
    }


def _source_part(
    src: Source, max_faces: int | None, limits: ReadLimits = ReadLimits()
) -> tuple[Part | None, str | None]:
    """The loaded source part (its file read within ``limits``), or None and why it is skipped."""
    try:
        if src.path:
            source = load(src.path, isolate=False, workers=1, limits=limits)
        else:
            source = from_shape(procedural.make_part(src.seed, among=src.shapes), path=src.id)
    except (BadInputError, ops.OpFailed) as exc:
        return None, f"unreadable: {str(exc).split(': ', 1)[-1]}"
    if source.solids != 1 or ops.solid_count(source.shape) != 1:
        return None, "not a single solid"
    if max_faces is not None and source.counts()["faces"] > max_faces:
        return None, "over the face limit"
    if not ops.is_valid(source.shape):
        return None, "invalid source solid"
    return source, None


def _count(counter: dict[Any, Any], key: str) -> None:
    counter[key] = counter.get(key, 0) + 1


def _record(res: dict[Any, Any], pid: str, outcome: tuple[Any, ...]) -> None:
    """Count one variation's outcome (from :func:`_make_pair`) into a part's result record."""
    if outcome[0] != "ok":
        _count(res["rejected"], outcome[1])
        return
    res["pairs"].append(pid)
    res["stats"][pid] = outcome[1]
    for e in outcome[2]:
        _count(res["edits"], e)


def run_part(
    src: Source,
    out: Path,
    recipe: str,
    seed: int,
    lo: int,
    hi: int,
    prior: dict[Any, Any] | None = None,
    max_faces: int | None = None,
    limits: ReadLimits = ReadLimits(),
) -> dict[Any, Any]:
    """Make every variation of one source part (its file read within ``limits``); returns its
    result record.

    A source part with more than ``max_faces`` faces is skipped.

    ``prior`` is the part's record from a run with a narrower --variations range (same seed
    and recipe): its variations are settled (kept pairs are reused, its rejections are carried
    over and not retried), only the new variation numbers are run.
    """
    t0 = time.perf_counter()
    res: dict[Any, Any] = {"part": src.id, "key": src.key, "source": src.path or f"procedural:{src.seed}", "pairs": []}
    res.update({"rejected": {}, "edits": {}, "stats": {}, "skipped": None, "range": [lo, hi]})
    work = out / ".work" / src.id
    work.mkdir(parents=True, exist_ok=True)
    source, res["skipped"] = _source_part(src, max_faces, limits)
    if source is None:
        return res
    orig_file = work / "original.step"
    write_step(source.shape, orig_file, fixed_time=True)
    orig_disk = load(orig_file, isolate=False, workers=1)
    try:
        map_orig = round_trip_map(source, orig_disk)
    except Rejected as exc:
        res["skipped"] = f"original: {exc}"
        return res
    n = variation_count(source.counts()["faces"], lo, hi, _stream(seed, src.id, recipe, "count"))
    res["variations"] = n
    settled = 0
    if prior and prior.get("variations") is not None and not prior.get("stopped"):
        settled = min(int(prior["variations"]), n)
        res["rejected"] = dict(prior["rejected"])
    for k in range(n):
        pid = f"{src.id}-{k:02d}"
        final = out / "pairs" / pid
        if (final / "truth.json").exists():
            prev = json.loads((final / "edits.json").read_text())
            res["pairs"].append(pid)
            res["stats"][pid] = prev.get("stats", {})
            for e in prev["edits"]:
                _count(res["edits"], e["edit"])
            continue
        if k < settled:  # rejected in the earlier run
            continue
        args = (source, orig_disk, map_orig, orig_file, out, pid, recipe, seed, src, k)
        _record(res, pid, _in_child(_make_pair, *args, timeout=VARIATION_TIMEOUT_S))
    res["seconds"] = round(time.perf_counter() - t0 + (prior or {}).get("seconds", 0.0), 3)
    return res


def _make_pair(
    source: Any,
    orig_disk: Any,
    map_orig: Any,
    orig_file: Path,
    out: Path,
    pid: str,
    recipe: str,
    seed: int,
    src: Source,
    k: int,
) -> tuple[Any, ...]:
    """Make, check and write one pair; returns ("ok", stats, edit names) or ("rejected", why)."""
    final = out / "pairs" / pid
    rng = _stream(seed, src.id, recipe, k)
    tmp = out / "pairs" / f".tmp-{pid}"
    try:
        var = make_variation(source, recipe, rng, throwaway=True)
        upd_mem = var.part
        shutil.rmtree(tmp, ignore_errors=True)
        tmp.mkdir(parents=True)
        write_step(var.shape, tmp / "updated.step", fixed_time=True)
        upd_disk = load(tmp / "updated.step", isolate=False, workers=1)
        map_upd = round_trip_map(upd_mem, upd_disk)
    except Rejected as exc:
        shutil.rmtree(tmp, ignore_errors=True)
        return ("rejected", str(exc))
    shutil.copyfile(orig_file, tmp / "original.step")
    rows = truth(source, upd_mem, var.history, map_orig, map_upd)
    stats = _pair_stats(orig_disk, upd_disk, rows)
    write_json_atomic(truth_document(rows, orig_disk, upd_disk), tmp / "truth.json")
    write_json_atomic(
        {
            "pair": pid,
            "source": src.path or f"procedural:{src.seed}",
            "recipe": recipe,
            "seed": seed,
            "variation": k,
            "edits": var.edits,
            "stats": stats,
        },
        tmp / "edits.json",
    )
    shutil.rmtree(final, ignore_errors=True)
    os.replace(tmp, final)
    return ("ok", stats, [e["edit"] for e in var.edits])


def _in_child(fn: Callable[..., Any], *args: Any, timeout: float = 300.0) -> tuple[Any, ...]:
    """Run ``fn(*args)`` in a forked child and return its result.

    Each variation starts from the same process state (the kernel's maps are ordered by
    memory address, so a variation computed after others could come out numbered
    differently): that is what makes a resumed run give the same files as a fresh one.
    A crash, an exception or a time-out becomes ("rejected", why).
    """
    res = call_in_child(_guarded, fn, args, timeout=timeout)
    if res.done:
        return res.value
    return ("rejected", "time limit" if res.timed_out else "kernel crashed")


def _guarded(fn: Callable[..., Any], args: Any) -> tuple[Any, ...]:
    try:
        return fn(*args)
    except Exception as exc:  # noqa: BLE001 - reported as a rejection reason
        return ("rejected", f"internal: {type(exc).__name__}")


def _worker(
    src: Source,
    out: str,
    recipe: str,
    seed: int,
    lo: int,
    hi: int,
    prior: dict[Any, Any] | None,
    max_faces: int | None = None,
    limits: ReadLimits = ReadLimits(),
) -> None:

    faulthandler.disable()
    quiet_kernel()
    res = run_part(src, Path(out), recipe, seed, lo, hi, prior, max_faces, limits)
    write_json_atomic(res, Path(out) / ".work" / "results" / f"{src.id}.json")


def _existing_pairs(out: Path, sid: str) -> list[str]:
    return sorted(p.name for p in (out / "pairs").glob(f"{sid}-*") if (p / "truth.json").exists())


def _planned(
    corpus: str | None,
    recipe: str,
    variations: tuple[int, int],
    seed: int,
    limit: int | None,
    procedural_count: int,
    every: int,
    splits: tuple[str, ...] | None,
    shapes: tuple[str, ...],
) -> tuple[list[Source], list[Source]]:
    """Every listed source part, and those of the chosen ``splits`` (all: None); refuses bad
    settings in one line."""
    if recipe not in DATASET_RECIPES:
        raise BadInputError(f"unknown dataset recipe {recipe!r} (one of {', '.join(DATASET_RECIPES)})")
    lo, hi = variations
    if not 1 <= lo <= hi:
        raise BadInputError(f"bad --variations {lo}-{hi}")
    bad = sorted(set(shapes) - set(procedural.KNOWN_SHAPES))
    if bad or not shapes:
        raise BadInputError(f"--shapes takes {', '.join(procedural.KNOWN_SHAPES)}, got {','.join(bad) or 'nothing'}")
    sources = list_sources(corpus, procedural_count, tuple(shapes))[:: max(1, every)]
    if limit is not None:
        sources = sources[:limit]
    if not sources:
        raise BadInputError("no source parts (empty corpus and no --procedural parts)")
    side = split_keys([s.key for s in sources], seed)
    if splits is not None:
        bad = sorted(set(splits) - {"train", "val", "test"})
        if bad or not splits:
            raise BadInputError(f"--splits takes train, val and/or test, got {','.join(splits) or 'nothing'}")
    return sources, [s for s in sources if splits is None or side[s.key] in splits]


def _settings_checked(root: Path, config: dict[Any, Any], out: str) -> bool:
    """Record the run's settings; a folder made with other settings is refused, unless only
    the top of --variations was raised (then True: extend its parts)."""
    cfg_file = root / ".work" / "config.json"
    extend = False
    if cfg_file.exists():
        old = {"every": 1, **json.loads(cfg_file.read_text())}
        if "kind" in old and "recipe" not in old:  # folders made before the rename
            old["recipe"] = old.pop("kind")
        extend = _widens(old, config)
        if old != config and not extend:
            raise BadInputError(
                f"{out} was generated with other settings {cfg_file.read_text().strip()}; "
                "use a new --out folder (only the top of --variations may be raised)"
            )
    write_json_atomic(config, cfg_file)
    return extend


def _todo(
    root: Path, sources: list[Source], chosen: set[str], extend: bool, span: list[int]
) -> tuple[dict[str, dict[Any, Any]], list[Source], dict[str, dict[Any, Any]]]:
    """(results of parts already done, the chosen parts still to run, their earlier records
    when a widened --variations extends them)."""
    results: dict[str, dict[Any, Any]] = {}
    todo, priors = [], {}
    for s in sources:
        f = root / ".work" / "results" / f"{s.id}.json"
        rec = json.loads(f.read_text()) if f.exists() else None
        if rec is not None and s.id in chosen and extend and not rec.get("skipped") and rec.get("range") != span:
            priors[s.id] = rec
            todo.append(s)
        elif rec is not None:
            results[s.id] = rec  # done here or by an earlier run with other --splits
        elif s.id in chosen:
            todo.append(s)
    return results, todo, priors


def generate(
    corpus: str | None,
    out: str,
    recipe: str = "complete",
    variations: tuple[int, int] = (4, 18),
    seed: int = 0,
    workers: int = 1,
    limit: int | None = None,
    procedural_count: int = 0,
    part_timeout: float = 600.0,
    progress: bool = True,
    every: int = 1,
    splits: tuple[str, ...] | None = None,
    time_limit: float | None = None,
    max_faces: int | None = None,
    cluster: str | None = None,
    shapes: tuple[str, ...] = procedural.SHAPES,
    limits: ReadLimits = ReadLimits(),
) -> dict[Any, Any]:
    """Generate (or resume) a dataset; returns the dataset card written to dataset.json.
    ``limits``: how the corpus files are read (the generated files are the run's own).

    ``splits`` (e.g. ``("val", "test")``) generates only the parts that fall in those splits.
    The split of a part is decided over all listed sources either way, so such a partial
    dataset holds exactly the pairs of those splits of the full one, and a later run without
    ``splits`` fills in the rest. The card always covers every part generated so far, whichever
    run made it. ``time_limit`` (seconds): start no new part after it; the parts running
    finish, the card is written, and a rerun continues. ``max_faces``: skip source parts
    with more faces (the released variations are of small parts). ``cluster`` (a Dask
    scheduler address) or ``workers`` > 1 (a local Dask cluster) generate the parts in
    parallel (:mod:`brepmatch.distributed`); the files are the same either way. ``shapes``:
    the procedural shapes the ``procedural_count`` parts are drawn from
    (:data:`~brepmatch.synthesis.procedural.ALL_SHAPES`)."""
    lo, hi = variations
    sources, wanted = _planned(corpus, recipe, variations, seed, limit, procedural_count, every, splits, shapes)
    root = Path(out)
    (root / ".work" / "results").mkdir(parents=True, exist_ok=True)
    (root / "pairs").mkdir(exist_ok=True)
    config = {
        "recipe": recipe,
        "seed": seed,
        "variations": [lo, hi],
        "every": max(1, every),
        **({"max_faces": max_faces} if max_faces is not None else {}),
        **({"shapes": list(shapes)} if tuple(shapes) != procedural.SHAPES else {}),
    }
    extend = _settings_checked(root, config, out)
    results, todo, priors = _todo(root, sources, {s.id for s in wanted}, extend, [lo, hi])
    deadline = None if time_limit is None else time.time() + time_limit
    jobs = [
        (s, str(root), recipe, seed, lo, hi, priors.get(s.id), max_faces, part_timeout, deadline, limits) for s in todo
    ]
    label = (f"generate {recipe}", len(wanted), len(wanted) - len(todo))
    outcomes = _run_jobs(jobs, cluster, workers, label if progress else None)
    for s, why in zip(todo, outcomes):
        if why != "not started":
            results[s.id] = _collected(root, s, why)
    return write_card(root, sources, results, config, corpus)


def _run_jobs(
    jobs: list[tuple[Any, ...]], cluster: str | None, workers: int, bar: tuple[str, int, int] | None
) -> list[str]:
    """Run :func:`_part_job` on each job (on Dask workers, or here), outcomes in job order;
    ``bar``: (label, total parts, parts already done) for a progress bar."""

    label, total, initial = bar or ("", 0, 0)
    progress = tqdm(total=total, initial=initial, unit="part", disable=bar is None, desc=label)
    try:
        with dask_client(cluster, workers) as client:
            return run_ordered(client, _part_job, jobs, lambda: progress.update(1))
    finally:
        progress.close()


def _part_job(job: tuple[Any, ...]) -> str:
    """Generate one source part in a forked child with a time limit (a kernel crash or hang
    costs that part only): ``"done"``, ``"time limit"``, ``"worker died (exit N)"`` or, past
    the run's deadline, ``"not started"``. Runs in this process or on a Dask worker."""
    s, out, recipe, seed, lo, hi, prior, max_faces, part_timeout, deadline, limits = job
    if deadline is not None and time.time() > deadline:
        return "not started"
    res = call_in_child(
        _worker, s, out, recipe, seed, lo, hi, prior, max_faces, limits, timeout=part_timeout, daemon=False
    )
    if res.timed_out:
        return "time limit"
    return "done" if res.exitcode == 0 else f"worker died (exit {res.exitcode})"


def _collected(root: Path, s: Shape, why: str) -> dict[Any, Any]:
    """The part's result record: the one its worker wrote, or one saying why there is none."""
    f = root / ".work" / "results" / f"{s.id}.json"
    if f.exists():
        return json.loads(f.read_text())
    rec = {
        "part": s.id,
        "key": s.key,
        "source": s.path or f"procedural:{s.seed}",
        "pairs": _existing_pairs(root, s.id),
        "rejected": {},
        "edits": {},
        "stats": {},
        "skipped": why if not _existing_pairs(root, s.id) else None,
        "stopped": why,
    }
    write_json_atomic(rec, f)
    return rec


def _widens(old: dict[Any, Any], new: dict[Any, Any]) -> bool:
    """True when ``new`` only raises the top of the variations range of ``old``."""
    same = {k: v for k, v in old.items() if k != "variations"} == {k: v for k, v in new.items() if k != "variations"}
    (lo0, hi0), (lo1, hi1) = old["variations"], new["variations"]
    return same and lo0 == lo1 and hi1 >= hi0


def split_keys(keys: list[str], seed: int) -> dict[str, str]:
    """80/10/10 train/val/test by split key, in a fixed hashed order (no key on two sides)."""
    uniq = sorted(set(keys), key=lambda k: (zlib.crc32(f"{seed}:{k}".encode()), k))
    n = len(uniq)
    n_train, n_val = int(round(0.8 * n)), int(round(0.1 * n))
    return {k: ("train" if i < n_train else "val" if i < n_train + n_val else "test") for i, k in enumerate(uniq)}


def write_card(
    root: Path, sources: list[Source], results: dict[Any, Any], config: dict[Any, Any], corpus: str | None
) -> dict[Any, Any]:
    """Write splits.json and dataset.json from the per-part results (splits decided over all
    ``sources``, whether or not each has a result yet)."""
    order = [s.id for s in sources if s.id in results]
    side = split_keys([s.key for s in sources], config["seed"])
    splits: dict[str, list[str]] = {"train": [], "val": [], "test": []}
    rejected: dict[str, int] = {}
    edits: dict[str, int] = {}
    skipped: dict[str, int] = {}
    totals = {k: np.zeros(4, dtype=np.int64) for k in KINDS}
    per_pair = []
    for sid in order:
        r = results[sid]
        splits[side[r["key"]]] += r["pairs"]
        for why, c in r["rejected"].items():
            rejected[why] = rejected.get(why, 0) + c
        for e, c in r["edits"].items():
            edits[e] = edits.get(e, 0) + c
        if r.get("skipped"):
            skipped[r["skipped"]] = skipped.get(r["skipped"], 0) + 1
        for pid in r["pairs"]:
            st = r["stats"].get(pid)
            if st:
                per_pair.append(st)
                for k in KINDS:
                    totals[k] += np.asarray(st[k])
    for v in splits.values():
        v.sort()
    write_json_atomic(splits, root / "splits.json")
    n_pairs = sum(len(v) for v in splits.values())
    card = {
        "generator": f"brepmatch {__version__}",
        **config,
        "corpus": str(corpus) if corpus else None,
        "parts": {
            "listed": len(sources),
            "generated": len(order),
            "used": sum(1 for s in order if results[s]["pairs"]),
            "skipped": sum(skipped.values()),
            "skipped_by_reason": skipped,
        },
        "pairs": n_pairs,
        "split_pairs": {k: len(v) for k, v in splits.items()},
        "split_parts": {
            k: sum(1 for s in order if side[results[s]["key"]] == k and results[s]["pairs"]) for k in splits
        },
        "edits": dict(sorted(edits.items())),
        "rejected": dict(sorted(rejected.items(), key=lambda x: -x[1])),
        "rejected_total": sum(rejected.values()),
        "mean_entities_updated": {k: round(float(totals[k][0]) / max(n_pairs, 1), 1) for k in KINDS},
        "share_with_true_match": {k: round(float(totals[k][1]) / max(int(totals[k][0]), 1), 4) for k in KINDS},
        "share_of_truth_found_by_exact": {k: round(float(totals[k][2]) / max(int(totals[k][1]), 1), 4) for k in KINDS},
        "exact_matches_not_in_truth": {k: int(totals[k][3]) for k in KINDS},
        "seconds": round(sum(results[s].get("seconds", 0.0) for s in order), 1),
    }
    write_json_atomic(card, root / "dataset.json")
    return card
