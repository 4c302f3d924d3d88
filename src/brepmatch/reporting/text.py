"""The change list as plain text: ``diff``'s output, for terminals, git and CI logs.

Stable: the same pair gives the same bytes (no timings, no absolute paths beyond what was
given), one line per change, in :data:`~brepmatch.reporting.changes.REPORT_CLASSES` order.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

from brepmatch.features import layout
from brepmatch.kernel.geometry import SURFACE_TYPES
from brepmatch.reporting.changes import SINGULAR, Difference, EntityChange, FileFacts, direction, facts, number
from brepmatch.vocabulary import Kind

if TYPE_CHECKING:
    from brepmatch.loading.part import Part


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
    out += feature_lines(diff.features)
    for kind in kinds:
        out += [change_line(e) for e in diff.of(kind)]
    return out


def listing(part: Part) -> list[str]:
    """One part as text for git's ``textconv`` (``git log -p`` without ``--ext-diff``): a
    header, then one line per face with its type, name, area, centroid and surface parameters,
    sorted and rounded to 0.001, with no index, so a face that did not change keeps its line
    and git's line diff shows the faces that did."""
    f, s = part.features.face, part.features.surfaces
    names = (part.attributes or {}).get("faces") or []
    rows = []
    for k in range(part.counts()["faces"]):
        kind = SURFACE_TYPES[s.code[k]]
        words = [f"face {kind}"]
        name = names[k].get("name") if k < len(names) and names[k] else None
        if name:
            words.append(f'"{name}"')
        c = f[k, layout.FACE["centroid"]]
        words.append(f"area {number(float(f[k, layout.FACE['area']][0]))} mm²")
        words.append("at (" + ", ".join(number(float(x)) for x in c) + ")")
        if kind in ("cylinder", "cone", "sphere", "torus"):
            words.append(f"radius {number(float(s.radii[k, 0]))}")
        if kind in ("plane", "cylinder", "cone") and abs(float(s.frame[k, 3] @ s.frame[k, 3]) - 1) < 1e-6:
            words.append(f"{'normal' if kind == 'plane' else 'axis'} {direction(s.frame[k, 3])}")
        rows.append(" ".join(words))
    head = facts(part)
    n = head.counts
    return [f"{head.name}: {n['faces']} faces, {n['edges']} edges, {n['vertices']} vertices (mm)", *sorted(rows)]


#: what the matches file's ``features`` rows call each kind, for people
FEATURE_WORDS = {
    "hole": "hole",
    "slot": "slot",
    "boss": "boss",
    "pocket": "pocket",
    "fillet": "fillet chain",
    "chamfer": "chamfer chain",
}


def _value(v: Any) -> str:
    if isinstance(v, float):
        return f"{v:.4g}"
    if isinstance(v, list):
        return "(" + ", ".join(_value(x) for x in v) + ")"
    return str(v)


def feature_lines(rows: list[dict[str, Any]], most: int = 12) -> list[str]:
    """The matches file's ``features`` rows in words: one count line, then a line per pattern
    and per changed feature that is no pattern's member (at most ``most``), e.g. ``pattern of 4
    holes adapted o0 → u0: member form simple → counterbored``."""
    if not rows:
        return []
    count = Counter(r["change"] for r in rows)
    order = ("carried", "adapted", "ambiguous", "removed", "added")
    out = ["features " + ", ".join(f"{count[c]} {c}" for c in order if count[c])]
    kind_of = {"holes": "hole", "slots": "slot", "bosses": "boss", "pockets": "pocket"}
    told = {  # members whose pattern's line says what they all did
        (kind_of[r["of"]], m)
        for r in rows
        if r["kind"] == "pattern"
        and r["change"] == "adapted"
        and any(k.startswith("member ") for k in r.get("changed", {}))
        for m in r.get("members", [])
        if m is not None
    }
    shown = 0
    for r in rows:
        if r["change"] == "carried" or (r["kind"], r["updated"]) in told:
            continue
        if shown == most:
            out.append(f"  ... {sum(1 for x in rows if x['change'] != 'carried') - most} more changed")
            break
        shown += 1
        o = f"o{r['original']}" if r["original"] is not None else "-"
        u = f"u{r['updated']}" if r["updated"] is not None else "-"
        what = FEATURE_WORDS.get(r["kind"], r["kind"])
        if r["kind"] == "pattern":
            n = len(r.get("members", []))
            what = f"pattern of {n} {r['of']}" if n else f"pattern of {r['of']}"
        line = f"  {what} {r['change']} {o} → {u}"
        if r.get("changed"):
            line += ": " + "; ".join(f"{k} {_value(a)} → {_value(b)}" for k, (a, b) in r["changed"].items())
        if r.get("candidates"):
            line += " (candidates " + ", ".join(f"u{c}" for c in r["candidates"]) + ")"
        out.append(line)
    return out
