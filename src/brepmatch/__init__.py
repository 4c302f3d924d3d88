"""brepmatch: find which faces, edges and vertices of an updated B-rep part correspond to the
original's.

    >>> import brepmatch
    >>> old, new = brepmatch.load("old.step"), brepmatch.load("new.step")
    >>> result = brepmatch.match(old, new)
    >>> brepmatch.save_matches(result, old, new, "matches.json")
"""

from __future__ import annotations

__version__ = "0.1.0"

from brepmatch.errors import BadInputError, BrepmatchError
from brepmatch.loading.part import Part, example_pair, from_shape, load
from brepmatch.matching.methods import METHODS, match
from brepmatch.matching.result import Match, Matches, read_for_parts, read_json, to_json, write_json_atomic


def save_matches(matches: Matches, original: Part, updated: Part, path) -> None:
    """Write the SPEC matches file for ``matches`` between two loaded parts (atomically)."""
    write_json_atomic(to_json(matches, original, updated), path)


def read_matches(path, original: Part, updated: Part) -> Matches:
    """Read a matches or seeds file made for these two parts. Raises :class:`BadInputError` when
    its sha256 headers or entity counts name other parts, or its indices do not fit; warns
    (``UserWarning``) when it has no hashes to check."""
    import warnings

    matches, _, notes = read_for_parts(path, original, updated)
    for note in notes:
        warnings.warn(f"{path}: {note}", stacklevel=2)
    return matches


__all__ = [
    "BadInputError",
    "BrepmatchError",
    "METHODS",
    "Match",
    "Matches",
    "Part",
    "example_pair",
    "from_shape",
    "load",
    "match",
    "read_json",
    "read_matches",
    "save_matches",
    "to_json",
]
