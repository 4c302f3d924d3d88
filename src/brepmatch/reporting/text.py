"""The change list as plain text: ``diff``'s output, for terminals, git and CI logs.

Stable: the same pair gives the same bytes (no timings, no absolute paths beyond what was
given), one line per change, in :data:`~brepmatch.reporting.changes.REPORT_CLASSES` order.
"""

from __future__ import annotations

from collections.abc import Sequence

from brepmatch.reporting.changes import SINGULAR, Difference, EntityChange, FileFacts
from brepmatch.vocabulary import Kind


def _file_line(mark: str, f: FileFacts, label: str | None) -> str:
    c = f.counts
    sha = f.sha256[:12] or "no hash"
    return f"{mark} {label or f.path}  ({sha}, {c['faces']} faces, {c['edges']} edges, {c['vertices']} vertices)"


def change_line(e: EntityChange) -> str:
    """``face modified o7 → u9 cylinder "Bore": radius 3.0 → 4.0 mm; area +33.3 %``."""
    what = [SINGULAR[e.kind], e.change, e.label]
    if e.type:
        what.append(e.type)
    if e.name:
        what.append(f'"{e.name}"')
    if e.body:
        what.append(f"[{e.body}]")
    return " ".join(what) + (": " + "; ".join(e.details) if e.details else "")


def lines(
    diff: Difference, kinds: Sequence[Kind] = ("faces",), labels: tuple[str | None, str | None] = (None, None)
) -> list[str]:
    """The whole text: both files, the alignment, the bodies, the summary per entity type, then
    one line per changed entity of ``kinds``. ``labels``: what to call the files (git's path
    rather than its temporary copies)."""
    out = [_file_line("---", diff.original, labels[0]), _file_line("+++", diff.updated, labels[1]), diff.alignment]
    for b in diff.bodies:
        out.append(
            f"body {b.change} {b.original} → {b.updated}"
            + (f": {b.motion}" if b.motion not in ("", "in place") else "")
        )
    out += diff.summary()
    for kind in kinds:
        out += [change_line(e) for e in diff.of(kind)]
    return out
