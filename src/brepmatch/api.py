"""The package's Python API in one place: loading, matching, saving, carrying references
over. ``import brepmatch`` exposes these names lazily (:mod:`brepmatch`)."""

from __future__ import annotations

import os
from typing import TYPE_CHECKING, Any

from brepmatch.loading.part import Part
from brepmatch.matching.result import Matches, read_for_parts, to_json, write_json_atomic
from brepmatch.methods import match

if TYPE_CHECKING:
    from brepmatch.transfer.refs import Resolved
    from brepmatch.transfer.write import Transferred


def save_matches(matches: Matches, original: Part, updated: Part, path: str | os.PathLike[str]) -> None:
    """Write the matches file (format version 2, docs/formats.md) for ``matches`` between two
    loaded parts (atomically)."""
    write_json_atomic(to_json(matches, original, updated), path)


def transfer(
    original: Part, updated: Part, path: str | os.PathLike[str], matches: Matches | None = None, method: str = "model"
) -> Transferred:
    """Write ``updated`` as STEP at ``path`` with the names, colours and layers of the
    original's faces, edges and vertices on their matched entities (split pieces inherit,
    a merged face takes the larger original's); ``matches`` default: ``match(original, updated,
    method)``. Returns :class:`~brepmatch.transfer.write.Transferred` (what was carried)."""
    # on first use: `import brepmatch` loads no kernel, NumPy or PyTorch
    from brepmatch.transfer.write import write_transferred

    found = matches if matches is not None else match(original, updated, method)
    return write_transferred(original, updated, found, path)


def resolve(
    refs: list[Any], original: Part, updated: Part, matches: Matches | None = None, method: str = "model"
) -> list[Resolved]:
    """Answer references to the original's entities (``{"element": "Face3"}``, ``{"kind":
    "edges", "index": 2}``, ``{"name": ...}``, ``{"xt_id": ...}``): a list of
    :class:`~brepmatch.transfer.refs.Resolved`, each ``matched``, ``split``, ``merged``,
    ``ambiguous`` or ``lost``. Raises :class:`BadInputError` for a reference naming nothing."""
    # on first use: `import brepmatch` loads no kernel, NumPy or PyTorch
    from brepmatch.transfer.refs import resolve as _resolve

    return _resolve(refs, original, updated, matches if matches is not None else match(original, updated, method))


def read_matches(path: str | os.PathLike[str], original: Part, updated: Part) -> Matches:
    """Read a matches or seeds file made for these two parts. Raises :class:`BadInputError` when
    its sha256 headers or entity counts name other parts, or its indices do not fit; warns
    (``UserWarning``) when it has no hashes to check."""
    # on first use: `import brepmatch` loads no kernel, NumPy or PyTorch
    import warnings

    matches, _, notes = read_for_parts(path, original, updated)
    for note in notes:
        warnings.warn(f"{path}: {note}", stacklevel=2)
    return matches
