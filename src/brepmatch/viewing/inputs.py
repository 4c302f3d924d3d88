"""What the viewer and the renderer show: two loaded parts and their matches, read from a
matches file made for exactly these parts, or computed on the spot."""

from __future__ import annotations

import sys

from brepmatch.errors import BadInputError
from brepmatch.matching.methods import DEFAULT_METHOD, match
from brepmatch.matching.result import Matches, read_json


def matches_for(original, updated, path: str | None, method: str | None = None, quiet: bool = False) -> Matches:
    """The matches in ``path`` (refused when its sha256 headers name other parts), else the
    result of ``match`` with ``method`` (default: the default method), announced on stderr."""
    if path:
        m, raw = read_json(path, counts=(original.counts(), updated.counts()))
        for side, part in (("original", original), ("updated", updated)):
            sha = (raw.get(side) or {}).get("sha256")
            if sha and sha != part.sha256:
                raise BadInputError(f"matches file is for another {side} part (sha256 differs from {part.path})", path)
        m.method = raw.get("method") or m.method
        return m
    name = method or DEFAULT_METHOD
    if not quiet:
        sys.stderr.write(f"brepmatch: no --matches given; matching with '{name}'…\n")
    return match(original, updated, name)
