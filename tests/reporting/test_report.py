"""The change report in each format: complete, self-contained, valid against its schema."""

from __future__ import annotations

import csv
import io
import json
import re

import jsonschema
import pytest

from brepmatch.cli.main import main
from brepmatch.loading.part import example_pair
from brepmatch.pipeline import match_pair
from brepmatch.reporting import document
from brepmatch.reporting.changes import difference
from brepmatch.reporting.html import report_html
from brepmatch.reporting.pdf import browser


@pytest.fixture(scope="module")
def bracket_diff():
    got = match_pair(*example_pair())
    return got, difference(got.original, got.updated, got.matches)


def test_the_json_report_follows_its_schema_and_counts(bracket_diff):
    _, diff = bracket_diff
    data = document.to_json(diff)
    jsonschema.validate(data, json.loads(document.SCHEMA_PATH.read_text()))
    assert data["summary"]["faces"] == diff.counts("faces")
    changed = sum(
        c for kind in ("faces", "edges", "vertices") for k, c in diff.counts(kind).items() if k != "unchanged"
    )
    assert len(data["changes"]) == changed


def test_every_format_says_what_became_of_the_features(bracket_diff):
    got, diff = bracket_diff
    data = document.to_json(diff)
    assert data["features"] == got.document["features"] and data["features"]
    assert any(r["kind"] == "pattern" and r["change"] == "adapted" for r in data["features"])
    md = document.to_markdown(diff, "bracket")
    assert "Features: 2 carried, 2 adapted, 1 added" in md and "- pattern of 2 holes adapted" in md
    page, _ = report_html(got.original, got.updated, got.matches, diff, "bracket")
    assert "<h2>Features</h2>" in page and "fillet chain added" in page


def test_csv_and_markdown_list_every_change(bracket_diff):
    _, diff = bracket_diff
    rows = list(csv.DictReader(io.StringIO(document.to_csv(diff))))
    assert tuple(rows[0]) == document.COLUMNS and len(rows) == len(document.changed(diff))
    assert {r["change"] for r in rows} == {"added", "removed", "modified", "moved"}
    md = document.to_markdown(diff, "bracket")
    assert md.startswith("# bracket\n") and "| faces | 0 | 1 | 5 | 1 | 5 |" in md
    assert md.count("\n| face |") == len(diff.of("faces"))


def test_the_html_report_is_self_contained_and_its_links_resolve(bracket_diff):
    got, diff = bracket_diff
    page, drawing = report_html(got.original, got.updated, got.matches, diff, "bracket")
    ids = set(re.findall(r'id="([^"]+)"', page))
    links = re.findall(r'href="([^"]*)"', page)
    inside = [h for h in links if h.startswith("#")]
    viewer = [h for h in links if not h.startswith("#")]
    assert inside and all(href[1:] in ids for href in inside)
    # the rest open the local viewer on one changed entity each
    assert len(viewer) == len(document.changed(diff))
    assert all(
        re.fullmatch(r"http://127\.0\.0\.1:8765/#(original|updated):(faces|edges|vertices):\d+", h) for h in viewer
    )
    # nothing loads from the network: no external source, stylesheet or script
    assert not re.search(r'src="(https?:)?//', page) and "<link" not in page and "<script src" not in page
    assert page.count('<tr id="face-') == len(diff.of("faces")) and page.count("<tr id=") == len(document.changed(diff))
    # every changed face is shown somewhere: the picture or a close-up
    assert all(drawing.hidden(side) == [] for side in ("original", "updated"))
    assert "too small to show" not in page


@pytest.mark.parametrize("fmt", ["html", "md", "json", "csv"])
def test_report_writes_each_format_by_its_suffix(tmp_path, capsys, fmt):
    old, new = example_pair()
    out = tmp_path / f"r.{fmt}"
    assert main(["report", str(old), str(new), "-o", str(out)]) == 0
    text = out.read_text()
    assert {
        "html": "<!doctype html>",
        "md": "# original: bracket_v1.step",
        "json": '"brepmatch.report"',
        "csv": "kind,change",
    }[fmt] in text
    assert "faces 12: 5 unchanged" in capsys.readouterr().out


def test_report_refuses_an_unknown_format_and_a_folder(tmp_path, capsys):
    old, new = example_pair()
    assert main(["report", str(old), str(new), "-o", str(tmp_path / "r.pdf")]) == 2
    assert "--format" in capsys.readouterr().err
    assert main(["report", str(old), str(new), "-o", str(tmp_path)]) == 2
    assert not list(tmp_path.iterdir())


def test_report_pairs_writes_each_report_and_an_index(tmp_path, capsys):
    old, new = example_pair()
    csv_path = tmp_path / "pairs.csv"
    csv_path.write_text(f"original,updated,name\n{old},{new},bracket\n{old},{tmp_path / 'gone.step'},broken\n")
    out = tmp_path / "out"
    assert main(["report", "--pairs", str(csv_path), "-o", str(out), "--quiet"]) == 2  # one pair failed
    assert "pair broken" in capsys.readouterr().err
    assert sorted(p.name for p in out.iterdir()) == ["bracket.html", "bracket.json", "errors.csv", "index.html"]
    index = (out / "index.html").read_text()
    assert 'href="bracket.html"' in index and 'href="bracket.json"' in index and "data:image/png;base64," in index
    assert "failed: " in index and "gone.step" in index
    assert "modified o7 → u6 plane: area 2143.5 → 1983.5 mm² (-7.5 %)" in index  # among the largest changes
    assert main(["match", "--pairs", str(csv_path), "-o", str(tmp_path / "m"), "--quiet"]) == 2
    assert "data:image" not in (tmp_path / "m" / "index.html").read_text()  # matching alone draws no pictures


@pytest.mark.skipif(browser() is None, reason="no Chromium")
def test_report_prints_a_pdf_with_chromium(tmp_path, capsys):
    old, new = example_pair()
    out = tmp_path / "r.html"
    assert main(["report", str(old), str(new), "-o", str(out), "--pdf", "--quiet"]) == 0
    pdf = (tmp_path / "r.pdf").read_bytes()
    assert pdf.startswith(b"%PDF-") and len(pdf) > 20_000
    assert main(["report", str(old), str(new), "-o", str(tmp_path / "r.md"), "--pdf"]) == 2
