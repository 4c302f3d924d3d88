"""The original's entity attributes carried onto the updated part along the matches.

Rules (per entity type):

* a matched updated entity takes its original's attributes, over any of its own;
* the pieces of a split (``also``) inherit the whole's;
* an updated entity several originals merged into (``merged``) takes the largest original's
  (by area for faces, length for edges);
* an unmatched updated entity keeps only what its own file gave it (a new face carries none
  of the original's);
* the solids keep their own name and colour; a solid with none takes the original's solid's
  when their bodies are paired (or both parts have one solid).

Names, colours and layers come from STEP (through XDE) or Parasolid (``SDL/TYSA_NAME``,
``SDL/TYSA_COLOUR``, ``SDL/TYSA_LAYER``) alike: :func:`portable`.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from brepmatch.features import layout
from brepmatch.kernel.xde import ATTRIBUTE_KINDS, Attributes
from brepmatch.matching.result import Match, Matches
from brepmatch.vocabulary import KINDS

if TYPE_CHECKING:
    from brepmatch.loading.part import Part


#: Parasolid attribute definitions that say what a STEP name, colour and layer say
XT_KEYS = {"name": "SDL/TYSA_NAME", "colour": "SDL/TYSA_COLOUR", "layers": "SDL/TYSA_LAYER"}


def portable(attrs: dict[str, Any]) -> dict[str, Any]:
    """The name, colour and layers of one entity's attributes, whichever format gave them
    (STEP through XDE: ``name``, ``colour``, ``layers``; Parasolid: ``SDL/TYSA_*``)."""
    out = {}
    for key, xt in XT_KEYS.items():
        value = attrs.get(key, attrs.get(xt))
        if value is None:
            continue
        if key == "colour" and not (isinstance(value, (list, tuple)) and len(value) == 3):
            continue
        if key == "layers" and not isinstance(value, list):
            value = [str(value)]
        out[key] = value
    return out


def _size(part: Part, kind: str, i: int) -> float:
    if kind == "faces":
        return float(part.features.face[i, layout.FACE["area"]][0])
    if kind == "edges":
        return float(part.features.edge[i, layout.EDGE["length"]][0])
    return 0.0


def _source(original: Part, kind: str, m: Match) -> int:
    """The original entity whose attributes the match's updated entity takes."""
    if not m.merged:
        return m.original
    return max((m.original, *m.merged), key=lambda o: (_size(original, kind, o), -o))


def empty(part: Part) -> Attributes:
    """No attributes, sized for ``part`` (one empty dict per solid and entity)."""
    c = part.counts()
    return {"solids": [{} for _ in range(max(part.solids, 0))], **{k: [{} for _ in range(c[k])] for k in KINDS}}


def attributes_of(part: Part) -> Attributes:
    """The part's own names, colours and layers (:func:`portable`), every type present and
    sized to the part."""
    out = empty(part)
    for kind, rows in (part.attributes or {}).items():
        if kind in out and len(rows) == len(out[kind]):
            out[kind] = [portable(a) for a in rows]
    return out


def carried(original: Part, updated: Part, matches: Matches) -> tuple[Attributes, dict[str, int]]:
    """(the updated part's attributes after carrying, how many entities of each type took the
    original's). Indices as the parts are loaded; see the module for the rules."""
    src, out = attributes_of(original), attributes_of(updated)
    counts: dict[str, int] = {}
    for kind in KINDS:
        n = 0
        for m in matches.of(kind):
            given = src[kind][_source(original, kind, m)]
            if not given:
                continue
            for u in (m.updated, *m.also):
                out[kind][u] = dict(given)
                n += 1
        counts[kind] = n
    if matches.bodies:
        pairs = [
            (original.bodies[r.original].solid, updated.bodies[r.updated].solid)
            for r in matches.bodies
            if r.original is not None and r.updated is not None
        ]
    else:  # matches read from a file without bodies
        pairs = [(0, 0)] if len(out["solids"]) == 1 and len(src["solids"]) == 1 else []
    for i, j in pairs:  # a paired body's solid keeps its own name and colour, else takes the original's
        if 0 <= i < len(src["solids"]) and 0 <= j < len(out["solids"]):
            out["solids"][j] = {**src["solids"][i], **out["solids"][j]}
    return out, counts


def any_attributes(attrs: Attributes) -> bool:
    """Whether any solid or entity has an attribute."""
    return any(a for kind in ATTRIBUTE_KINDS for a in attrs.get(kind, ()))
