"""Features a designer thinks in, recognised on a part's entity graph and features (numpy
only, no kernel call): holes (:mod:`.holes`) and patterns of them (:mod:`.patterns`).

    >>> from brepmatch.recognition import recognise
    >>> found = recognise(part)   # found.holes, found.patterns
"""

from __future__ import annotations

from typing import TYPE_CHECKING, NamedTuple

from brepmatch.recognition.holes import Hole, holes
from brepmatch.recognition.patterns import Pattern, patterns

if TYPE_CHECKING:
    from brepmatch.features.compute import Features
    from brepmatch.loading.graph import EntityGraph

__all__ = ["Hole", "Pattern", "Recognised", "holes", "patterns", "recognise"]


class Recognised(NamedTuple):
    """What :func:`recognise` found: the holes, and the patterns among them (members are
    indices into ``holes``)."""

    holes: list[Hole]
    patterns: list[Pattern]


def recognise(graph: EntityGraph, feats: Features) -> Recognised:
    """Every hole of a part and the patterns they form (see the modules)."""
    found = holes(graph, feats)
    return Recognised(found, patterns(found, feats))
