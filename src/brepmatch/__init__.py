"""brepmatch: find which faces, edges and vertices of an updated B-rep part correspond to the
original's.

    >>> import brepmatch
    >>> got = brepmatch.match_pair("old.step", "new.step", output="matches.json")  # load, match, write
    >>> got.matches.mapping("faces")                              # original face -> updated face
    >>> old, new = brepmatch.load("old.step"), brepmatch.load("new.step")
    >>> result = brepmatch.match(old, new)
    >>> brepmatch.save_matches(result, old, new, "matches.json")
    >>> brepmatch.transfer(old, new, "new_named.step", result)   # names and colours carried over
    >>> brepmatch.resolve([{"element": "Face3"}], old, new, result)[0].answer
    'matched'
"""

from __future__ import annotations

from typing import TYPE_CHECKING

__version__ = "0.1.0"

#: public name -> the module that defines it; imported on first use, so ``import brepmatch``
#: (and ``brepmatch --help``) load neither the CAD kernel nor numpy nor PyTorch
_LAZY = {
    "BadInputError": "brepmatch.errors",
    "BrepmatchError": "brepmatch.errors",
    "METHODS": "brepmatch.methods",
    "MatchOptions": "brepmatch.pipeline",
    "PairResult": "brepmatch.pipeline",
    "ReadLimits": "brepmatch.settings",
    "match_pair": "brepmatch.pipeline",
    "Match": "brepmatch.matching.result",
    "Matches": "brepmatch.matching.result",
    "Part": "brepmatch.loading.part",
    "example_pair": "brepmatch.loading.part",
    "from_shape": "brepmatch.loading.part",
    "load": "brepmatch.loading.part",
    "match": "brepmatch.methods",
    "read_json": "brepmatch.matching.result",
    "read_matches": "brepmatch.api",
    "resolve": "brepmatch.api",
    "save_matches": "brepmatch.api",
    "to_json": "brepmatch.matching.result",
    "transfer": "brepmatch.api",
    "recognise": "brepmatch.recognition",
    "Recognised": "brepmatch.recognition",
    "feature_changes": "brepmatch.matching.feature_changes",
}

__all__ = [
    "BadInputError",
    "BrepmatchError",
    "METHODS",
    "Match",
    "MatchOptions",
    "PairResult",
    "ReadLimits",
    "Matches",
    "Part",
    "example_pair",
    "from_shape",
    "load",
    "match",
    "match_pair",
    "Recognised",
    "feature_changes",
    "read_json",
    "read_matches",
    "recognise",
    "resolve",
    "save_matches",
    "to_json",
    "transfer",
]

if TYPE_CHECKING:  # what a type checker and an IDE see
    from brepmatch.api import read_matches, resolve, save_matches, transfer
    from brepmatch.errors import BadInputError, BrepmatchError
    from brepmatch.loading.part import Part, example_pair, from_shape, load
    from brepmatch.matching.feature_changes import feature_changes
    from brepmatch.matching.result import Match, Matches, read_json, to_json
    from brepmatch.methods import METHODS, match
    from brepmatch.pipeline import MatchOptions, PairResult, match_pair
    from brepmatch.recognition import Recognised, recognise
    from brepmatch.settings import ReadLimits


def __getattr__(name: str) -> object:
    if name not in _LAZY:
        raise AttributeError(f"module 'brepmatch' has no attribute {name!r}")
    # the lazy API (PEP 562): names load on first use
    import importlib

    value = getattr(importlib.import_module(_LAZY[name]), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted([*globals(), *_LAZY])
