"""The index page of a batch (``match --pairs``, ``report --pairs``): one row per pair with its
thumbnail, counts by change class, largest changes and failure, linking each pair's files."""

from __future__ import annotations

import html
from dataclasses import dataclass

from brepmatch import __version__
from brepmatch.reporting.changes import REPORT_CLASSES, Difference
from brepmatch.reporting.html import STYLE
from brepmatch.viewing.colours import CLASS_COLOURS

#: changes named per pair on the index
LARGEST = 3


@dataclass(frozen=True)
class PairRow:
    """One pair of a batch: its name, both paths, face counts per change class (empty when it
    failed), its largest changes in words, the files written for it (relative links), a
    thumbnail (a data: URL, or None) and the one-line reason it failed (None when it did not)."""

    name: str
    original: str
    updated: str
    counts: dict[str, int]
    largest: tuple[str, ...]
    links: tuple[str, ...]
    thumbnail: str | None = None
    failure: str | None = None


def pair_row(name: str, diff: Difference, links: tuple[str, ...], thumbnail: str | None = None) -> PairRow:
    """The index row of a pair that was matched: the faces that changed most (by area)."""
    faces = sorted(diff.of("faces"), key=lambda e: -e.size)[:LARGEST]
    words = tuple(f"{e.change} {e.label} {e.type}: " + "; ".join(e.details) for e in faces)
    return PairRow(
        name,
        diff.original.path,
        diff.updated.path,
        {str(k): v for k, v in diff.counts("faces").items()},
        words,
        links,
        thumbnail,
    )


def index_html(rows: list[PairRow], title: str) -> str:
    """The page (self-contained; links point at the pairs' files beside it)."""
    head = "".join(
        f'<th><span class="chip" style="background:{CLASS_COLOURS[c]}"></span>{c}</th>' for c in REPORT_CLASSES
    )
    body = []
    for r in rows:
        thumb = f'<img src="{r.thumbnail}" alt="{html.escape(r.name)}" width="240">' if r.thumbnail else ""
        links = " ".join(f'<a href="{html.escape(x)}">{html.escape(x)}</a>' for x in r.links)
        if r.failure is not None:
            cells = f'<td colspan="{len(REPORT_CLASSES) + 1}" class="fail">failed: {html.escape(r.failure)}</td>'
        else:
            cells = "".join(f'<td class="n">{r.counts.get(c, 0)}</td>' for c in REPORT_CLASSES)
            cells += "<td>" + "<br>".join(html.escape(x) for x in r.largest) + "</td>"
        body.append(
            f'<tr id="pair-{html.escape(r.name)}"><th>{html.escape(r.name)}<br>{links}</th><td>{thumb}</td>{cells}</tr>'
        )
    failed = sum(r.failure is not None for r in rows)
    return (
        f'<!doctype html><html lang="en"><head><meta charset="utf-8"><title>{html.escape(title)}</title>'
        f"<style>{STYLE}td.fail{{color:#a01818}}</style></head><body><h1>{html.escape(title)}</h1>"
        f'<p class="gen">brepmatch {__version__}: {len(rows)} pairs, {failed} failed; faces by change class</p>'
        f"<table><tr><th>pair</th><th></th>{head}<th>largest changes</th></tr>{''.join(body)}</table></body></html>\n"
    )
