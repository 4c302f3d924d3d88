"""The documentation builds (MkDocs, strict: no broken link, no page left out) and the README
stays a front door whose links resolve."""

from __future__ import annotations

import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


def test_readme_is_a_front_door():
    text = (ROOT / "README.md").read_text()
    assert len(text.splitlines()) <= 250
    assert "bash scripts/example.sh" in text and "bash scripts/test.sh" in text
    for target in re.findall(r"\]\(([^)#]+)\)", text):
        if not target.startswith("http"):
            assert (ROOT / target).exists(), target


@pytest.mark.skipif(
    shutil.which("mkdocs", path=str(Path(sys.executable).parent)) is None,
    reason="mkdocs is in the test extras (scripts/setup.sh --test)",
)
def test_mkdocs_builds_strict(tmp_path):
    mkdocs = shutil.which("mkdocs", path=str(Path(sys.executable).parent))
    run = subprocess.run(
        [mkdocs, "build", "--strict", "--quiet", "--site-dir", str(tmp_path / "site")],
        cwd=ROOT,
        capture_output=True,
        text=True,
        env={"NO_MKDOCS_2_WARNING": "1", "PATH": "/usr/bin:/bin"},
    )
    assert run.returncode == 0, run.stderr[-2000:]
    assert (tmp_path / "site" / "index.html").exists()
    assert (tmp_path / "site" / "registration.html").exists()  # the offline plugin: plain file URLs


def test_the_readme_caption_names_the_colours_the_render_draws():
    from brepmatch.viewing.colours import CLASS_COLOURS, SPOKEN

    caption = re.search(r"!\[([^\]]*)\]\(docs/figures/render_bracket.png\)", (ROOT / "README.md").read_text())
    assert caption is not None
    text = caption.group(1)
    for change, colour in CLASS_COLOURS.items():
        assert f"{change} {SPOKEN[colour]}" in text.replace("unchanged faces", "unchanged")


def test_the_diff_shown_in_the_readme_and_the_docs_is_what_diff_prints(capsys, monkeypatch):
    """The README's excerpt and docs/changes.md's full listing are the command's own output."""
    from brepmatch.cli.main import main

    monkeypatch.chdir(ROOT)  # the pages show the paths relative to the checkout
    assert main(["diff", "src/brepmatch/examples/bracket_v1.step", "src/brepmatch/examples/bracket_v2.step"]) == 1
    printed = capsys.readouterr().out.splitlines()
    for page in ("README.md", "docs/changes.md"):
        text = (ROOT / page).read_text()
        block = text[text.index("$ brepmatch diff src/brepmatch/examples/") :].split("```")[0].splitlines()[1:]
        assert block and all(line in printed for line in block), page
    full = (ROOT / "docs/changes.md").read_text()
    assert [x for x in printed if x in full] == printed


def test_the_feature_changes_shown_in_the_readme_are_what_match_prints(capsys):
    from brepmatch.cli.main import main
    from brepmatch.loading.part import example_pair

    old, new = example_pair()
    assert main(["match", str(old), str(new)]) == 0
    printed = capsys.readouterr().out.splitlines()
    text = (ROOT / "README.md").read_text()
    block = text[text.index("$ brepmatch match src/brepmatch/examples/") :].split("```")[0].splitlines()[1:]
    assert len(block) >= 3 and all(line in printed for line in block)


def test_the_command_line_reference_is_what_the_parser_says():
    """docs/reference/cli.md is generated from the argparse definitions; regenerate it with
    ``python scripts/cli_reference.py`` after changing an option."""
    import importlib.util

    spec = importlib.util.spec_from_file_location("cli_reference", ROOT / "scripts" / "cli_reference.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    assert mod.PAGE.read_text() == mod.page()


def test_the_readme_and_the_research_summary_quote_the_same_figures():
    """The shipped model's figures appear in the README's table (rounded to 0.1) and in
    docs/released-pairs.md (to 0.01): the same numbers."""
    readme = (ROOT / "README.md").read_text()
    row = next(line for line in readme.splitlines() if line.startswith("| **model (default)**"))
    cells = [c.replace("*", "").strip() for c in row.split("|")[2:6]]
    table = [[float(x) for x in c.split(" / ")] for c in cells]  # test correct, wrong; released correct, wrong
    summary = (ROOT / "docs" / "released-pairs.md").read_text().replace("\n", " ")
    triple = r"(\d+\.\d+) / (\d+\.\d+) / (\d+\.\d+)"
    released = re.search(
        rf"released V0→Vk pairs: {triple} % of faces / edges / vertices correct, {triple} % wrong", summary
    )
    test = re.search(rf"`complete` test {triple} %, {triple} % wrong", summary)
    assert released and test
    got = [test.groups()[:3], test.groups()[3:], released.groups()[:3], released.groups()[3:]]
    for quoted, precise in zip(table, got):  # the README rounds (to 0.1 or 0.01), never differs
        assert all(abs(q - float(p)) <= 0.05 + 1e-9 for q, p in zip(quoted, precise)), (quoted, precise)


def test_the_readmes_robustness_figure_is_the_tables():
    """The README's "within N points of the part as generated" is what docs/registration.md's
    table says for the turned (not ambiguous), B-spline and IGES copies, all 74 parts."""
    readme = (ROOT / "README.md").read_text().replace("\n", " ")
    claim = re.search(r"B-spline or IGES copy is labelled within (\d+\.\d+) points of the part as generated", readme)
    assert claim
    rows = {}
    for line in (ROOT / "docs" / "registration.md").read_text().splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) == 5 and cells[3][:1].isdigit() and cells[4][:1].isdigit():
            rows[cells[0].split(" (")[0]] = (float(cells[3].split(" / ")[0]), float(cells[4].split(" / ")[0]))
    copies = [rows["turned, pairs not reported ambiguous"], rows["B-spline"], rows["IGES"]]
    gaps = [abs(copy - generated) for copy, generated in copies]
    assert max(gaps) <= float(claim.group(1)) + 1e-9, gaps
    assert max(gaps) > float(claim.group(1)) - 0.1 - 1e-9, gaps  # the README quotes the table, not a looser bound


def test_the_readmes_speed_figures_are_the_speed_pages():
    """Every figure of the README's speed paragraph (now and, in brackets, before) is in the
    row of docs/speed.md's table that measured it."""
    readme = " ".join((ROOT / "README.md").read_text().split())
    page = {
        line.split("|")[1].strip(): line
        for line in (ROOT / "docs" / "speed.md").read_text().splitlines()
        if "|" in line
    }

    def row(start: str) -> str:
        return next(v for k, v in page.items() if k.startswith(start))

    n = r"(\d+\.\d+)"
    quoted = [
        (rf"`brepmatch --help` {n} s", row("`brepmatch --help`")),
        (rf"the example pair's `match` process {n} s \({n} s\)", row("`match` of the bundled example pair")),
        (rf"match / read time {n} and {n} on the 631- and 859-face", row("631-face revision pair") + row("859-face")),
        (rf"859-face revision pairs \({n}, {n}\)", row("631-face revision pair") + row("859-face")),
        (rf"each take {n}× one alone", row("two 859-face matches")),
        (rf"a self-match {n}× its read time", row("self-match")),
        (r"peak memory (\d+) MB", row("peak memory")),
    ]
    for pattern, cells in quoted:
        got = re.search(pattern, readme)
        assert got, pattern
        for figure in got.groups():
            assert re.search(rf"(?<![\d.]){re.escape(figure)}(?![\d])", cells), (figure, cells)
