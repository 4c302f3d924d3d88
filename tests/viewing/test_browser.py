"""End to end in headless Chromium: the page for the bundled pair shows legend counts equal to
the matches file, a clicked face highlights its partner, and a review judgement is saved."""

import json
import re
import shutil

import pytest
from conftest import serve

from brepmatch.viewing import review as rv
from brepmatch.viewing.scene import scene
from brepmatch.viewing.server import make_server

CHROMIUM = shutil.which("chromium") or "/usr/bin/chromium"
playwright = pytest.importorskip("playwright.sync_api", reason="playwright not installed (scripts/setup.sh --test)")
pytestmark = pytest.mark.skipif(shutil.which("chromium") is None, reason="Debian chromium not installed")

ARGS = [
    "--headless=new",
    "--no-sandbox",
    "--use-angle=swiftshader",
    "--enable-unsafe-swiftshader",
    "--ignore-gpu-blocklist",
]


@pytest.fixture
def page_for(bracket, tmp_path):
    servers, browsers = [], []
    pw = playwright.sync_playwright().start()

    def open_page(review_path=None, pair=None):
        a, b, m = pair or bracket
        review = rv.new_review(a, b, None, "adjacency") if review_path else None
        srv = serve(
            make_server(scene(a, b, m), port=0, review=review, review_path=str(review_path) if review_path else None)
        )
        servers.append(srv)
        browser = pw.chromium.launch(executable_path=CHROMIUM, args=ARGS)
        browsers.append(browser)
        page = browser.new_page(viewport={"width": 1200, "height": 700})
        errors = []
        page.on("pageerror", lambda e: errors.append(str(e)))
        page.goto(srv.url)
        page.wait_for_function("window.brepmatch && window.brepmatch.state.eff !== null", timeout=30_000)
        assert not errors, errors
        return page

    yield open_page
    for b in browsers:
        b.close()
    pw.stop()
    for s in servers:
        s.shutdown()
        s.server_close()


def _cell(page, kind, cls):
    return int(page.text_content(f'#legend td[data-kind="{kind}"][data-class="{cls}"]'))


def test_legend_counts_equal_the_matches(page_for, bracket):
    a, b, m = bracket
    page = page_for()
    for kind in ("faces", "edges", "vertices"):
        n = len(m.of(kind))
        assert _cell(page, kind, "matched") == n
        assert _cell(page, kind, "unmatched_updated") == b.counts()[kind] - n
        assert _cell(page, kind, "unmatched_original") == a.counts()[kind] - n
    # the score slider re-colours live: at 1.0 only the exact (score 1) matches stay
    page.fill("#threshold", "1")
    page.dispatch_event("#threshold", "input")
    assert _cell(page, "faces", "matched") == sum(1 for x in m.faces if x.score >= 1.0)


def test_clicking_a_face_highlights_its_partner(page_for, bracket):
    a, b, m = bracket
    page = page_for()
    box = page.locator("#canvas").bounding_box()
    # click near the middle of the left (original) view until a face is hit
    hit = None
    for dx, dy in [(0, 0), (-40, 30), (40, -30), (0, 60), (-60, -20), (60, 40)]:
        page.mouse.click(box["x"] + box["width"] / 4 + dx, box["y"] + box["height"] / 2 + dy)
        hit = page.evaluate("window.brepmatch.state.selected")
        if hit and hit["kind"] == "faces":
            break
    assert hit and hit["side"] == "original" and hit["kind"] == "faces"
    partner = page.evaluate("window.brepmatch.state.partner")
    want = {x.original: x.updated for x in m.faces}.get(hit["index"])
    if want is None:
        assert partner is None
    else:
        assert partner == {"side": "updated", "kind": "faces", "index": want}
    assert f"original face {hit['index']}" in page.text_content("#info")


def test_review_judgement_is_saved(page_for, tmp_path):
    path = tmp_path / "review.json"
    page = page_for(review_path=path)
    assert page.is_visible("#review")
    page.keyboard.press("n")  # first updated face
    page.keyboard.press("w")  # its match is wrong
    page.wait_for_function("document.querySelector('#review-status').textContent.startsWith('saved')")
    saved = json.loads(path.read_text())
    assert saved["judgements"]["faces"]["0"]["verdict"] == "wrong"
    assert page.text_content('#review-summary tr[data-kind="faces"] td[data-col="wrong"]') == "1"


def test_diff_view_unmatched_list_and_zoom(page_for, bracket):
    """The unmatched entities of both parts are listed; clicking one selects it and zooms to it;
    the diff view colours by change."""
    a, b, m = bracket
    page = page_for()
    want = sum(b.counts()[k] - len(m.of(k)) + a.counts()[k] - len(m.of(k)) for k in ("faces", "edges"))
    assert int(page.text_content("#unmatched-count")) == want  # faces and edges (vertices layer off)
    before = page.evaluate("window.brepmatch.target()")
    first = page.locator("#unmatched-list li").first
    label = first.text_content()
    first.click()
    hit = page.evaluate("window.brepmatch.state.selected")
    assert f"{hit['side']} {hit['kind'][:-1]} {hit['index']}" in label
    assert page.evaluate("window.brepmatch.target()") != before  # the camera moved to it
    page.check("#diff")
    assert page.evaluate("window.brepmatch.state.diff") is True
    page.keyboard.press("f")  # fit all again
    assert page.evaluate("window.brepmatch.target()") == pytest.approx(before, abs=1e-6)


@pytest.fixture(scope="module")
def rig(tmp_path_factory):
    """Three bodies, then the pin moved on its own, the block gone and a ball added."""
    import numpy as np
    import parts

    from brepmatch.kernel.xde import write_step_assembly
    from brepmatch.loading.part import load
    from brepmatch.methods import match

    def at(x, y=0.0, z=0.0):
        m = np.eye(4)
        m[:3, 3] = (x, y, z)
        return m

    tmp = tmp_path_factory.mktemp("rig")
    old, new = tmp / "old.step", tmp / "new.step"
    bracket, pin = ("Bracket", parts.box_with_holes()), ("Pin", parts.cylinder())
    write_step_assembly(
        "Rig",
        [bracket, pin, ("Block", parts.box())],
        [(0, "bracket", at(0)), (1, "pin", at(0, 60)), (2, "block", at(80))],
        old,
    )
    write_step_assembly(
        "Rig",
        [bracket, pin, ("Ball", parts.sphere())],
        [(0, "bracket", at(0)), (1, "pin", at(7, 66, 3)), (2, "ball", at(0, -50))],
        new,
    )
    a, b = load(old), load(new)
    return a, b, match(a, b)  # the default: the pin is told moved


def test_bodies_are_listed_hidden_and_selected_with_their_partner(page_for, rig):
    a, b, m = rig
    page = page_for(pair=rig)
    rows = page.locator("#body-list tbody tr")
    assert not page.locator("#bodies").is_hidden()
    assert rows.count() == len(m.bodies) == 4  # bracket, pin, block removed, ball added
    changes = sorted(page.locator("#body-list tbody tr td:nth-child(3)").all_text_contents())
    assert changes == sorted(r.change for r in m.bodies)

    # hide the original pin: its faces, edges and vertices leave the drawing; show it again
    k = next(n for n, r in enumerate(m.bodies) if r.change == "moved")
    pin = a.bodies[m.bodies[k].original]
    full = page.evaluate("window.brepmatch.shown('original')")
    rows.nth(k).locator("input.show-original").uncheck()
    less = page.evaluate("window.brepmatch.shown('original')")
    assert less["vertices"] == full["vertices"] - len(pin.vertices)
    assert 0 < less["triangles"] < full["triangles"] and less["segments"] < full["segments"]
    rows.nth(k).locator("input.show-original").check()
    assert page.evaluate("window.brepmatch.shown('original')") == full

    # select the pin's pair: the other bodies step aside, the list holds only the pair's matches
    rows.nth(k).locator("td:nth-child(2)").click()
    assert page.evaluate("window.brepmatch.state.bodyRow") == k
    assert "moved" in page.text_content("#info")
    other = int(a.bodies[next(r.original for r in m.bodies if r.change == "unchanged")].faces[0])
    inside = int(pin.faces[0])
    grey = page.evaluate(f"window.brepmatch.colourOf('original', 'faces', {other})")
    assert grey != page.evaluate(f"window.brepmatch.colourOf('original', 'faces', {inside})")
    mine = set(b.bodies[m.bodies[k].updated].faces.tolist()) | set(b.bodies[m.bodies[k].updated].edges.tolist())
    listed = page.locator("#match-list li").count()
    want = sum(
        1
        for kind in ("faces", "edges", "vertices")
        for x in m.of(kind)
        if x.updated in set(b.bodies[m.bodies[k].updated].of(kind).tolist())
    )
    assert listed == want and mine
    page.click("#all-bodies")
    assert page.evaluate("window.brepmatch.state.bodyRow") is None


def test_the_change_report_opens_from_disk_with_working_links_and_filters(tmp_path):
    """The report opens in Chromium from a file (no server), with no console errors; every link
    lands on an element of the page; the filters and the sort change what the list shows."""
    from brepmatch.cli.main import main
    from brepmatch.loading.part import example_pair

    old, new = example_pair()
    out = tmp_path / "report.html"
    assert main(["report", str(old), str(new), "-o", str(out), "--quiet"]) == 0
    with playwright.sync_playwright() as pw:
        browser = pw.chromium.launch(executable_path=CHROMIUM, args=ARGS)
        page = browser.new_page(viewport={"width": 1300, "height": 900})
        errors = []
        page.on("pageerror", lambda e: errors.append(str(e)))
        page.on("console", lambda m: errors.append(m.text) if m.type == "error" else None)
        page.goto(out.as_uri())
        assert page.text_content("#shown") == "7"  # the faces that changed (5 modified, 1 moved, 1 added)
        hrefs = page.eval_on_selector_all('a[href^="#"]', "els => els.map(e => e.getAttribute('href'))")
        assert hrefs
        for href in hrefs:
            assert page.evaluate("h => !!document.getElementById(h.slice(1))", href), href
        page.click(f'a[href="{hrefs[0]}"]')
        assert page.evaluate("location.hash") == hrefs[0]
        page.select_option("#kind", "edges")
        assert page.text_content("#shown") == "12"
        page.uncheck('input[data-change="added"]')
        assert page.text_content("#shown") == "8"
        page.fill("#filter", "circle")
        shown = page.eval_on_selector_all("#changes tbody tr:not([hidden])", "rs => rs.map(r => r.textContent)")
        assert shown and all("circle" in row for row in shown)
        page.fill("#filter", "")
        page.select_option("#kind", "")
        page.click("#changes th:nth-child(9)")  # by size
        sizes = page.eval_on_selector_all(
            "#changes tbody tr:not([hidden]) td:nth-child(9)", "cs => cs.map(c => parseFloat(c.dataset.v))"
        )
        assert sizes == sorted(sizes)
        browser.close()
    assert errors == []


def test_a_reports_3d_link_opens_the_viewer_on_that_entity(bracket, tmp_path):
    """The change list's 3-D links: with the viewer running on the port the report was made for,
    each link opens it with that entity selected (its partner shown)."""
    from brepmatch.reporting.changes import difference
    from brepmatch.reporting.html import report_html

    a, b, m = bracket
    srv = serve(make_server(scene(a, b, m), port=0))
    port = srv.server_address[1]
    page_text, _ = report_html(a, b, m, difference(a, b, m), "bracket", viewer_port=port)
    links = re.findall(r'href="(http://127[^"]+)"', page_text)
    try:
        with playwright.sync_playwright() as pw:
            browser = pw.chromium.launch(executable_path=CHROMIUM, args=ARGS)
            page = browser.new_page(viewport={"width": 1200, "height": 700})
            for link in (links[0], links[-1]):
                page.goto(link)
                page.wait_for_function("window.brepmatch && window.brepmatch.state.selected !== null", timeout=30_000)
                side, kind, index = link.split("#")[1].split(":")
                got = page.evaluate("window.brepmatch.state.selected")
                assert (got["side"], got["kind"], got["index"]) == (side, kind, int(index))
            browser.close()
    finally:
        srv.shutdown()
        srv.server_close()
