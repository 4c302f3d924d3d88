"""One variation of a source part: draw edits, apply them with history, validate, and turn the
composed history into ground truth on the indices of the written STEP files."""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from brepmatch.features import layout
from brepmatch.kernel import ops
from brepmatch.kernel.history import History
from brepmatch.loading.part import Part, from_shape
from brepmatch.matching.exact import Tolerances, exact_match
from brepmatch.synthesis import edits as ed
from brepmatch.synthesis.pattern_edits import PATTERNS
from brepmatch.vocabulary import KINDS

if TYPE_CHECKING:
    from brepmatch.kernel.types import Shape

#: mm: the finest δ the STEP round-trip check uses (small parts give a smaller default δ)
ROUND_TRIP_DELTA_FLOOR = 1e-3

#: volume may change by at most this fraction of the original's (per dataset recipe: direct
#: edits move faces and stretch the part by up to a few times its extent, as the released
#: variations do: their total face area changes by up to 39 times; grow pulls a thin plate as
#: thick as the part is long, a volume 80 times the plate's)
MAX_VOLUME_CHANGE = {"complete": 0.6, "direct": 16.0, "across": 16.0, "grow": 100.0, "flush": 100.0}
#: and by at least this (else the edit did nothing)
MIN_VOLUME_CHANGE = 1e-5
TRIES_PER_EDIT = 4


#: every family of edits a plan draws from: those of :mod:`.edits` and the pattern edits
FAMILIES: dict[str, dict[str, Any]] = {**ed.FAMILIES, "patterns": PATTERNS}


class Rejected(Exception):
    """The variation is not kept; the message is the reason recorded in dataset.json."""


@dataclass
class Variation:
    shape: Shape
    history: History
    part: Part  # the loaded result (graph and features of ``shape``)
    edits: list[dict[Any, Any]] = field(default_factory=list)


def plan(recipe: str, rng: np.random.Generator) -> list[str]:
    """The families of edits for one variation of dataset recipe ``recipe``."""
    if recipe == "geometric":
        return ["geometric"] * int(rng.integers(1, 4))
    if recipe == "constructive":
        return ["constructive"] * int(rng.integers(1, 4))
    if recipe == "complete":
        return ["geometric"] * int(rng.integers(1, 4)) + ["constructive"] * int(rng.integers(1, 4))
    if recipe == "direct":
        return ["direct"] * int(rng.integers(1, 5)) + ["constructive"] * int(rng.integers(0, 3))
    if recipe == "across":  # direct, then sketches that may reach past a face (split it, remove corners)
        return ["direct"] * int(rng.integers(1, 5)) + ["across"] * int(rng.integers(1, 4))
    if recipe == "grow":  # as across, the direct moves as large as the part (a thin plate made a block)
        return ["grow"] * int(rng.integers(1, 5)) + ["across"] * int(rng.integers(0, 3))
    if recipe == "flush":  # grow's moves, then faces made flush with others (faces lost and merged)
        return (
            ["grow"] * int(rng.integers(1, 4))
            + ["flush"] * int(rng.integers(1, 3))
            + ["across"] * int(rng.integers(0, 3))
        )
    if recipe == "patterns":  # a pattern of holes edited as one, then perhaps a plain edit elsewhere
        return ["patterns"] + ["geometric"] * int(rng.integers(0, 2))
    raise ValueError(f"unknown dataset recipe {recipe!r}")


def make_variation(source: Part, recipe: str, rng: np.random.Generator, throwaway: bool = False) -> Variation:
    """Apply the planned edits to ``source``; raises :class:`Rejected` with the reason.

    Kernel operations may retouch sub-shapes they keep, so edits run on a deep copy of the
    source, unless ``throwaway`` says this process ends with the variation (the generator
    forks one per variation) and the source may be used directly.
    """
    hist = History(source.index)
    if throwaway:
        shape, part = source.shape, source
    else:
        shape, modified = ops.copy(source.shape)
        hist.apply(shape, modified, renames=True)
        part = from_shape(shape)
    done: list[dict[Any, Any]] = []
    v0 = ops.volume(shape)
    for family in plan(recipe, rng):
        table = FAMILIES[family]
        names = sorted(table)
        weights = np.array([ed.WEIGHTS.get(family, {}).get(n, 1.0) for n in names])
        last = "no edit applies"
        for _ in range(TRIES_PER_EDIT):
            name = str(rng.choice(names, p=weights / weights.sum()))
            trial = hist.copy()
            try:
                new, params = table[name](shape, part, rng, trial)
            except (ed.EditFailed, ops.OpFailed) as exc:
                last = f"{name}: {exc}"
                continue
            except Exception as exc:  # noqa: BLE001 - the kernel throws on odd geometry
                last = f"{name}: kernel error {type(exc).__name__}"
                continue
            if ops.solid_count(new) != 1:
                last = f"{name}: result is {ops.solid_count(new)} solids"
                continue
            if not ops.is_valid(new):
                last = f"{name}: invalid result"
                continue
            try:
                part = from_shape(new)
            except Exception as exc:  # noqa: BLE001
                last = f"{name}: result unreadable ({type(exc).__name__})"
                continue
            shape, hist = new, trial
            done.append({"edit": name, "family": family, **params})
            break
        else:
            raise Rejected(_reason(last))
    if not done:
        raise Rejected("no edit applies")
    v1 = ops.volume(shape)
    change = abs(v1 - v0) / max(abs(v0), 1e-12)
    if change > MAX_VOLUME_CHANGE.get(recipe, MAX_VOLUME_CHANGE["complete"]):
        raise Rejected("volume changed too much")
    if change < MIN_VOLUME_CHANGE:
        raise Rejected("volume unchanged")
    return Variation(shape=shape, history=hist, edits=done, part=part)


def _reason(last: str) -> str:
    """A countable reason: the edit's name and the kind of failure, without numbers."""

    name, _, why = last.partition(": ")
    why = re.sub(r"\d+", "N", why).strip()
    return f"{name}: {why}" if why else name


def round_trip_map(mem: Part, disk: Part) -> dict[str, np.ndarray]:
    """Index map from a part in memory to the same part read back from its STEP file.

    Confirmed geometrically by exact matching; raises :class:`Rejected` unless every entity
    of both maps one-to-one (the write and read must not change the part).
    """
    if mem.counts() != disk.counts():
        raise Rejected("STEP round trip changed entity counts")
    # δ no finer than 1 µm: a STEP write may re-fit a B-spline edge within kernel tolerance
    delta = max(Tolerances.for_pair(mem, disk).delta, ROUND_TRIP_DELTA_FLOOR)
    m = exact_match(mem, disk, delta=delta)
    out: dict[str, np.ndarray] = {}
    for kind in KINDS:
        pairs = m.pairs(kind)
        n = mem.counts()[kind]
        if len(pairs) != n:
            raise Rejected("STEP round trip not confirmed geometrically")
        a = np.full(n, -1, dtype=np.int64)
        a[pairs[:, 0]] = pairs[:, 1]
        out[kind] = a
    return out


def _sizes(part: Part, kind: str) -> np.ndarray:
    if kind == "faces":
        return part.features.face[:, layout.FACE["area"]][:, 0]
    if kind == "edges":
        return part.features.edge[:, layout.EDGE["length"]][:, 0]
    return np.zeros(part.graph.n_vertices)


def truth(
    source: Part, updated: Part, hist: History, map_orig: dict[Any, Any], map_upd: dict[Any, Any]
) -> dict[str, list[dict[Any, Any]]]:
    """Ground-truth entries per kind, in the written files' indices.

    An entity that exact matching finds unchanged in place is matched to that partner (the
    kernel sometimes rebuilds an entity identically). Otherwise an original entity with
    several images gets the largest (area, length; then lowest index) as its scored match and
    the rest in ``also``. When originals merge into one updated entity, the exact partner wins,
    then the one the kernel kept, then the largest, then the lowest index; the others have no
    match of their own and are listed in the winner's ``merged``.
    """
    images = hist.to_indices(updated.index)
    kept = hist.kept()
    # an entity that sits unchanged in place is the same entity, whatever the kernel rebuilt:
    # exact matches take precedence, the history's other images go to "also"
    same = exact_match(source, updated)
    for kind in KINDS:
        for m in same.of(kind):
            imgs = images[kind][m.original]
            images[kind][m.original] = [m.updated] + [k for k in imgs if k != m.updated]
            kept[kind][m.original] = True
    out: dict[str, list[dict[Any, Any]]] = {}
    for kind in KINDS:
        size_u = _sizes(updated, kind)
        size_o = _sizes(source, kind)
        claims: dict[int, list[int]] = {}
        main: dict[int, int] = {}
        exact = {m.original: m.updated for m in same.of(kind)}
        for i, imgs in enumerate(images[kind]):
            if not imgs:
                continue
            j = exact[i] if i in exact else max(imgs, key=lambda k: (size_u[k], -k))
            main[i] = j
            claims.setdefault(j, []).append(i)
        winners = {}
        for j, origs in claims.items():
            winners[j] = max(origs, key=lambda i: (exact.get(i) == j, kept[kind][i], size_o[i], -i))
        mains = set(winners)
        rows = []
        for j, i in winners.items():
            also = sorted(map_upd[kind][k] for k in images[kind][i] if k != j and k not in mains)
            row: dict[str, Any] = {
                "original": int(map_orig[kind][i]),
                "updated": int(map_upd[kind][j]),
                "score": 1.0,
                "source": "kept" if kept[kind][i] else "modified",
            }
            if also:
                row["also"] = [int(x) for x in also]
            merged = sorted(int(map_orig[kind][k]) for k in claims[j] if k != i)
            if merged:
                row["merged"] = merged
            rows.append(row)
        rows.sort(key=lambda r: r["updated"])
        out[kind] = rows
    return out
