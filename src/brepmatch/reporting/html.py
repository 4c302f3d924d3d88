"""The change report as one self-contained HTML page (no network: pictures embedded, style and
script inline): both files, the alignment, the summary by change class, the picture with its
insets, the change list (sortable, filterable) and a close-up of every change too small to see
whole. Every link points inside the page."""

from __future__ import annotations

import base64
import html
from typing import TYPE_CHECKING

import numpy as np

from brepmatch import __version__
from brepmatch.reporting.changes import REPORT_CLASSES, SINGULAR, Difference, EntityChange, number
from brepmatch.reporting.document import changed
from brepmatch.reporting.text import feature_lines
from brepmatch.viewing import picture
from brepmatch.viewing.colours import CLASS_COLOURS
from brepmatch.viewing.render import picture_png, png_bytes
from brepmatch.vocabulary import KINDS

if TYPE_CHECKING:
    from brepmatch.loading.part import Part
    from brepmatch.matching.result import Matches

#: the port the report's 3-D links point at (``brepmatch view``'s default)
VIEWER_PORT = 8765
STYLE = """
body{font:14px/1.45 system-ui,sans-serif;margin:0 auto;max-width:1440px;padding:0 16px 40px;color:#1d1f22}
h1{font-size:22px;margin:18px 0 4px}h2{font-size:17px;margin:26px 0 8px}
table{border-collapse:collapse}td,th{padding:3px 8px;border-bottom:1px solid #e3e5e8;text-align:left;vertical-align:top}
th{background:#f4f5f7}th.sort{cursor:pointer}th.sort:after{content:" \\2195";color:#999}
td.n{text-align:right;font-variant-numeric:tabular-nums}code{font-size:12px}
.gen{color:#666;margin:0}.chip{display:inline-block;width:10px;height:10px;border-radius:2px;margin-right:5px}
img.main{max-width:100%;border:1px solid #e3e5e8}
.controls{margin:8px 0}.controls label{margin-right:12px}
.closeups{display:flex;flex-wrap:wrap;gap:10px}.closeups figure{margin:0;width:220px}
.closeups figcaption{font-size:12px}.closeups img{border:1px solid #ccc;width:210px;height:210px}
tr:target{background:#fff6cc}figure:target{outline:3px solid #f2a900}
@media print{.controls{display:none}tr[hidden]{display:table-row}body{max-width:none}}
"""

SCRIPT = """
(function(){
  const table=document.getElementById('changes'), body=table.tBodies[0];
  const text=document.getElementById('filter'), kind=document.getElementById('kind');
  const boxes=[...document.querySelectorAll('input[data-change]')];
  function apply(){
    const q=text.value.toLowerCase(), k=kind.value;
    const on=new Set(boxes.filter(b=>b.checked).map(b=>b.dataset.change));
    let shown=0;
    for(const r of body.rows){
      const ok=(!k||r.dataset.kind===k)&&on.has(r.dataset.change)&&(!q||r.textContent.toLowerCase().includes(q));
      r.hidden=!ok; if(ok) shown++;
    }
    document.getElementById('shown').textContent=shown;
  }
  [text,kind,...boxes].forEach(e=>e.addEventListener('input',apply));
  table.querySelectorAll('th.sort').forEach((th,col)=>th.addEventListener('click',()=>{
    const num=th.dataset.type==='n', dir=th.dataset.dir==='1'?-1:1; th.dataset.dir=dir===1?'1':'-1';
    const key=r=>{const c=r.cells[th.cellIndex];return num?parseFloat(c.dataset.v||'0'):c.textContent;};
    [...body.rows].sort((a,b)=>{const x=key(a),y=key(b);return (x>y?1:x<y?-1:0)*dir;}).forEach(r=>body.appendChild(r));
  }));
  apply();
})();
"""


def _png(image: np.ndarray) -> str:
    """A picture ((h, w, 3) in [0, 1]) as a data: URL."""
    return "data:image/png;base64," + _b64(png_bytes(image))


def _b64(data: bytes) -> str:
    return base64.b64encode(data).decode()


def _where(drawing: picture.Drawing, e: EntityChange) -> str:
    """The anchor of the picture that shows a changed face: ``#picture`` where the main view
    shows it on either side, else the close-up that shows it most (``#inset-N``), else ''."""
    sides = [(s, k) for s, k in (("original", e.original), ("updated", e.updated)) if k is not None]
    if any(drawing.seen[picture.SIDES.index(s)].get(k, 0) >= picture.MIN_PIXELS for s, k in sides):
        return "#picture"
    best = [(i.seen.get(k, 0), i.number) for s, k in sides for i in drawing.insets if i.side == s]
    n, number_ = max(best, default=(0, 0))
    return f"#inset-{number_}" if n >= picture.MIN_PIXELS else ""


def _row_id(e: EntityChange) -> str:
    side, k = ("o", e.original) if e.original is not None else ("u", e.updated)
    return f"{SINGULAR[e.kind]}-{side}{k}"


def _viewer_link(e: EntityChange, port: int) -> str:
    """The viewer's address for an entity (``brepmatch view`` must be running on ``port``)."""
    side, k = ("updated", e.updated) if e.updated is not None else ("original", e.original)
    return f'<a class="viewer" href="http://127.0.0.1:{port}/#{side}:{e.kind}:{k}">3-D</a>'


def _change_rows(diff: Difference, drawing: picture.Drawing, port: int) -> list[str]:
    rows = []
    for e in changed(diff):
        where = _where(drawing, e) if e.kind == "faces" else ""
        seen = f'<a href="{where}">{"picture" if where == "#picture" else "close-up " + where[7:]}</a>' if where else ""
        if e.kind == "faces" and not where:
            seen = "too small to show"
        cells = [
            SINGULAR[e.kind],
            f'<span class="chip" style="background:{CLASS_COLOURS[e.change]}"></span>{e.change}',
            "" if e.original is None else str(e.original),
            "" if e.updated is None else str(e.updated),
            html.escape(e.type),
            html.escape(e.name or ""),
            html.escape(e.body),
            html.escape("; ".join(e.details)),
        ]
        nums = [
            (e.original, str(e.original if e.original is not None else "")),
            (e.updated, str(e.updated if e.updated is not None else "")),
        ]
        tds = [f"<td>{cells[0]}</td>", f"<td>{cells[1]}</td>"]
        tds += [f'<td class="n" data-v="{-1 if v is None else v}">{t}</td>' for v, t in nums]
        tds += [f"<td>{c}</td>" for c in cells[4:]]
        tds += [f'<td class="n" data-v="{e.size:.9g}">{number(e.size)}</td>', f"<td>{seen}</td>"]
        tds.append(f"<td>{_viewer_link(e, port)}</td>")
        rows.append(f'<tr id="{_row_id(e)}" data-kind="{e.kind}" data-change="{e.change}">' + "".join(tds) + "</tr>")
    return rows


def _files(diff: Difference) -> str:
    head = (
        "<tr><th></th><th>file</th><th>sha256</th><th>bytes</th><th>format</th>"
        + "".join(f"<th>{k}</th>" for k in KINDS)
        + "</tr>"
    )
    rows = []
    for role, f in (("original", diff.original), ("updated", diff.updated)):
        counts = "".join(f'<td class="n">{f.counts[k]}</td>' for k in KINDS)
        rows.append(
            f"<tr><th>{role}</th><td><code>{html.escape(f.path)}</code></td><td><code>{f.sha256}</code></td>"
            f'<td class="n">{f.bytes}</td><td>{html.escape(f.fmt)} (mm)</td>{counts}</tr>'
        )
    return "<table>" + head + "".join(rows) + "</table>"


def _summary(diff: Difference) -> str:
    head = (
        "<tr><th></th>"
        + "".join(
            f'<th><span class="chip" style="background:{CLASS_COLOURS[c]}"></span>{c}</th>' for c in REPORT_CLASSES
        )
        + "</tr>"
    )
    rows = [
        f"<tr><th>{kind}</th>" + "".join(f'<td class="n">{diff.counts(kind)[c]}</td>' for c in REPORT_CLASSES) + "</tr>"
        for kind in KINDS
    ]
    return "<table>" + head + "".join(rows) + "</table>"


def _bodies(diff: Difference) -> str:
    if not diff.bodies:
        return ""
    classes = [c for c in REPORT_CLASSES]
    rows = "".join(
        f"<tr><td>{html.escape(b.original)}</td><td>{html.escape(b.updated)}</td><td>{b.change}</td>"
        f"<td>{html.escape(b.motion)}</td>"
        + "".join(f'<td class="n">{b.faces.get(c, 0)}</td>' for c in classes)
        + "</tr>"
        for b in diff.bodies
    )
    head = "".join(f"<th>faces {c}</th>" for c in classes)
    return (
        "<h2>Bodies</h2><table><tr><th>original</th><th>updated</th><th>change</th><th>motion</th>"
        f"{head}</tr>{rows}</table>"
    )


def _features(diff: Difference) -> str:
    """What became of each feature, in words (the change list's ``features`` lines)."""
    words = feature_lines(diff.features)
    if not words:
        return ""
    items = "".join(f"<li>{html.escape(w.strip())}</li>" for w in words[1:])
    head = html.escape(words[0].removeprefix("features "))
    return f"<h2>Features</h2><p>{head}</p>" + (f"<ul>{items}</ul>" if items else "")


def _closeups(drawing: picture.Drawing, diff: Difference) -> str:
    if not drawing.insets:
        return ""
    ids: dict[tuple[str, int], str] = {}
    for e in changed(diff):
        if e.kind == "faces":
            for side, k in (("original", e.original), ("updated", e.updated)):
                if k is not None:
                    ids.setdefault((side, k), _row_id(e))
    figures = []
    for inset in drawing.insets:
        links = ", ".join(
            f'<a href="#{ids[(inset.side, f)]}">{inset.side[0]}{f}</a>'
            for f in inset.faces
            if inset.seen.get(f, 0) >= picture.MIN_PIXELS and (inset.side, f) in ids
        )
        figures.append(
            f'<figure id="inset-{inset.number}"><img src="{_png(inset.image)}" alt="close-up {inset.number}">'
            f"<figcaption><b>{inset.number}</b> ({inset.side}): {links}</figcaption></figure>"
        )
    return '<h2 id="closeups">Close-ups</h2><div class="closeups">' + "".join(figures) + "</div>"


def report_html(
    original: Part,
    updated: Part,
    matches: Matches,
    diff: Difference,
    title: str,
    view: str = "auto",
    matches_path: str | None = None,
    viewer_port: int = VIEWER_PORT,
) -> tuple[str, picture.Drawing]:
    """The page and the drawing its pictures come from (every inset the changes need, up to
    :data:`~brepmatch.viewing.picture.REPORT_INSETS` per side). Each change links to the 3-D
    viewer on ``viewer_port`` (``brepmatch view ... --port``), which selects it."""
    png, drawing = picture_png(
        original, updated, matches, view, title=title, diff=diff, most_insets=picture.REPORT_INSETS
    )
    hidden = sum(len(drawing.hidden(s)) for s in picture.SIDES)
    rows = _change_rows(diff, drawing, viewer_port)
    boxes = "".join(
        f'<label><input type="checkbox" data-change="{c}" checked> {c}</label>'
        for c in REPORT_CLASSES
        if c != "unchanged"
    )
    kinds = '<option value="">all</option>' + "".join(
        f'<option value="{k}"{" selected" if k == "faces" else ""}>{k}</option>' for k in KINDS
    )
    view_cmd = f"brepmatch view {original.path} {updated.path}" + (f" --matches {matches_path}" if matches_path else "")
    view_cmd += f" --port {viewer_port}"
    parts = [
        f'<!doctype html><html lang="en"><head><meta charset="utf-8"><title>{html.escape(title)}</title>',
        f"<style>{STYLE}</style></head><body>",
        f'<h1>{html.escape(title)}</h1><p class="gen">brepmatch {__version__}, method {html.escape(diff.method)}</p>',
        "<h2>Files</h2>" + _files(diff),
        f"<h2>Alignment</h2><p>{html.escape(diff.alignment)}</p>" + _bodies(diff),
        "<h2>Summary</h2>" + _summary(diff) + _features(diff),
        f'<h2 id="picture">Picture</h2><img class="main" src="data:image/png;base64,{_b64(png)}" '
        'alt="both parts coloured by change">',
        f"<p>{hidden} changed faces too small to show anywhere.</p>" if hidden else "",
        '<h2 id="list">Changes</h2><div class="controls"><input id="filter" placeholder="filter (name, type, text)"> '
        f'<label>entities <select id="kind">{kinds}</select></label>{boxes} <span id="shown"></span> shown</div>',
        '<table id="changes"><thead><tr><th class="sort">entity</th><th class="sort">change</th>'
        '<th class="sort" data-type="n">original</th><th class="sort" data-type="n">updated</th>'
        '<th class="sort">type</th>'
        '<th class="sort">name</th><th class="sort">body</th><th>what changed</th>'
        '<th class="sort" data-type="n">size</th>'
        f"<th>seen in</th><th>viewer</th></tr></thead><tbody>{''.join(rows)}</tbody></table>",
        _closeups(drawing, diff),
        f'<h2 id="viewer">In 3-D</h2><p>Start the viewer: <code>{html.escape(view_cmd)}</code>; then each '
        "change's <i>3-D</i> link opens it there, selected and zoomed to.</p>",
        f"<script>{SCRIPT}</script></body></html>\n",
    ]
    return "".join(parts), drawing


def thumbnail(drawing: picture.Drawing, step: int = 3) -> str:
    """Both main panels side by side, every ``step``-th pixel, as a PNG data: URL."""
    both = np.concatenate(drawing.images, axis=1)
    return _png(both[::step, ::step])
