"""Names and colours put on a part's own entities (``brepmatch annotate``): the way to make a
STEP file with a named or coloured face when the CAD system at hand writes none."""

from __future__ import annotations

import re
from typing import TYPE_CHECKING

from brepmatch.errors import BadInputError
from brepmatch.kernel.xde import Attributes
from brepmatch.transfer.attributes import attributes_of
from brepmatch.transfer.refs import element_index
from brepmatch.vocabulary import Kind

if TYPE_CHECKING:
    from brepmatch.loading.part import Part

_INDEXED = re.compile(r"^(face|edge|vertex):([0-9]+)$")
_KINDS: dict[str, Kind] = {"face": "faces", "edge": "edges", "vertex": "vertices"}
_HEX = re.compile(r"^#?([0-9a-fA-F]{6})$")


def entity(text: str, part: Part) -> tuple[Kind, int]:
    """(kind, index) of ``Face13`` (FreeCAD's name, from 1) or ``face:12`` (the index ``inspect``
    and ``diff`` print, from 0); :class:`BadInputError` when it names nothing in ``part``."""
    m = _INDEXED.match(text.strip())
    try:
        kind, k = (_KINDS[m.group(1)], int(m.group(2))) if m else element_index(text)
    except ValueError:
        raise BadInputError(f"{text!r} names no entity (FaceN, EdgeN, VertexN from 1, or face:N from 0)") from None
    if k >= part.counts()[kind]:
        raise BadInputError(f"{text!r}: the part has {part.counts()[kind]} {kind}")
    return kind, k


def colour(text: str) -> tuple[float, float, float]:
    """``#e5322d`` (or ``e5322d``) as RGB in [0, 1]."""
    m = _HEX.match(text.strip())
    if not m:
        raise BadInputError(f"{text!r} is not a colour (#RRGGBB)")
    h = m.group(1)
    return (int(h[0:2], 16) / 255, int(h[2:4], 16) / 255, int(h[4:6], 16) / 255)


def annotated(
    part: Part,
    names: dict[tuple[Kind, int], str],
    colours: dict[tuple[Kind, int], tuple[float, float, float]],
) -> Attributes:
    """The part's own attributes with ``names`` and ``colours`` put on the entities they key
    (over what the file gave them)."""
    out = attributes_of(part)
    for (kind, k), name in names.items():
        out[kind][k] = {**out[kind][k], "name": name}
    for (kind, k), rgb in colours.items():
        out[kind][k] = {**out[kind][k], "colour": [round(c, 6) for c in rgb]}
    return out
