"""Make the README's figures from the bundled example pair:

    python scripts/readme_figures.py

docs/figures/render_bracket.png: ``brepmatch render`` of the pair; docs/figures/report_bracket.png:
the top of ``brepmatch report``'s page for it, as headless Chromium shows it (Playwright).
"""

from __future__ import annotations

import shutil
import tempfile
from pathlib import Path

from brepmatch.cli.main import main as brepmatch
from brepmatch.loading.part import example_pair

ROOT = Path(__file__).resolve().parents[1]
FIGURES = ROOT / "docs" / "figures"


def main() -> None:
    old, new = example_pair()
    assert brepmatch(["render", str(old), str(new), "-o", str(FIGURES / "render_bracket.png"), "--quiet"]) == 0
    from playwright.sync_api import sync_playwright

    with tempfile.TemporaryDirectory() as tmp:
        page_path = Path(tmp) / "report.html"
        assert brepmatch(["report", str(old), str(new), "-o", str(page_path), "--quiet"]) == 0
        with sync_playwright() as pw:
            chromium = shutil.which("chromium")
            browser = pw.chromium.launch(executable_path=chromium, args=["--headless=new", "--no-sandbox"])
            page = browser.new_page(viewport={"width": 1100, "height": 760})
            page.goto(page_path.as_uri())
            page.evaluate("document.getElementById('list').scrollIntoView()")
            page.screenshot(path=str(FIGURES / "report_bracket.png"))
            browser.close()
    print(f"wrote {FIGURES / 'render_bracket.png'} and {FIGURES / 'report_bracket.png'}")


if __name__ == "__main__":
    main()
