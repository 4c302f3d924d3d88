from __future__ import annotations

import os
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from brepmatch.kernel.io import write_brep
from brepmatch.kernel.xde import Attributes, write_step_keeping_tree, write_step_with_attributes
from brepmatch.matching.result import Matches, write_atomic
from brepmatch.transfer.attributes import carried

if TYPE_CHECKING:
    from brepmatch.loading.part import Part


@dataclass(frozen=True)
class Transferred:
    """What :func:`write_transferred` wrote: where, and how many entities of each type took
    the original's attributes."""

    path: str
    carried: dict[str, int]


def write_brep_atomic(shape: Any, path: str | os.PathLike[str]) -> None:
    """Write ``shape`` as OpenCASCADE BREP (exact; the same element order when read back)."""

    write_atomic(path, lambda tmp: write_brep(shape, tmp), ".brep")


def write_transferred(original: Part, updated: Part, matches: Matches, path: str | os.PathLike[str]) -> Transferred:
    """Write ``updated`` (as its file places it) to ``path`` as AP214 STEP, its solids, faces,
    edges and vertices named, coloured and layered as :func:`~brepmatch.transfer.attributes.carried`
    says. An updated STEP file with a product tree keeps it: its assemblies, products, instance
    names and placements are written again as they were, the carried attributes on its parts.
    Atomic: ``path`` keeps its old content unless the whole file was written."""
    attrs, counts = carried(original, updated, matches)
    write_with_attributes(updated, attrs, path)
    return Transferred(str(path), counts)


def write_with_attributes(part: Part, attrs: Attributes, path: str | os.PathLike[str]) -> None:
    """Write ``part`` (as its file places it) to ``path`` as AP214 STEP with ``attrs`` on its
    entities; a STEP file with a product tree keeps it. Atomic."""
    if part.fmt == "step" and any(b.instance for b in part.bodies):
        write_atomic(path, lambda tmp: write_step_keeping_tree(part.path, attrs, tmp), ".step")
    else:
        write_atomic(path, lambda tmp: write_step_with_attributes(part.shape, attrs, tmp), ".step")
