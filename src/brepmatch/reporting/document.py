"""The change report as data: a versioned JSON document (schema ``report.schema.json`` beside
this module), and its CSV and Markdown forms. Built from a
:class:`~brepmatch.reporting.changes.Difference`; lengths mm, areas mm²."""

from __future__ import annotations

import csv
import io
import json
from dataclasses import asdict
from pathlib import Path
from typing import Any

from brepmatch import __version__
from brepmatch.reporting.changes import REPORT_CLASSES, SINGULAR, Difference, EntityChange
from brepmatch.reporting.text import feature_lines
from brepmatch.vocabulary import KINDS

FORMAT = "brepmatch.report"
VERSION = 1
SCHEMA_PATH = Path(__file__).with_name("report.schema.json")
#: the columns of the CSV form, one row per changed entity
COLUMNS = ("kind", "change", "original", "updated", "type", "name", "body", "details", "size", "shift")


def _row(e: EntityChange) -> dict[str, Any]:
    return {
        "kind": e.kind,
        "change": e.change,
        "original": e.original,
        "updated": e.updated,
        "type": e.type,
        "name": e.name,
        "body": e.body,
        "details": list(e.details),
        "size": round(e.size, 6),
        "shift": round(e.shift, 6),
        "also": list(e.also),
        "merged": list(e.merged),
    }


def changed(diff: Difference) -> list[EntityChange]:
    """Every changed entity, faces first, each type in :data:`REPORT_CLASSES` order."""
    return [e for kind in KINDS for e in diff.of(kind)]


def to_json(diff: Difference) -> dict[str, Any]:
    """The report document (version :data:`VERSION`): both files, the alignment, the bodies, the
    counts per class and entity type, and one entry per changed entity."""
    return {
        "format": FORMAT,
        "version": VERSION,
        "generator": f"brepmatch {__version__}",
        "original": asdict(diff.original),
        "updated": asdict(diff.updated),
        "method": diff.method,
        "alignment": diff.alignment,
        "bodies": [asdict(b) for b in diff.bodies],
        "summary": {kind: diff.counts(kind) for kind in KINDS},
        "changes": [_row(e) for e in changed(diff)],
        "features": diff.features,
    }


def to_text_json(diff: Difference) -> str:
    return json.dumps(to_json(diff), indent=1, ensure_ascii=False) + "\n"


def to_csv(diff: Difference) -> str:
    """One row per changed entity (details joined by '; '), a header row first."""
    buf = io.StringIO()
    out = csv.writer(buf, lineterminator="\n")
    out.writerow(COLUMNS)
    for e in changed(diff):
        r = _row(e)
        out.writerow(["; ".join(r[c]) if c == "details" else ("" if r[c] is None else r[c]) for c in COLUMNS])
    return buf.getvalue()


def _md_cell(text: str) -> str:
    return text.replace("|", "\\|").replace("\n", " ")


def to_markdown(diff: Difference, title: str) -> str:
    """A Markdown page: files, alignment, summary table, change list table."""
    lines = [f"# {_md_cell(title)}", ""]
    for role, f in (("original", diff.original), ("updated", diff.updated)):
        lines.append(f"- **{role}**: `{f.path}` (sha256 `{f.sha256[:16]}`, {f.bytes} bytes, {f.fmt}, mm)")
    lines += ["", f"Alignment: {_md_cell(diff.alignment)}", ""]
    if diff.bodies:
        lines += ["| body (original) | body (updated) | change | motion |", "| --- | --- | --- | --- |"]
        lines += [
            f"| {_md_cell(b.original)} | {_md_cell(b.updated)} | {b.change} | {_md_cell(b.motion)} |"
            for b in diff.bodies
        ]
        lines.append("")
    lines += ["| | " + " | ".join(REPORT_CLASSES) + " |", "| --- |" + " ---: |" * len(REPORT_CLASSES)]
    for kind in KINDS:
        c = diff.counts(kind)
        lines.append(f"| {kind} | " + " | ".join(str(c[k]) for k in REPORT_CLASSES) + " |")
    words = feature_lines(diff.features)
    if words:
        lines += ["", "Features: " + words[0].removeprefix("features "), ""]
        lines += [f"- {_md_cell(w.strip())}" for w in words[1:]]
    lines += [
        "",
        "| entity | change | original → updated | type | name | what changed |",
        "| --- | --- | --- | --- | --- | --- |",
    ]
    for e in changed(diff):
        lines.append(
            f"| {SINGULAR[e.kind]} | {e.change} | {e.label} | {e.type} | {_md_cell(e.name or '')} | "
            f"{_md_cell('; '.join(e.details))} |"
        )
    return "\n".join(lines) + "\n"
