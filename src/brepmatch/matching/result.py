"""Matches between two parts, and the matches file (read, validate, write atomically).

The file format is versioned (``docs/formats.md``; JSON Schema ``matches.schema.json`` beside this
module). Version 4 is written (version 3 and a ``features`` section: what became of each hole,
slot, boss, pocket, fillet chain and pattern, :mod:`brepmatch.matching.feature_changes`);
versions 1 to 3 (and hand-written seeds) are still read.
"""

from __future__ import annotations

import json
import os
import tempfile
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from brepmatch.errors import BadInputError
from brepmatch.matching.alignment import Alignment
from brepmatch.matching.alignment import from_json as alignment_from_json
from brepmatch.matching.feature_changes import feature_changes
from brepmatch.vocabulary import BODY_CHANGES, CHANGES, KINDS, BodyChange, Change, Kind

if TYPE_CHECKING:
    from brepmatch.loading.part import Part

#: entity counts per type of the original and the updated part
Counts = tuple[dict[str, int], dict[str, int]]
FORMAT = "brepmatch.matches"
#: the version written; every version up to it is read
VERSION = 4
#: truth files (datasets) keep the version-1 form: the lists and headers, no summary
TRUTH_VERSION = 1
SCHEMA_PATH = Path(__file__).with_name("matches.schema.json")


@dataclass(frozen=True)
class Match:
    """One original entity matched to one updated entity (indices as the parts are loaded).

    ``also``: further updated entities the original became (a split: one → several);
    ``merged``: further original entities that became the same updated one (several → one);
    ``change``: see :data:`Change` (None until classified).
    """

    original: int
    updated: int
    score: float = 1.0
    source: str = "exact"
    also: tuple[int, ...] = ()
    merged: tuple[int, ...] = ()
    change: Change | None = None


@dataclass(frozen=True)
class BodyPair:
    """One row of the body correspondence: indices into the parts' ``bodies`` (None where the
    side has none), the change, and for an ambiguous body the candidates on the other side.
    ``transform`` (4×4, mm) carries the original body onto the updated one once known."""

    original: int | None
    updated: int | None
    change: BodyChange
    candidates: tuple[int, ...] = ()
    transform: np.ndarray | None = None


@dataclass
class Matches:
    """One-to-one matches per entity type (``faces``, ``edges``, ``vertices``)."""

    faces: list[Match] = field(default_factory=list)
    edges: list[Match] = field(default_factory=list)
    vertices: list[Match] = field(default_factory=list)
    method: str = "exact"
    threshold: float | None = None
    #: the motion put on the original before matching (None: not registered)
    alignment: Alignment | None = None
    #: the body correspondence the entities were matched within (one row per body)
    bodies: list[BodyPair] = field(default_factory=list)

    def of(self, kind: str) -> list[Match]:
        return getattr(self, kind)

    def pairs(self, kind: str) -> np.ndarray:
        """(k, 2) int64 array of (original, updated) indices."""
        return np.array([(m.original, m.updated) for m in self.of(kind)], dtype=np.int64).reshape(-1, 2)

    def mapping(self, kind: str) -> dict[int, int]:
        """original index -> updated index."""
        return {m.original: m.updated for m in self.of(kind)}

    def claimed(self, kind: str, side: str) -> list[int]:
        """Every index of ``side`` (``original``/``updated``) the matches of ``kind`` name,
        ``merged`` and ``also`` included (each once when the matches are one-to-one)."""
        if side == "original":
            return [o for m in self.of(kind) for o in (m.original, *m.merged)]
        return [u for m in self.of(kind) for u in (m.updated, *m.also)]

    def unmatched(self, kind: str, side: str, count: int) -> list[int]:
        """Indices in ``range(count)`` of ``side`` no match of ``kind`` names: ``added`` entities
        of the updated part, ``removed`` ones of the original."""
        named = set(self.claimed(kind, side))
        return [i for i in range(count) if i not in named]

    def check_one_to_one(self, pieces: bool = True) -> None:
        """Raise ValueError if an index appears twice on one side of one entity type, counting
        ``merged`` on the original side and ``also`` on the updated side unless ``pieces`` is
        False (a truth file from a modelling history may give one piece to two originals)."""
        for kind in KINDS:
            for name in ("original", "updated"):
                idx = self.claimed(kind, name) if pieces else [getattr(m, name) for m in self.of(kind)]
                if len(set(idx)) != len(idx):
                    raise ValueError(f"{kind}: an {name} index is matched twice")

    def sorted(self) -> Matches:
        """A copy with each list sorted by updated index (the order files are written in)."""
        out = Matches(method=self.method, threshold=self.threshold, alignment=self.alignment, bodies=list(self.bodies))
        for kind in KINDS:
            setattr(out, kind, sorted(self.of(kind), key=lambda m: (m.updated, m.original)))
        return out

    def summary(self, counts_original: dict[str, int], counts_updated: dict[str, int]) -> list[str]:
        """Lines like 'faces  11/12 matched (exact 5, model 6); 1 added, 0 removed; 1 split'."""
        lines = []
        for kind in KINDS:
            ms = self.of(kind)
            by: dict[str, int] = {}
            for m in ms:
                by[m.source] = by.get(m.source, 0) + 1
            src = ", ".join(f"{k} {v}" for k, v in sorted(by.items()))
            added = len(self.unmatched(kind, "updated", counts_updated[kind]))
            removed = len(self.unmatched(kind, "original", counts_original[kind]))
            more = [
                f"{n} {w}"
                for n, w in ((sum(bool(m.also) for m in ms), "split"), (sum(bool(m.merged) for m in ms), "merged"))
                if n
            ]
            lines.append(
                f"{kind:<9}{len(ms):>6}/{counts_updated[kind]:<6} matched ({src or 'none'}); "
                f"{added} added, {removed} removed" + ("; " + ", ".join(more) if more else "")
            )
        return lines


def _entry(m: Match) -> dict[str, Any]:
    d = {"original": int(m.original), "updated": int(m.updated), "score": round(float(m.score), 6), "source": m.source}
    if m.change is not None:
        d["change"] = m.change
    if m.also:
        d["also"] = [int(x) for x in m.also]
    if m.merged:
        d["merged"] = [int(x) for x in m.merged]
    return d


def summary_counts(
    matches: Matches, counts_original: dict[str, int], counts_updated: dict[str, int]
) -> dict[Kind, dict[str, int]]:
    """Per entity type: matches, their changes, splits and merges, added and removed entities."""
    out = {}
    for kind in KINDS:
        ms = matches.of(kind)
        row = {"matched": len(ms)}
        for c in CHANGES:
            row[c] = sum(m.change == c for m in ms)
        row["split"] = sum(bool(m.also) for m in ms)
        row["merged"] = sum(bool(m.merged) for m in ms)
        row["added"] = len(matches.unmatched(kind, "updated", counts_updated[kind]))
        row["removed"] = len(matches.unmatched(kind, "original", counts_original[kind]))
        out[kind] = row
    return out


def part_header(part: Part) -> dict[str, Any]:
    """The ``original``/``updated`` block of a matches file for a loaded part."""
    c = part.counts()
    head = {
        "path": str(part.path),
        "sha256": part.sha256,
        "faces": c["faces"],
        "edges": c["edges"],
        "vertices": c["vertices"],
    }
    if part.warnings:  # what the reader lost, a sheet read without a solid, ...
        head["warnings"] = list(part.warnings)
    return head


def to_json(matches: Matches, original: Part, updated: Part) -> dict[str, Any]:
    """The matches file (version :data:`VERSION`) for two loaded parts."""
    m = matches.sorted()
    out: dict[str, Any] = {
        "format": FORMAT,
        "version": VERSION,
        "original": part_header(original),
        "updated": part_header(updated),
        "method": m.method,
        "threshold": m.threshold,
    }
    if m.alignment is not None:
        out["transform"] = m.alignment.to_json()
    co, cu = original.counts(), updated.counts()
    out["summary"] = summary_counts(m, co, cu)
    for kind in KINDS:
        out[kind] = [_entry(x) for x in m.of(kind)]
    out["added"] = {k: m.unmatched(k, "updated", cu[k]) for k in KINDS}
    out["removed"] = {k: m.unmatched(k, "original", co[k]) for k in KINDS}
    out["bodies"] = [_body_entry(row, original, updated, m) for row in m.bodies]
    if len(m.bodies) > 1:  # several bodies: each match says which row of ``bodies`` it is in
        row_of = {row.original: k for k, row in enumerate(m.bodies) if row.original is not None}
        for kind in KINDS:
            body_of = body_index(original, kind)
            entries: list[dict[str, Any]] = out[kind]
            for entry in entries:
                entry["body"] = row_of[int(body_of[entry["original"]])]
    out["features"] = [row.to_json() for row in feature_changes(original, updated, m)]
    return out


def body_index(part: Part, kind: Kind) -> np.ndarray:
    """For each entity of ``kind``, the index of the body that holds it."""
    at = np.full(part.counts()[kind], -1, dtype=np.int64)
    for k, body in enumerate(part.bodies):
        at[body.of(kind)] = k
    return at


def _body_side(part: Part, k: int | None) -> dict[str, Any] | None:
    if k is None:
        return None
    b = part.bodies[k]
    return {"index": k, "name": b.name, "instance": list(b.instance)}


def _body_entry(row: BodyPair, original: Part, updated: Part, m: Matches) -> dict[str, Any]:
    """One row of the ``bodies`` section: both sides, the change, the motion between them, the
    candidates of an ambiguous body, and per entity type the matches inside the pair."""
    entry: dict[str, Any] = {
        "original": _body_side(original, row.original),
        "updated": _body_side(updated, row.updated),
        "change": row.change,
    }
    if row.transform is not None:
        entry["transform"] = [[round(float(x), 12) for x in r] for r in row.transform]
    if row.change == "ambiguous":
        entry["candidates"] = list(row.candidates)
    counts: dict[str, dict[str, int]] = {}
    for kind in KINDS:
        mine = set(original.bodies[row.original].of(kind).tolist()) if row.original is not None else set()
        theirs = updated.bodies[row.updated].of(kind) if row.updated is not None else np.zeros(0, dtype=np.int64)
        counts[kind] = {
            "matched": sum(x.original in mine for x in m.of(kind)),
            "original": len(mine),
            "updated": int(len(theirs)),
        }
    entry["summary"] = counts
    return entry


def validate(data: dict[str, Any]) -> None:
    """Check a matches dict against the JSON Schema (``SCHEMA_PATH``); ValueError names the
    first violation. Needs the ``jsonschema`` package (a test dependency)."""
    # a test dependency: only checking a file needs it
    import jsonschema

    schema = json.loads(SCHEMA_PATH.read_text())
    try:
        jsonschema.validate(data, schema)
    except jsonschema.ValidationError as exc:
        where = "/".join(str(p) for p in exc.absolute_path) or "(top)"
        raise ValueError(f"matches file does not follow its schema at {where}: {exc.message}") from None


def write_json_atomic(data: dict[str, Any], path: str | os.PathLike[str]) -> None:
    """Write JSON so that ``path`` either keeps its old content or gets the whole new one."""
    write_bytes_atomic((json.dumps(data, indent=1) + "\n").encode(), path)


def write_bytes_atomic(data: bytes, path: str | os.PathLike[str]) -> None:
    """Write a file so that ``path`` either keeps its old content or gets the whole new one."""
    write_atomic(path, lambda tmp: Path(tmp).write_bytes(data))


def check_writable(path: str | os.PathLike[str]) -> Path:
    """``path`` as a :class:`Path` when a file can be written there: not a folder, and in a
    folder that exists (or can be made) and is writable; :class:`BadInputError` otherwise.
    Checked before the work whose result goes there, not after."""
    p = Path(path)
    if p.is_dir():
        raise BadInputError("is a folder: name a file to write", str(path))
    folder = p.parent
    while not folder.exists() and folder != folder.parent:
        folder = folder.parent
    if not folder.is_dir():
        raise BadInputError(f"cannot write here: {folder} is not a folder", str(path))
    if not os.access(folder, os.W_OK | os.X_OK):
        raise BadInputError(f"cannot write here: no permission to write in {folder}", str(path))
    return p


def write_atomic(path: str | os.PathLike[str], write: Callable[[str], object], suffix: str = "") -> None:
    """Call ``write(tmp)`` for a temporary file beside ``path`` (ending in ``suffix``, for
    writers that choose the format by it), then put it in ``path``'s place: ``path`` keeps its
    old content unless ``write`` finished."""
    p = check_writable(path)
    try:
        p.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=f".{p.name}.", suffix=suffix, dir=p.parent)
    except OSError as exc:
        raise BadInputError(f"cannot write here: {exc.strerror or exc}", str(path)) from None
    os.close(fd)
    try:
        write(tmp)
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)  # mkstemp makes 0600; an output is an ordinary file
        os.replace(tmp, p)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def from_json(data: dict[str, Any], name: str = "matches", counts: Counts | None = None) -> Matches:
    """Parse a matches (or truth, or seeds) dict; check types, ranges and one-to-one.

    ``counts`` (original, updated entity counts) bounds the indices when given.
    Raises :class:`BadInputError` with one line saying what is wrong.
    """
    if not isinstance(data, dict):
        raise BadInputError("not a matches file (expected a JSON object)", name)
    version = data.get("version", 1)
    if not isinstance(version, int) or version > VERSION:
        raise BadInputError(f"matches file version {version!r}: this brepmatch reads versions up to {VERSION}", name)
    out = Matches(method=str(data.get("method", "seed")), threshold=data.get("threshold"))
    if "transform" in data:
        out.alignment = alignment_from_json(data["transform"], name)
    for kind in KINDS:
        rows = data.get(kind, [])
        if not isinstance(rows, list):
            raise BadInputError(f"'{kind}' must be a list", name)
        ms = []
        for r in rows:
            m = _parse_entry(r, kind, name, out.method)
            bad = [i for i in (m.original, *m.merged) if i < 0 or (counts and i >= counts[0][kind])]
            bad += [j for j in (m.updated, *m.also) if j < 0 or (counts and j >= counts[1][kind])]
            if bad:
                raise BadInputError(f"index out of range in '{kind}': {m.original} -> {m.updated}", name)
            ms.append(m)
        setattr(out, kind, ms)
    out.bodies = _parse_bodies(data.get("bodies", []), name)
    try:
        out.check_one_to_one(pieces=out.method != "truth")
    except ValueError as exc:
        raise BadInputError(str(exc), name) from None
    return out


def _parse_bodies(rows: Any, name: str) -> list[BodyPair]:
    """The ``bodies`` section (version 3); :class:`BadInputError` names what is wrong."""
    if not isinstance(rows, list):
        raise BadInputError("'bodies' must be a list", name)
    out = []
    for r in rows:
        try:
            sides = [None if r[k] is None else int(r[k]["index"]) for k in ("original", "updated")]
            change = r["change"]
            transform = np.asarray(r["transform"], dtype=float) if "transform" in r else None
            candidates = tuple(int(x) for x in r.get("candidates", ()))
        except (KeyError, TypeError, ValueError):
            raise BadInputError(f"bad entry in 'bodies': {json.dumps(r)[:80]}", name) from None
        if change not in BODY_CHANGES or (transform is not None and transform.shape != (4, 4)):
            raise BadInputError(f"bad entry in 'bodies': {json.dumps(r)[:80]}", name)
        if any(x is not None and x < 0 for x in sides):
            raise BadInputError(f"body index out of range in 'bodies': {json.dumps(r)[:80]}", name)
        out.append(BodyPair(sides[0], sides[1], change, candidates, transform))
    return out


def _parse_entry(r: Any, kind: str, name: str, method: str) -> Match:
    """One entry of a matches list; :class:`BadInputError` names what is wrong."""
    try:
        o, u = int(r["original"]), int(r["updated"])
        score = float(r.get("score", 1.0))
        also = tuple(int(x) for x in r.get("also", ()))
        merged = tuple(int(x) for x in r.get("merged", ()))
        change = r.get("change")
    except (KeyError, TypeError, ValueError, AttributeError):
        raise BadInputError(f"bad entry in '{kind}': {json.dumps(r)[:80]}", name) from None
    if not 0.0 <= score <= 1.0:
        raise BadInputError(f"score {score} outside [0, 1] in '{kind}'", name)
    if change is not None and change not in CHANGES:
        raise BadInputError(f"unknown change {change!r} in '{kind}' (known: {', '.join(CHANGES)})", name)
    return Match(o, u, score, str(r.get("source", method)), also, merged, change)


def read_for_parts(
    path: str | os.PathLike[str], original: Part, updated: Part
) -> tuple[Matches, dict[str, Any], list[str]]:
    """Read a matches or seeds file made for these two loaded parts: (matches, raw dict, notes).

    The file's ``sha256`` headers are checked first, then the entity counts they carry, then
    the indices: a file for other parts is refused with one line, whatever its indices. A file
    without hashes is only checked by its index ranges per entity type, and a note says so.
    """
    data = _load_json(path)
    name = str(path)
    notes = []
    for side, part in (("original", original), ("updated", updated)):
        head = data.get(side) if isinstance(data, dict) else None
        head = head if isinstance(head, dict) else {}
        sha = head.get("sha256")
        if sha and part.sha256 and sha != part.sha256:
            raise BadInputError(f"made for another {side} part (its sha256 differs from {part.path}'s)", name)
        for kind in KINDS:
            n = head.get(kind)
            if isinstance(n, int) and n != part.counts()[kind]:
                raise BadInputError(
                    f"made for another {side} part ({n} {kind}, {part.path} has {part.counts()[kind]})", name
                )
        if not sha or not part.sha256:
            notes.append(f"no sha256 to check against {side} {part.path}: checked only that its indices fit")
    found = from_json(data, name, (original.counts(), updated.counts()))
    for row in found.bodies:
        if (row.original or 0) >= len(original.bodies) or (row.updated or 0) >= len(updated.bodies):
            raise BadInputError("made for other parts (a body index in 'bodies' is out of range)", name)
    return found, data, notes


def _load_json(path: str | os.PathLike[str]) -> dict[str, Any]:
    try:
        with open(path) as fh:
            return json.load(fh)
    except FileNotFoundError:
        raise BadInputError("no such file", str(path)) from None
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise BadInputError(f"not a JSON matches file ({exc})", str(path)) from None


def read_json(path: str | os.PathLike[str], counts: Counts | None = None) -> tuple[Matches, dict[str, Any]]:
    """Read a matches file; returns the matches and the raw dict (for its headers). For a file
    meant for two loaded parts use :func:`read_for_parts`, which checks the hashes first."""
    data = _load_json(path)
    return from_json(data, str(path), counts), data
