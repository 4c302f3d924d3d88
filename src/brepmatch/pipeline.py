"""The one pipeline from two files to a matches file: check the output, load, match, describe,
write. The command line (``match``, ``match --pairs``), the service and the Python API all call
:func:`match_pair`, so one pair gives the same bytes whichever front end asked.
"""

from __future__ import annotations

import json
import os
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal

from brepmatch.errors import BadInputError
from brepmatch.loading.part import Part, load, rescaled
from brepmatch.matching.alignment import Alignment
from brepmatch.matching.registration import unit_scale
from brepmatch.matching.result import Matches, check_writable, read_for_parts, to_json, validate, write_bytes_atomic
from brepmatch.methods import METHODS, match
from brepmatch.settings import ReadLimits
from brepmatch.threads import cpus
from brepmatch.vocabulary import DEFAULT_METHOD

if TYPE_CHECKING:
    PathLike = str | os.PathLike[str]


@dataclass(frozen=True)
class MatchOptions:
    """How a pair is matched. ``method``: a name of :data:`~brepmatch.methods.METHODS`;
    ``threshold``: the score a scoring method's match needs, in [0, 1] (None: the method's
    default); ``delta``: the exact-match distance in mm, > 0 (None: 1e-5 of the pair's
    bounding-box diagonal); ``align``: find the rigid motion first (True), match as placed
    (False), or use this :class:`~brepmatch.matching.alignment.Alignment`; ``limits``: how the
    files are read; ``check_schema``: validate the matches file against its JSON Schema before
    it is written; ``workers``: processes for reading and for body pairs (None: the CPUs
    allowed); ``scale``: see the field. Refused with :class:`BadInputError` when out of range."""

    method: str = DEFAULT_METHOD
    threshold: float | None = None
    delta: float | None = None
    align: bool | Alignment = True
    limits: ReadLimits = ReadLimits()
    check_schema: bool = False
    workers: int | None = None
    #: scale the original by this factor before matching (a unit mix-up); ``"auto"``: by the unit
    #: factor (25.4, 1/25.4, 10, ...) the parts' sizes differ by, when one does; None: as read
    scale: float | Literal["auto"] | None = None

    def __post_init__(self) -> None:
        if self.method not in METHODS:
            raise BadInputError(f"unknown method {self.method!r} (available: {', '.join(sorted(METHODS))})")
        t = self.threshold
        if t is not None and not (isinstance(t, int | float) and 0.0 <= t <= 1.0):
            raise BadInputError(f"the threshold must be in [0, 1], got {t}")
        d = self.delta
        if d is not None and not (isinstance(d, int | float) and d > 0 and d != float("inf")):
            raise BadInputError(f"delta must be a positive distance in mm, got {d}")
        k = self.scale
        if k is not None and k != "auto" and not (isinstance(k, int | float) and 0 < k < float("inf")):
            raise BadInputError(f"scale must be 'auto' or a positive factor, got {k}")


@dataclass
class PairResult:
    """What one run of the pipeline made: the two loaded parts, their matches, the matches file
    (``document``, the JSON written; ``text``, its exact bytes), where it was written (or None),
    warnings about the pair as a whole (the parts' own stay on ``Part.warnings``), and the
    seconds spent reading and matching."""

    original: Part
    updated: Part
    matches: Matches
    document: dict[str, Any]
    written: Path | None = None
    warnings: list[str] = field(default_factory=list)
    read_s: float = 0.0
    match_s: float = 0.0

    @property
    def text(self) -> str:
        """The matches file as written: indented JSON, one newline at the end."""
        return json.dumps(self.document, indent=1) + "\n"


def _part(given: PathLike | Part, limits: ReadLimits, workers: int) -> Part:
    return given if isinstance(given, Part) else load(given, limits=limits, workers=workers)


def pair_warnings(original: Part, updated: Part) -> list[str]:
    """What the user should know about a pair before trusting its matches: the same file given
    twice."""
    same_bytes = original.sha256 and original.sha256 == updated.sha256
    if same_bytes or (original.path == updated.path and original.path != "<shape>"):
        return [f"{original.path} and {updated.path} are the same file: every entity matches itself"]
    return []


def _rescaled(
    original: Part, updated: Part, scale: float | Literal["auto"] | None, warnings: list[str]
) -> tuple[Part, float | None]:
    """The original scaled as :attr:`MatchOptions.scale` asks, and the factor (None: as read);
    a warning says so."""
    factor = unit_scale(original, updated) if scale == "auto" else scale
    if factor is None or factor == 1.0:
        return original, None
    warnings.append(f"the original was scaled by {factor:g} before matching (a unit mix-up put right)")
    return rescaled(original, float(factor)), float(factor)


def _found(
    a: Part,
    b: Part,
    options: MatchOptions,
    seeds: Matches | None,
    workers: int,
    matches_file: PathLike | None,
    warnings: list[str],
) -> Matches:
    """The matches: read from ``matches_file`` (made for these parts) when given, else found."""
    if matches_file is None:
        o = options
        return match(a, b, o.method, seeds=seeds, threshold=o.threshold, delta=o.delta, align=o.align, workers=workers)
    found, raw, notes = read_for_parts(matches_file, a, b)
    found.method = raw.get("method") or found.method
    warnings += [f"{matches_file}: {note}" for note in notes]
    return found


def match_pair(
    original: PathLike | Part,
    updated: PathLike | Part,
    options: MatchOptions = MatchOptions(),
    *,
    output: PathLike | None = None,
    seeds: PathLike | Matches | None = None,
    names: tuple[str | None, str | None] = (None, None),
    matches_file: PathLike | None = None,
) -> PairResult:
    """Match ``updated`` (a path, or a loaded part) to ``original`` and return the result.

    ``output``: write the matches file there, atomically (checked to be writable before any
    work is done). ``seeds``: a matches file (or :class:`Matches`) of pairs asserted true, kept
    as given. ``names``: what the matches file calls each part, where its path on disk is not
    what the user knows it by (an upload). ``matches_file``: take the matches from this file (made
    for these two parts: checked by hash, counts and indices) instead of matching. Raises
    :class:`BadInputError` for bad input."""
    if output is not None:
        check_writable(output)
    t0 = time.perf_counter()
    workers = cpus() if options.workers is None else max(1, options.workers)
    a, b = _part(original, options.limits, workers), _part(updated, options.limits, workers)
    warnings = pair_warnings(a, b)
    a, factor = _rescaled(a, b, options.scale, warnings)
    given: Matches | None = None
    if isinstance(seeds, Matches):
        given = seeds
    elif seeds is not None:
        given, _, notes = read_for_parts(seeds, a, b)
        warnings += [f"{seeds}: {note}" for note in notes]
    t1 = time.perf_counter()
    found = _found(a, b, options, given, workers, matches_file, warnings)
    t2 = time.perf_counter()
    document = to_json(found, a, b)
    if factor is not None:
        document["scale"] = factor
    for side, name in zip(("original", "updated"), names):
        if name is not None:
            document[side]["path"] = name
    if options.check_schema:
        validate(document)
    result = PairResult(a, b, found, document, None, warnings, t1 - t0, t2 - t1)
    if output is not None:
        write_bytes_atomic(result.text.encode(), output)
        result.written = Path(output)
    return result
