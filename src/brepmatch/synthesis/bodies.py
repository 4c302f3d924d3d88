"""Multi-body pairs with ground truth, composed from a single-body dataset's pairs
(``brepmatch generate-bodies``).

Each pair holds 3–7 bodies, every one from another source part of one split (so a held-out
split stays held out), each with a role:

* ``edited``: a single-body pair's original and updated part (the generator's edits, its truth);
* ``unchanged``: a part in both files, in the same place;
* ``moved``: a part in both files, moved on its own (turned and shifted out of the row);
* ``removed`` / ``added``: a part in one file only;
* ``twice``: a part placed twice in both files, in the same places (instances of one part);
* ``edited-moved`` (only with ``edited_moved``): an edited part that also moved on its own.

Every pair has an edited, an unchanged and a moved body (and with ``edited_moved`` an edited
and moved one); the rest are drawn, 3-7 bodies in all. Bodies stand in a
row, each turned at random. Each pair is written in two encodings, as two datasets:
``OUT/assembly`` (a STEP assembly: a named product per part, a named instance per body) and
``OUT/multisolid`` (the same solids in one plain compound, no product tree). The truth is
composed per body through exact matches between each written body and its source part, and is
refused (the pair skipped) unless those are complete. ``truth.json`` also lists the body pairs
(``body_truth``). Resumable: finished pairs are kept; pairs appear atomically.
"""

from __future__ import annotations

import json
import shutil
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

import numpy as np
from tqdm import tqdm

from brepmatch.errors import BadInputError
from brepmatch.kernel.io import read_shape, write_step
from brepmatch.kernel.ops import compound
from brepmatch.kernel.placement import moved
from brepmatch.kernel.xde import write_step_assembly
from brepmatch.loading.part import Part, body_part, load, placed
from brepmatch.matching.alignment import random_motion
from brepmatch.matching.exact import exact_match
from brepmatch.matching.result import read_json, write_json_atomic
from brepmatch.synthesis.dataset import truth_document
from brepmatch.vocabulary import KINDS

Role = Literal["edited", "unchanged", "moved", "removed", "added", "twice", "edited-moved"]
#: the roles whose updated body is the source pair's updated part
EDITED: tuple[Role, ...] = ("edited", "edited-moved")
ENCODINGS = ("assembly", "multisolid")
#: the gap between neighbours in the row, of the larger one's size
GAP = 0.6


@dataclass(frozen=True)
class Slot:
    """One body of a composed pair: its role, its source pair folder, and where it stands in the
    original and the updated file (4×4, mm; None where it is absent)."""

    role: Role
    source: Path
    before: np.ndarray | None
    after: np.ndarray | None


def _roles(rng: np.random.Generator, edited_moved: bool = False) -> list[Role]:
    """An edited, an unchanged and a moved body (and an edited and moved one), then more of any
    role, 3-7 in all."""
    extra: tuple[Role, ...] = ("removed", "added", "twice", "edited", "unchanged", "moved")
    roles: list[Role] = ["edited", "unchanged", "moved"]
    if edited_moved:
        roles.append("edited-moved")
    roles += [extra[int(i)] for i in rng.integers(len(extra), size=int(rng.integers(0, 8 - len(roles))))]
    return roles


def plan(
    sources: list[Path],
    rng: np.random.Generator,
    frame: Callable[[Path], tuple[np.ndarray, float]],
    edited_moved: bool = False,
) -> list[Slot]:
    """The bodies of one pair: roles drawn, each from another source pair, placed in a row.
    ``frame(source)``: the centre (mm) and box diagonal (mm) of a source's original."""
    roles = _roles(rng, edited_moved)
    picked = rng.choice(len(sources), size=len(roles), replace=False)
    slots: list[Slot] = []
    x = 0.0
    for role, k in zip(roles, picked):
        src = sources[int(k)]
        centre, size = frame(src)
        for _ in range(2 if role == "twice" else 1):
            here = random_motion(rng, 0.0)  # turned about its own centre, then set in the row
            here[:3, 3] = np.array([x + size / 2, 0.0, 0.0]) - here[:3, :3] @ centre
            x += size * (1 + GAP)
            after = here
            if role in ("moved", "edited-moved"):  # out of the row and turned: nobody takes its place
                shift = random_motion(rng, size)
                centre_now = here[:3, :3] @ centre + here[:3, 3]
                shift[:3, 3] += centre_now - shift[:3, :3] @ centre_now + (0.0, 0.0, 2.5 * size)
                after = shift @ here
            slots.append(Slot(role, src, None if role == "added" else here, None if role == "removed" else after))
    return slots


def _side_shapes(slots: list[Slot], side: str) -> list[tuple[Slot, str, Any, np.ndarray]]:
    """(slot, product name, shape, placement) of every body on one side, in file order."""
    out = []
    for s in slots:
        at = s.before if side == "original" else s.after
        if at is None:
            continue
        name = "updated.step" if side == "updated" and s.role in EDITED else "original.step"
        out.append((s, s.source.name, read_shape(s.source / name, "step"), at))
    return out


def _write(items: list[tuple[Slot, str, Any, np.ndarray]], encoding: str, path: Path, title: str) -> None:
    if encoding == "assembly":
        products: dict[str, int] = {}
        parts: list[tuple[str, Any]] = []
        instances: list[tuple[int, str, np.ndarray]] = []
        for k, (_, name, shape, at) in enumerate(items):
            if name not in products:
                products[name] = len(parts)
                parts.append((name, shape))
            instances.append((products[name], f"{name}:{k + 1}", at))
        write_step_assembly(title, parts, instances, path)
    else:
        write_step(compound(*(moved(shape, at) for _, _, shape, at in items)), path, fixed_time=True)


def _local(whole: Part, k: int, source: Part, at: np.ndarray | None) -> dict[str, np.ndarray] | None:
    """Per entity type, the whole part's index of each entity of ``source`` as body ``k`` of
    ``whole`` placed at ``at``; None unless exact matching pairs every entity."""
    view = body_part(whole, k)
    if at is None:
        return None
    found = exact_match(placed(source, at), view.part)
    out: dict[str, np.ndarray] = {}
    for kind in KINDS:
        got = found.mapping(kind)
        if len(got) != source.counts()[kind] or len(got) != view.part.counts()[kind]:
            return None
        at_whole = np.full(source.counts()[kind], -1, dtype=np.int64)
        for i, j in got.items():
            at_whole[i] = view.of(kind)[j]
        out[kind] = at_whole
    return out


def _truth(
    slots: list[Slot], orig: Part, upd: Part, loaded: dict[Path, tuple[Part, Part, dict[str, Any]]]
) -> dict[str, Any] | None:
    """The composed truth of one written pair, or None when a body cannot be traced."""
    rows: dict[str, list[dict[str, Any]]] = {k: [] for k in KINDS}
    bodies: list[dict[str, Any]] = []
    ka = kb = 0
    for s in slots:
        a_src, b_src, src_truth = loaded[s.source]
        ia = ib = None
        if s.before is not None:
            ia, ka = ka, ka + 1
        if s.after is not None:
            ib, kb = kb, kb + 1
        bodies.append({"original": ia, "updated": ib, "role": s.role, "source": s.source.name})
        if ia is None or ib is None:
            continue
        ma = _local(orig, ia, a_src, s.before)
        mb = _local(upd, ib, b_src if s.role in EDITED else a_src, s.after)
        if ma is None or mb is None:
            return None
        for kind in KINDS:
            if s.role in EDITED:
                pairs = [(int(r["original"]), int(r["updated"]), r) for r in src_truth.get(kind, [])]
            else:
                pairs = [(i, i, {}) for i in range(len(ma[kind]))]
            for i, j, r in pairs:
                entry = {"original": int(ma[kind][i]), "updated": int(mb[kind][j]), "score": 1.0, "source": "truth"}
                if r.get("also"):
                    entry["also"] = [int(mb[kind][x]) for x in r["also"]]
                rows[kind].append(entry)
    if ka != len(orig.bodies) or kb != len(upd.bodies):
        return None
    return {**rows, "body_truth": bodies}


def _frame(src: Path, loaded: dict[Path, tuple[Part, Part, dict[str, Any]]]) -> tuple[np.ndarray, float]:
    """A source pair loaded once (kept in ``loaded``): its original's box centre and diagonal."""
    if src not in loaded:
        a = load(src / "original.step", isolate=False, workers=1)
        b = load(src / "updated.step", isolate=False, workers=1)
        loaded[src] = (a, b, read_json(src / "truth.json")[1])
    box = loaded[src][0].features.bbox()
    return (box[:3] + box[3:]) / 2, loaded[src][0].size()


def _write_pair(
    slots: list[Slot], loaded: dict[Path, tuple[Part, Part, dict[str, Any]]], final: Path, encoding: str, title: str
) -> int:
    """Write one pair of one encoding into ``final`` (atomically); 1 when written or already
    there, 0 when a body could not be traced (nothing is left behind)."""
    if (final / "truth.json").exists():
        return 1
    tmp = final.with_name(f".{final.name}.partial")
    shutil.rmtree(tmp, ignore_errors=True)
    tmp.mkdir(parents=True)
    for side, name in (("original", "original.step"), ("updated", "updated.step")):
        _write(_side_shapes(slots, side), encoding, tmp / name, title)
    orig = load(tmp / "original.step", isolate=False, workers=1)
    upd = load(tmp / "updated.step", isolate=False, workers=1)
    rows = _truth(slots, orig, upd, loaded)
    if rows is None:
        shutil.rmtree(tmp, ignore_errors=True)
        return 0
    write_json_atomic(truth_document(rows, orig, upd), tmp / "truth.json")
    shutil.rmtree(final, ignore_errors=True)
    tmp.rename(final)
    return 1


def compose(
    dataset: str,
    out: str,
    split: str = "test",
    count: int = 40,
    seed: int = 0,
    progress: bool = True,
    edited_moved: bool = False,
) -> dict[str, int]:
    """Write ``count`` multi-body pairs from ``dataset``'s ``split`` into ``out/assembly`` and
    ``out/multisolid`` (see the module); returns pairs written per encoding. ``edited_moved``:
    every pair also has a body both edited and moved on its own."""
    root = Path(dataset)
    try:
        ids = json.loads((root / "splits.json").read_text())[split]
    except (OSError, KeyError, ValueError):
        raise BadInputError(f"no split {split!r} in its splits.json", dataset) from None
    by_part: dict[str, Path] = {}
    for pid in sorted(ids):  # one pair per source part: every body of a file from another part
        by_part.setdefault(pid.rsplit("-", 1)[0], root / "pairs" / pid)
    sources = sorted(by_part.values())
    if len(sources) < 7:
        raise BadInputError(f"split {split!r} has {len(sources)} source parts; 7 are needed", dataset)
    done = {e: 0 for e in ENCODINGS}
    loaded: dict[Path, tuple[Part, Part, dict[str, Any]]] = {}
    for k in tqdm(range(count), unit="pair", disable=not progress, desc="generate-bodies"):
        pid = f"bodies-{split}-{k:03d}"
        if all((Path(out) / e / "pairs" / pid / "truth.json").exists() for e in ENCODINGS):
            done = {e: n + 1 for e, n in done.items()}
            continue
        rng = np.random.default_rng([seed, k])
        slots = plan(sources, rng, lambda src: _frame(src, loaded), edited_moved)
        for e in ENCODINGS:
            done[e] += _write_pair(slots, loaded, Path(out) / e / "pairs" / pid, e, f"rig {k}")
    for e in ENCODINGS:
        pairs = sorted(p.name for p in (Path(out) / e / "pairs").glob("bodies-*") if (p / "truth.json").exists())
        write_json_atomic({split: pairs}, Path(out) / e / "splits.json")
    return done
