"""Parts in another frame or another encoding: registration time, and the default ``match`` on
test pairs whose updated part was turned and moved, written as B-splines, or sent through IGES.

Part 1 (``--revisions``): for each real revision pair, the read time of both files, the time
registration adds when the parts lie as written, and, for the updated part turned and moved
at random, the time to find the motion and to put the part in place (``placed``).

Part 2 (``--dataset``): for test pairs (``--per-part`` pairs of every test part), the default
method on each variant of the updated part, scored against the pair's truth:

* ``as is``: the pair as generated;
* ``turned``: the updated part turned by a uniformly random rotation and moved up to twice its
  size (in memory: entity order kept, so the truth holds); ``turned, no align``: the same with
  registration off (what ``match`` did before);
* ``B-spline``: every curve and surface of the updated part rewritten by
  ``BRepBuilderAPI_NurbsConvert`` (order kept, checked through the conversion's history;
  ``brepmatch.learning.reencode``, as training makes them);
* ``split``: every closed face and edge of the updated part cut in two, the truth carried over
  by exact matching (a true pair's other pieces in ``also``: right when the match names them);
* ``IGES``: the updated part written to IGES and read back; the reader orders entities its
  own way, so the truth is carried over by position (faces: boundary centroid and box; edges:
  centroid and midpoint; vertices: point; one-to-one nearest first within 1e-4 of the size);
  pairs where that leaves an entity unpaired are left out.

Results are cached per pair in ``--out`` (rerun to resume).

    python benchmarks/registration.py [--dataset data/complete [--dataset data/proc-complete]] [--split test]
        [--per-part 2] [--workers 2]

Issue 17's check, on every held-out part there is (the corpus's 34 usable test parts and 40
procedural test parts made with the same edits):

    brepmatch generate --procedural 400 --shapes all --recipe complete --splits test --out data/proc-complete
    python benchmarks/registration.py --dataset data/complete --dataset data/proc-complete
"""

from __future__ import annotations

import argparse
import json
import multiprocessing as mp
import tempfile
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

from brepmatch.evaluation.harness import dataset_pairs
from brepmatch.evaluation.metrics import Counts, classify
from brepmatch.features import layout
from brepmatch.kernel.placement import moved, write_iges
from brepmatch.learning.reencode import carried, reencoded
from brepmatch.loading.part import from_shape, load, placed
from brepmatch.matching.alignment import random_motion
from brepmatch.matching.exact import _greedy_one_to_one, boundary_centroids
from brepmatch.matching.grid import grid_pairs
from brepmatch.matching.registration import register
from brepmatch.matching.result import KINDS, Matches, read_json
from brepmatch.methods import DEFAULT_METHOD, match

ROOT = Path(__file__).resolve().parent.parent
IGES_TIMEOUT_S = 120
VARIANTS = ("as is", "turned", "turned, no align", "B-spline", "split", "IGES")


def _pair_text(pair: tuple[float, float]) -> str:
    return f"{pair[0]:.1f} / {pair[1]:.1f}"


def _points(part, kind: str) -> np.ndarray:
    """Where each entity lies, by what a re-encoding keeps: faces by their boundary's centroid
    and box, edges by their centroid and midpoint, vertices by their point (mm)."""
    if kind == "faces":
        return np.c_[boundary_centroids(part), part.features.face[:, layout.FACE["bbox"]]]
    if kind == "edges":
        e = part.features.edge
        return np.c_[e[:, layout.EDGE["centroid"]], e[:, layout.EDGE["mid"]]]
    return part.features.vertex[:, layout.VERTEX["point"]]


def correspondence(a, b) -> dict[str, np.ndarray] | None:
    """Per entity type, index in ``b`` of each entity of ``a`` at the same place (a part and its
    re-encoding), nearest first; None unless that pairs every entity."""
    if a.counts() != b.counts():
        return None
    tol = 1e-4 * a.size()
    out = {}
    for kind in KINDS:
        pa, pb = _points(a, kind), _points(b, kind)
        pairs = grid_pairs(pa, pb, tol)
        pairs = _greedy_one_to_one(pairs, np.linalg.norm(pa[pairs[:, 0]] - pb[pairs[:, 1]], axis=1))
        n = a.counts()[kind]
        if len(pairs) != n or len(np.unique(pairs[:, 0])) != n or len(np.unique(pairs[:, 1])) != n:
            return None
        perm = np.empty(n, dtype=np.int64)
        perm[pairs[:, 0]] = pairs[:, 1]
        out[kind] = perm
    return out


def _score(pred: Matches, truth: Matches, n: dict, skip, split) -> dict[str, list[int]]:
    return {k: c.values.tolist() for k, c in classify(pred, truth, n, None, skip, split).items()}


def _iges_copy(part):
    """``part`` written to IGES and read back in a child process (OCCT's IGES reader looped
    for ever on one of these files once, in a worker that had read others before)."""
    with tempfile.TemporaryDirectory() as tmp:
        path = str(Path(tmp) / "updated.igs")
        write_iges(part.shape, path)
        return load(path, isolate=True, timeout=IGES_TIMEOUT_S)


def run_pair(job: tuple[str, int]) -> dict:
    """Every variant of one pair: per variant, class counts per entity type and the alignment."""
    path, seed = Path(job[0]), job[1]
    orig = load(path / "original.step", isolate=False)
    upd = load(path / "updated.step", isolate=False)
    truth, raw = read_json(path / "truth.json", counts=(orig.counts(), upd.counts()))
    skip, split = raw.get("unlabelled"), raw.get("split_original")
    motion = random_motion(np.random.default_rng(seed), 2 * upd.size())
    turned = placed(upd, motion)
    out: dict = {"pair": path.name}
    variants = {"as is": (upd, True, truth, skip), "turned": (turned, True, truth, skip)}
    variants["turned, no align"] = (turned, False, truth, skip)
    for name, encoding in (("B-spline", "bspline"), ("split", "split")):
        got = reencoded(orig, upd, truth, raw, encoding, seed)
        if got is None:
            out[name] = {"skipped": "entities not carried over"}
            continue
        variants[name] = (got.updated, True, got.truth, got.raw.get("unlabelled"))
    try:
        iges = _iges_copy(upd)
        perm = correspondence(upd, iges)
        if perm is None:
            out["IGES"] = {"skipped": "entities not one-to-one by position"}
        else:
            t, r = carried(truth, raw, {k: [(int(j),) for j in perm[k]] for k in KINDS})
            variants["IGES"] = (iges, True, t, r.get("unlabelled"))
    except Exception as exc:  # noqa: BLE001 - an IGES trip the kernel cannot make is reported
        out["IGES"] = {"skipped": f"round trip failed: {exc}"}
    for name, (part, align, t, s) in variants.items():
        t0 = time.perf_counter()
        pred = match(orig, part, DEFAULT_METHOD, align=align)
        out[name] = {
            "counts": _score(pred, t, part.counts(), s, split),
            "seconds": time.perf_counter() - t0,
            "alignment": pred.alignment.how if pred.alignment else None,
            "by": pred.alignment.by if pred.alignment else None,
        }
    return out


def _one_thread() -> None:
    import torch

    torch.set_num_threads(1)


def pair_jobs(dataset: str, split: str, per_part: int) -> list[tuple[str, int]]:
    """The first ``per_part`` pairs of every part of the split, with a seed each."""
    seen: dict[str, int] = {}
    jobs = []
    for i, p in enumerate(dataset_pairs(dataset, split)):
        part = p.name.rsplit("-", 1)[0]
        if seen.get(part, 0) < per_part:
            seen[part] = seen.get(part, 0) + 1
            jobs.append((str(p), i))
    return jobs


def run_pairs(jobs: list, cache: Path, workers: int) -> list[dict]:
    done = {}
    if cache.exists():
        for line in cache.read_text().splitlines():
            r = json.loads(line)
            done[r["pair"]] = r
    todo = [j for j in jobs if Path(j[0]).name not in done]
    from tqdm import tqdm

    cache.parent.mkdir(parents=True, exist_ok=True)
    with open(cache, "a") as fh, tqdm(total=len(todo), unit="pair", desc="variants") as bar:
        # not a multiprocessing.Pool: its daemonic workers could not read IGES in a child
        ctx = mp.get_context("fork")
        with ProcessPoolExecutor(workers, mp_context=ctx, initializer=_one_thread) as pool:
            for r in pool.map(run_pair, todo):
                fh.write(json.dumps(r) + "\n")
                fh.flush()
                done[r["pair"]] = r
                bar.update(1)
    return [done[Path(j[0]).name] for j in jobs]


def _share(c: Counts) -> tuple[float, float]:
    return 100 * c.correct(), 100 * c.wrong()


def _pooled(rows: list[dict]) -> dict[str, Counts]:
    per = {k: sum((Counts(np.asarray(r["counts"][k])) for r in rows), Counts()) for k in KINDS}
    per["all"] = sum(per.values(), Counts())
    return per


def table(records: list[dict], title: str) -> None:
    """Correct / wrong shares per variant and entity type, pooled over the records; for a
    variant made of only some pairs, the last column is the pairs as generated, those pairs
    alone (the comparison the check asks for)."""
    print(f"\n{title} ({len(records)} pairs)")
    head = "".join(f"{k + ' ok/wrong':>20}" for k in (*KINDS, "all"))
    print(f"{'variant':<18}{head}{'s/pair':>8}{'as is, same pairs':>20}")
    for v in VARIANTS:
        kept = [r for r in records if "counts" in r.get(v, {})]
        if not kept:
            continue
        per = _pooled([r[v] for r in kept])
        cells = "".join(f"{_pair_text(_share(per[k])):>20}" for k in (*KINDS, "all"))
        secs = np.mean([r[v]["seconds"] for r in kept])
        same = ""
        if len(kept) != len(records):
            same = f"{_pair_text(_share(_pooled([r['as is'] for r in kept])['all'])):>20}"
        print(f"{v + (f' ({len(kept)})' if len(kept) != len(records) else ''):<18}{cells}{secs:>8.2f}{same}")


def timing(revisions: Path) -> None:
    print("registration time on the revision pairs (2 cores; read = both files)")
    print(
        f"{'pair':<44}{'faces':>7}{'read s':>8}{'in place s':>11}{'%':>6}"
        f"{'turned s':>10}{'+place s':>14}{'%':>6}  found"
    )
    tot = np.zeros(4)
    for d in sorted(x for x in revisions.iterdir() if (x / "old.step").exists()):
        old, new = load(d / "old.step"), load(d / "new.step")
        read = old.timings["read"] + new.timings["read"]
        t0 = time.perf_counter()
        register(old, new)
        t1 = time.perf_counter()
        turned = from_shape(moved(new.shape, random_motion(np.random.default_rng(0), 2 * new.size())))
        t2 = time.perf_counter()
        a = register(old, turned)
        t3 = time.perf_counter()
        if a.applied:
            placed(old, a.matrix)
        t4 = time.perf_counter()
        row = np.array([read, t1 - t0, t3 - t2, t4 - t3])
        tot += row
        print(
            f"{d.name[:44]:<44}{new.counts()['faces']:>7}{read:>8.2f}{row[1]:>11.3f}{100 * row[1] / read:>6.1f}"
            f"{row[2]:>10.3f}{row[3]:>14.3f}{100 * (row[2] + row[3]) / read:>6.0f}  {a.how}"
        )
    print(
        f"{'all':<44}{'':>7}{tot[0]:>8.2f}{tot[1]:>11.3f}{100 * tot[1] / tot[0]:>6.1f}{tot[2]:>10.3f}"
        f"{tot[3]:>14.3f}{100 * (tot[2] + tot[3]) / tot[0]:>6.0f}"
    )


def report(records: list[dict], title: str) -> None:
    """The tables and alignment counts of one set of pairs."""
    table(records, title)
    how = {r["pair"]: r["turned"].get("alignment") for r in records}
    by = {r["pair"]: r["turned"].get("by") for r in records}
    print("\nturned: alignment " + ", ".join(f"{h} {list(how.values()).count(h)}" for h in sorted(set(how.values()))))
    shape = sorted(p for p, h in how.items() if h == "found" and by[p] == "shape")
    if shape:
        print(f"  found from the whole shape: {len(shape)} ({', '.join(shape)})")
    for h in sorted(set(how.values()) - {"found"}):
        print(f"  {h}: {', '.join(sorted(p for p, x in how.items() if x == h))}")
    found = [r for r in records if how[r["pair"]] == "found"]
    if len(found) < len(records):
        table(found, "the same on the pairs whose turned motion was found")
    decided = [r for r in records if how[r["pair"]] != "ambiguous"]
    if len(decided) < len(records):
        # issue 17's check: the symmetric parts are to be reported ambiguous, the rest matched
        table(decided, "the same on the pairs not reported ambiguous (found or left in place)")
    for v in ("B-spline", "split", "IGES"):
        skipped = [r[v]["skipped"] for r in records if "skipped" in r.get(v, {})]
        if skipped:
            print(f"{v}: {len(skipped)} pairs left out ({'; '.join(sorted(set(skipped)))})")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--revisions", default=str(ROOT.parent / "shared" / "revisions"))
    ap.add_argument(
        "--dataset",
        action="append",
        help="dataset folder (repeat for several: each is reported, then all pooled; default data/complete)",
    )
    ap.add_argument("--split", default="test")
    ap.add_argument("--per-part", type=int, default=2)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--out", default=str(ROOT / "runs" / "registration"))
    ap.add_argument("--limit", type=int, default=None, help="first N pairs of each dataset only")
    ap.add_argument("--skip-timing", action="store_true")
    args = ap.parse_args()
    if not args.skip_timing:
        timing(Path(args.revisions))
    pooled, names, total_parts = [], [], 0
    for dataset in args.dataset or [str(ROOT / "data" / "complete")]:
        jobs = pair_jobs(dataset, args.split, args.per_part)[: args.limit]
        parts = len({Path(j[0]).name.rsplit("-", 1)[0] for j in jobs})
        records = run_pairs(jobs, Path(args.out) / f"{Path(dataset).name}-{args.split}.jsonl", args.workers)
        report(records, f"{DEFAULT_METHOD} on {parts} {args.split} parts of {dataset}, % of updated entities")
        pooled += records
        names.append(Path(dataset).name)
        total_parts += parts
    if len(names) > 1:
        print("\n" + "=" * 100)
        every = f"all {total_parts} {args.split} parts ({' + '.join(names)})"
        report(pooled, f"{DEFAULT_METHOD} on {every}, % of updated entities")


if __name__ == "__main__":
    main()
