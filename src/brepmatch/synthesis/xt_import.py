"""Import released XT variation pairs (``BrepsWithReference/*.x_t``, ``Matches/*.json``) as a dataset.

Each ``Matches/NAMEV0k.json`` pairs ``NAMEV0.x_t`` (original) with ``NAMEVk.x_t`` (updated);
its entries ``{"val1": ID0, "val2": IDk}`` are ``BTI/ExportId`` attribute values. A pair of
ids found on entities of the same type becomes a true match; every other entity has no true
match. Both parts are written as STEP and the truth is carried through that round trip
(confirmed geometrically), so indices are those ``brepmatch inspect`` gives for the STEP
files. Every pair goes to the ``test`` split; pairs that cannot be converted are listed in
``dataset.json`` with the reason. With ``all_pairs`` every two variations Vi, Vj of a model
are paired too, their truth composed through the V0 ids both descend from.
"""

from __future__ import annotations

import json
import shutil
import time
from dataclasses import dataclass
from itertools import combinations
from pathlib import Path
from typing import Any

from tqdm import tqdm

from brepmatch import __version__
from brepmatch.errors import BadInputError
from brepmatch.kernel.io import write_step
from brepmatch.loading.part import Part, load
from brepmatch.loading.xt import ID_ATTRIBUTE
from brepmatch.matching.result import FORMAT, TRUTH_VERSION, write_json_atomic
from brepmatch.settings import ReadLimits
from brepmatch.synthesis.variation import Rejected, round_trip_map
from brepmatch.vocabulary import KINDS


def _ids(part: Part) -> dict[str, dict[str, list[int]]]:
    """Per kind, each id's entities: one, or the pieces of an XT edge a repair split."""
    out: dict[str, dict[str, list[int]]] = {}
    for kind in KINDS:
        table: dict[str, list[int]] = {}
        for i, attrs in enumerate((part.attributes or {}).get(kind, [])):
            v = attrs.get(ID_ATTRIBUTE)
            if isinstance(v, str):
                table.setdefault(v, []).append(i)
        out[kind] = table
    return out


def unlabelled(part: Part) -> dict[str, list[int]]:
    """Per kind, the entities without an id: the released truth says nothing about them."""
    return {
        k: [i for i, a in enumerate((part.attributes or {}).get(k, [])) if not isinstance(a.get(ID_ATTRIBUTE), str)]
        for k in KINDS
    }


def split_pieces(part: Part) -> dict[str, list[list[int]]]:
    """Per kind, ``[piece, first piece]`` for every piece but the first of an XT entity that a
    repair split (only edges are ever split): a match to any piece is a match to the entity."""
    return {k: [[i, pieces[0]] for pieces in table.values() for i in pieces[1:]] for k, table in _ids(part).items()}


def truth_rows(
    original: Part, updated: Part, entries: list[dict[Any, Any]]
) -> tuple[dict[str, list[dict[Any, Any]]], dict[Any, Any]]:
    """Truth rows per kind in the two parts' own indices, and counts of unusable entries.

    An updated XT edge split into pieces is one truth row: the first piece scored, the
    others listed in ``also``."""
    io, iu = _ids(original), _ids(updated)
    rows: dict[str, list[dict[Any, Any]]] = {k: [] for k in KINDS}
    used: dict[str, tuple[set[int], set[int]]] = {k: (set(), set()) for k in KINDS}
    stats = {"pairs_listed": len(entries), "not_found": 0, "type_mismatch": 0, "duplicate": 0}
    for e in entries:
        a, b = str(e.get("val1")), str(e.get("val2"))
        ka = [k for k in KINDS if a in io[k]]
        kb = [k for k in KINDS if b in iu[k]]
        if not ka or not kb:
            stats["not_found"] += 1
            continue
        if ka[0] != kb[0]:
            stats["type_mismatch"] += 1
            continue
        k = ka[0]
        i, (j, *more) = io[k][a][0], iu[k][b]
        if i in used[k][0] or j in used[k][1]:
            stats["duplicate"] += 1
            continue
        used[k][0].add(i)
        used[k][1].add(j)
        row = {"original": i, "updated": j, "score": 1.0, "source": "truth"}
        if more:
            row["also"] = list(more)
        rows[k].append(row)
    return rows, stats


def _mapped(rows: dict[Any, Any], map_o: dict[Any, Any], map_u: dict[Any, Any]) -> dict[Any, Any]:
    def one(k: str, r: dict[Any, Any]) -> dict[Any, Any]:
        out = {**r, "original": int(map_o[k][r["original"]]), "updated": int(map_u[k][r["updated"]])}
        if "also" in r:
            out["also"] = sorted(int(map_u[k][j]) for j in r["also"])
        return out

    return {k: sorted((one(k, r) for r in rows[k]), key=lambda r: r["updated"]) for k in KINDS}


@dataclass(frozen=True)
class PairSource:
    """One pair to import: its id, the model it comes from, both files and its id pairs."""

    pair: str
    model: str
    original: Path
    updated: Path
    matches: str  # the Matches file(s) the id pairs come from
    entries: list[dict[Any, Any]]
    via: Path | None = None  # V0, for a pair of two variations (its truth composed through V0)


def _released(matches: Path) -> dict[str, dict[int, list[dict[Any, Any]]]]:
    """Per model (the file stem before ``V0k``), per variation k, the released id pairs."""
    out: dict[str, dict[int, list[dict[Any, Any]]]] = {}
    for m in sorted(matches.glob("*.json")):
        stem = m.stem
        if len(stem) < 4 or stem[-3:-1] != "V0" or not stem[-1].isdigit() or stem[-1] == "0":
            continue
        out.setdefault(stem[:-3], {})[int(stem[-1])] = list(json.loads(m.read_text()).values())
    return out


def composed(to_i: list[dict[Any, Any]], to_j: list[dict[Any, Any]]) -> list[dict[Any, Any]]:
    """Id pairs of Vi -> Vj from the released V0 -> Vi and V0 -> Vj pairs: an entity of Vi and
    one of Vj are the same when both descend from the same V0 entity. Entities that are new
    in Vi or in Vj (no V0 ancestor) get no partner here (see :func:`new_in_both`)."""
    via_i = {str(e.get("val1")): str(e.get("val2")) for e in to_i}
    return [{"val1": via_i[a], "val2": str(e.get("val2"))} for e in to_j if (a := str(e.get("val1"))) in via_i]


def new_in_both(vi: Part, vj: Part, v0: Part) -> list[dict[Any, Any]]:
    """Id pairs for entities that two variations both added: the exporter keeps an entity's id
    across versions, so an id on Vi and Vj that V0 does not have is one new entity in both
    (e.g. a face made by the same feature in both edits)."""
    ids = [{x for table in _ids(p).values() for x in table} for p in (vi, vj, v0)]
    return [{"val1": x, "val2": x} for x in sorted((ids[0] & ids[1]) - ids[2])]


def _pairs(folder: Path, all_pairs: bool = False) -> list[PairSource]:
    """The pairs under ``folder``: V0 -> Vk for every released ``Matches/NAMEV0k.json``, and
    with ``all_pairs`` also Vi -> Vj (i < j) composed through V0 (pair id ``NAMEVij``)."""
    breps, matches = folder / "BrepsWithReference", folder / "Matches"
    if not breps.is_dir() or not matches.is_dir():
        raise BadInputError("expected BrepsWithReference/ and Matches/ folders", str(folder))
    out = []
    for base, maps in _released(matches).items():
        for k, entries in maps.items():
            out.append(
                PairSource(
                    f"{base}V0{k}",
                    base,
                    breps / f"{base}V0.x_t",
                    breps / f"{base}V{k}.x_t",
                    f"{base}V0{k}.json",
                    entries,
                )
            )
        if all_pairs:
            for i, j in combinations(sorted(maps), 2):
                out.append(
                    PairSource(
                        f"{base}V{i}{j}",
                        base,
                        breps / f"{base}V{i}.x_t",
                        breps / f"{base}V{j}.x_t",
                        f"{base}V0{i}.json+{base}V0{j}.json",
                        composed(maps[i], maps[j]),
                        via=breps / f"{base}V0.x_t",
                    )
                )
    return sorted(out, key=lambda p: p.pair)


def _step_copy(part: Part, path: Path) -> tuple[Part, dict[Any, Any]]:
    write_step(part.shape, path, fixed_time=True)
    disk = load(path, isolate=False, workers=1)
    return disk, round_trip_map(part, disk)


class _Parts:
    """Parts read once per file: a loaded :class:`Part`, or the one-line reason it is not."""

    def __init__(self, limits: ReadLimits) -> None:
        self.limits = limits
        self.cache: dict[Path, Part | str] = {}

    def __call__(self, p: Path) -> Part | str:
        if p not in self.cache:
            try:
                self.cache[p] = load(p, limits=self.limits) if p.exists() else "file missing"
            except BadInputError as exc:
                self.cache[p] = str(exc)
        return self.cache[p]


def _truth_file(
    o: Part, u: Part, od: Part, ud: Part, rows: dict[Any, Any], mo: dict[Any, Any], mu: dict[Any, Any]
) -> dict[Any, Any]:
    """The truth file of one imported pair (``od``, ``ud``: the STEP copies; ``mo``, ``mu``:
    index maps onto them)."""
    head = lambda p, name: {"path": name, "sha256": p.sha256, **p.counts()}  # noqa: E731
    return {
        "format": FORMAT,
        "version": TRUTH_VERSION,
        "original": head(od, "original.step"),
        "updated": head(ud, "updated.step"),
        "method": "truth",
        "threshold": None,
        **_mapped(rows, mo, mu),
        # additive to the SPEC's matches form: entities without an id, left out of scoring
        "unlabelled": {
            side: {k: sorted(int(m[k][i]) for i in ids) for k, ids in unlabelled(p).items()}
            for side, p, m in (("original", o, mo), ("updated", u, mu))
        },
        # likewise: pieces of one original XT edge that a repair split (the updated
        # side's pieces are in their truth row's "also")
        "split_original": {
            k: [[int(mo[k][i]), int(mo[k][j])] for i, j in rows_] for k, rows_ in split_pieces(o).items()
        },
    }


def _import_one(ps: PairSource, parts: _Parts, root: Path) -> tuple[dict[Any, Any], Part] | str:
    """Write one pair's folder (atomically: built beside it, then renamed); returns its truth
    and the updated part's STEP copy, or the reason it was not imported."""
    o, u = parts(ps.original), parts(ps.updated)
    v0 = parts(ps.via) if ps.via else None
    read = ((ps.original, o), (ps.updated, u), (ps.via, v0))
    bad = [f"{p.name[-8:]}: {x.split(': ', 1)[-1]}" for p, x in read if p is not None and isinstance(x, str)]
    if bad or isinstance(o, str) or isinstance(u, str) or isinstance(v0, str):
        return "; ".join(bad)
    pdir, tmp = root / "pairs" / ps.pair, root / "pairs" / f".{ps.pair}.tmp"
    shutil.rmtree(tmp, ignore_errors=True)
    tmp.mkdir(parents=True)
    try:
        rows, stats = truth_rows(o, u, ps.entries + (new_in_both(o, u, v0) if v0 is not None else []))
        od, mo = _step_copy(o, tmp / "original.step")
        ud, mu = _step_copy(u, tmp / "updated.step")
    except (Rejected, ValueError, OSError, BadInputError) as exc:
        shutil.rmtree(tmp, ignore_errors=True)
        return f"STEP copy: {exc}" if isinstance(exc, Rejected) else str(exc)
    truth = _truth_file(o, u, od, ud, rows, mo, mu)
    write_json_atomic(truth, tmp / "truth.json")
    edits = {"source": "xt", "original": ps.original.name, "updated": ps.updated.name}
    write_json_atomic({**edits, "matches": ps.matches, "model": ps.model, "ids": stats}, tmp / "edits.json")
    shutil.rmtree(pdir, ignore_errors=True)
    tmp.rename(pdir)
    return truth, ud


def import_pairs(
    folder: str, out: str, progress: bool = True, all_pairs: bool = False, limits: ReadLimits = ReadLimits()
) -> dict[Any, Any]:
    """Convert every pair under ``folder`` into the dataset ``out`` (each file read within
    ``limits``); returns the dataset card.

    ``all_pairs``: also every Vi -> Vj between two variations of a model (truth composed
    through V0). The card's ``models`` maps each imported pair to its source model, so
    folds can be drawn by model."""
    src, root = Path(folder), Path(out)
    pairs = _pairs(src, all_pairs)
    if not pairs:
        raise BadInputError("no Matches/*V0k.json files", folder)
    (root / "pairs").mkdir(parents=True, exist_ok=True)
    done, failed, models = [], [], {}
    t0 = time.perf_counter()
    parts = _Parts(limits)

    totals = {k: [0, 0] for k in KINDS}
    for ps in tqdm(pairs, desc="import", unit="pair", disable=not progress):
        got = _import_one(ps, parts, root)
        if isinstance(got, str):
            failed.append({"pair": ps.pair, "reason": got})
            continue
        truth, ud = got
        for k in KINDS:
            totals[k][0] += ud.counts()[k]
            totals[k][1] += len(truth[k])
        done.append(ps.pair)
        models[ps.pair] = ps.model
    write_json_atomic({"train": [], "val": [], "test": done}, root / "splits.json")
    card = {
        "generator": f"brepmatch {__version__} import-xt-pairs",
        "recipe": "xt-import",
        "source": str(src),
        "pairs": len(done),
        "pairs_listed": len(pairs),
        "all_pairs": all_pairs,
        "failed": failed,
        "share_with_true_match": {k: round(totals[k][1] / max(totals[k][0], 1), 4) for k in KINDS},
        "models": models,
        "seconds": round(time.perf_counter() - t0, 1),
    }
    write_json_atomic(card, root / "dataset.json")
    return card
