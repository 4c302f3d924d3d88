"""Matches between two parts, and the SPEC matches file (read, validate, write atomically)."""

from __future__ import annotations

import json
import os
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from brepmatch.errors import BadInputError
from brepmatch.matching.alignment import Alignment

KINDS = ("faces", "edges", "vertices")
FORMAT = "brepmatch.matches"
VERSION = 1


@dataclass(frozen=True)
class Match:
    original: int
    updated: int
    score: float = 1.0
    source: str = "exact"
    also: tuple[int, ...] = ()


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

    def of(self, kind: str) -> list[Match]:
        return getattr(self, kind)

    def pairs(self, kind: str) -> np.ndarray:
        """(k, 2) int64 array of (original, updated) indices."""
        return np.array([(m.original, m.updated) for m in self.of(kind)], dtype=np.int64).reshape(-1, 2)

    def mapping(self, kind: str) -> dict[int, int]:
        """original index -> updated index."""
        return {m.original: m.updated for m in self.of(kind)}

    def check_one_to_one(self) -> None:
        """Raise ValueError if an index appears twice on one side of one entity type."""
        for kind in KINDS:
            p = self.pairs(kind)
            for side, name in ((0, "original"), (1, "updated")):
                if len(np.unique(p[:, side])) != len(p):
                    raise ValueError(f"{kind}: an {name} index is matched twice")

    def sorted(self) -> "Matches":
        """A copy with each list sorted by updated index (the order files are written in)."""
        out = Matches(method=self.method, threshold=self.threshold, alignment=self.alignment)
        for kind in KINDS:
            setattr(out, kind, sorted(self.of(kind), key=lambda m: (m.updated, m.original)))
        return out

    def summary(self, counts_original: dict[str, int], counts_updated: dict[str, int]) -> list[str]:
        """Lines like 'faces     12/14 matched (exact 12); 2 new in updated, 0 gone from original'."""
        lines = []
        for kind in KINDS:
            ms = self.of(kind)
            by = {}
            for m in ms:
                by[m.source] = by.get(m.source, 0) + 1
            src = ", ".join(f"{k} {v}" for k, v in sorted(by.items()))
            nu, no = counts_updated[kind], counts_original[kind]
            lines.append(
                f"{kind:<9}{len(ms):>6}/{nu:<6} matched ({src or 'none'}); "
                f"{nu - len(ms)} unmatched in updated, {no - len(ms)} in original"
            )
        return lines


def _entry(m: Match) -> dict:
    d = {"original": int(m.original), "updated": int(m.updated), "score": round(float(m.score), 6), "source": m.source}
    if m.also:
        d["also"] = [int(x) for x in m.also]
    return d


def part_header(part) -> dict:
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


def to_json(matches: Matches, original, updated) -> dict:
    """The SPEC matches form for two loaded parts."""
    m = matches.sorted()
    out = {
        "format": FORMAT,
        "version": VERSION,
        "original": part_header(original),
        "updated": part_header(updated),
        "method": m.method,
        "threshold": m.threshold,
    }
    if m.alignment is not None:
        out["transform"] = m.alignment.to_json()
    for kind in KINDS:
        out[kind] = [_entry(x) for x in m.of(kind)]
    return out


def write_json_atomic(data: dict, path: str | os.PathLike[str]) -> None:
    """Write JSON so that ``path`` either keeps its old content or gets the whole new one."""
    write_bytes_atomic((json.dumps(data, indent=1) + "\n").encode(), path)


def write_bytes_atomic(data: bytes, path: str | os.PathLike[str]) -> None:
    """Write a file so that ``path`` either keeps its old content or gets the whole new one."""
    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{p.name}.", dir=p.parent)
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)  # mkstemp makes 0600; a matches file is an ordinary file
        os.replace(tmp, p)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def from_json(data: dict, name: str = "matches", counts: tuple[dict, dict] | None = None) -> Matches:
    """Parse a matches (or truth, or seeds) dict; check types, ranges and one-to-one.

    ``counts`` (original, updated entity counts) bounds the indices when given.
    Raises :class:`BadInputError` with one line saying what is wrong.
    """
    if not isinstance(data, dict):
        raise BadInputError("not a matches file (expected a JSON object)", name)
    out = Matches(method=str(data.get("method", "seed")), threshold=data.get("threshold"))
    if "transform" in data:
        from brepmatch.matching.alignment import from_json as alignment_from_json

        out.alignment = alignment_from_json(data["transform"], name)
    for kind in KINDS:
        rows = data.get(kind, [])
        if not isinstance(rows, list):
            raise BadInputError(f"'{kind}' must be a list", name)
        ms = []
        for r in rows:
            try:
                o, u = int(r["original"]), int(r["updated"])
                score = float(r.get("score", 1.0))
                also = tuple(int(x) for x in r.get("also", ()))
            except (KeyError, TypeError, ValueError):
                raise BadInputError(f"bad entry in '{kind}': {json.dumps(r)[:80]}", name) from None
            if o < 0 or u < 0 or (counts and (o >= counts[0][kind] or u >= counts[1][kind])):
                raise BadInputError(f"index out of range in '{kind}': {o} -> {u}", name)
            if not 0.0 <= score <= 1.0:
                raise BadInputError(f"score {score} outside [0, 1] in '{kind}'", name)
            ms.append(Match(o, u, score, str(r.get("source", out.method)), also))
        setattr(out, kind, ms)
    try:
        out.check_one_to_one()
    except ValueError as exc:
        raise BadInputError(str(exc), name) from None
    return out


def read_for_parts(path: str | os.PathLike[str], original, updated) -> tuple[Matches, dict, list[str]]:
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
    return from_json(data, name, (original.counts(), updated.counts())), data, notes


def _load_json(path: str | os.PathLike[str]) -> dict:
    try:
        with open(path) as fh:
            return json.load(fh)
    except FileNotFoundError:
        raise BadInputError("no such file", str(path)) from None
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise BadInputError(f"not a JSON matches file ({exc})", str(path)) from None


def read_json(path: str | os.PathLike[str], counts: tuple[dict, dict] | None = None) -> tuple[Matches, dict]:
    """Read a matches file; returns the matches and the raw dict (for its headers). For a file
    meant for two loaded parts use :func:`read_for_parts`, which checks the hashes first."""
    data = _load_json(path)
    return from_json(data, str(path), counts), data
