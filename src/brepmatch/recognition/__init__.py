"""Features a designer thinks in, recognised on a part's entity graph and features (numpy
only, no kernel call): holes (:mod:`.holes`), slots (:mod:`.slots`), bosses (:mod:`.bosses`),
pockets (:mod:`.pockets`), fillet chains (:mod:`.blends`), chamfer chains (:mod:`.chamfers`)
and patterns of them
(:mod:`.patterns`).

    >>> from brepmatch.recognition import recognise
    >>> found = recognise(part.graph, part.features)   # found.holes, found.patterns, ...
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any, NamedTuple

from brepmatch.recognition.blends import FilletChain, fillet_chains
from brepmatch.recognition.bosses import Boss, bosses
from brepmatch.recognition.chamfers import ChamferChain, chamfer_chains
from brepmatch.recognition.geometry import face_facts
from brepmatch.recognition.holes import Hole, holes
from brepmatch.recognition.patterns import Pattern, patterns
from brepmatch.recognition.pockets import Pocket, pockets
from brepmatch.recognition.slots import Slot, slots

if TYPE_CHECKING:
    from brepmatch.features.compute import Features
    from brepmatch.loading.graph import EntityGraph

__all__ = [
    "Boss",
    "ChamferChain",
    "FilletChain",
    "Hole",
    "Pattern",
    "Pocket",
    "Recognised",
    "Slot",
    "bosses",
    "chamfer_chains",
    "fillet_chains",
    "holes",
    "patterns",
    "pockets",
    "recognise",
    "slots",
]


class Recognised(NamedTuple):
    """What :func:`recognise` found. A face belongs to at most one hole, slot, boss or pocket
    (a pocket's corner fillets are also a fillet chain); a pattern's members index the list its
    ``of`` names."""

    holes: list[Hole]
    slots: list[Slot]
    bosses: list[Boss]
    pockets: list[Pocket]
    fillets: list[FilletChain]
    chamfers: list[ChamferChain]
    patterns: list[Pattern]

    def describe(self) -> dict[str, list[dict[str, Any]]]:
        """``inspect --json --features``'s form (docs/formats.md)."""
        return {
            "holes": [x.describe() for x in self.holes],
            "slots": [x.describe() for x in self.slots],
            "bosses": [x.describe() for x in self.bosses],
            "pockets": [x.describe() for x in self.pockets],
            "fillets": [x.describe() for x in self.fillets],
            "chamfers": [x.describe() for x in self.chamfers],
            "patterns": [x.describe() for x in self.patterns],
        }


def recognise(graph: EntityGraph, feats: Features) -> Recognised:
    """Every hole, slot, boss, pocket, fillet chain and chamfer chain of a part, and the patterns of each kind
    (see the modules). Holes are found first, then slots, bosses and pockets among the faces left."""
    facts = face_facts(graph, feats)
    found_holes = holes(graph, feats, facts)
    taken = {f for h in found_holes for f in h.faces}
    found_slots = slots(graph, feats, taken, facts)
    taken |= {f for x in found_slots for f in x.faces}
    found_bosses = bosses(graph, feats, taken, facts)
    taken |= {f for x in found_bosses for f in x.faces}
    found_pockets = pockets(graph, feats, taken, facts)
    chains = fillet_chains(graph, feats, taken, facts)
    bevels = chamfer_chains(graph, feats, taken, facts)
    found_patterns = [
        *patterns(found_holes, "holes", feats),
        *patterns(found_slots, "slots", feats),
        *patterns(found_bosses, "bosses", feats),
        *patterns(found_pockets, "pockets", feats),
    ]
    return Recognised(found_holes, found_slots, found_bosses, found_pockets, chains, bevels, found_patterns)
