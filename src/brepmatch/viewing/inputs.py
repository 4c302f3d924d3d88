from __future__ import annotations

import sys
from typing import TYPE_CHECKING

from brepmatch.methods import DEFAULT_METHOD, match
from brepmatch.matching.result import Matches, read_for_parts

if TYPE_CHECKING:
    from brepmatch.loading.part import Part


def matches_for(
    original: Part, updated: Part, path: str | None, method: str | None = None, quiet: bool = False
) -> Matches:
    """The matches in ``path`` (refused when its sha256 headers name other parts), else the
    result of ``match`` with ``method`` (default: the default method), announced on stderr."""
    if path:
        m, raw, notes = read_for_parts(path, original, updated)
        if not quiet:
            for note in notes:
                sys.stderr.write(f"brepmatch: warning: {path}: {note}\n")
        m.method = raw.get("method") or m.method
        return m
    name = method or DEFAULT_METHOD
    if not quiet:
        sys.stderr.write(f"brepmatch: no --matches given; matching with '{name}'…\n")
    return match(original, updated, name)
