"""Time to open the viewer (load both parts, match, tessellate, serve, page ready in headless
Chromium) and screenshots of the page and of `render`, for the bundled pair and any others.

    python benchmarks/viewer_open.py [--pairs OLD:NEW ...] [--method adjacency] [--out docs/figures]
"""

from __future__ import annotations

import argparse
import threading
import time
from pathlib import Path

from brepmatch.loading.part import example_pair, load
from brepmatch.methods import match
from brepmatch.viewing.render import render
from brepmatch.viewing.scene import scene
from brepmatch.viewing.server import make_server

ARGS = ["--headless=new", "--no-sandbox", "--use-angle=swiftshader", "--enable-unsafe-swiftshader"]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--pairs", nargs="*", default=[], help="OLD:NEW step file pairs (the bundled pair is always first)")
    ap.add_argument("--method", default="adjacency")
    ap.add_argument("--out", default="runs/viewer")
    args = ap.parse_args()
    from playwright.sync_api import sync_playwright

    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    pairs = [tuple(str(p) for p in example_pair())] + [tuple(p.split(":", 1)) for p in args.pairs]
    print(f"{'pair':<40} {'faces':>6} {'load s':>7} {'match s':>8} {'scene s':>8} {'page s':>7} {'total s':>8}")
    with sync_playwright() as pw:
        browser = pw.chromium.launch(executable_path="/usr/bin/chromium", args=ARGS)
        for old, new in pairs:
            name = Path(new).parent.name if Path(new).name in ("new.step", "updated.step") else Path(new).stem
            t0 = time.perf_counter()
            a, b = load(old), load(new)
            t1 = time.perf_counter()
            m = match(a, b, args.method)
            t2 = time.perf_counter()
            srv = make_server(scene(a, b, m), port=0)
            t3 = time.perf_counter()
            threading.Thread(target=srv.serve_forever, daemon=True).start()
            page = browser.new_page(viewport={"width": 1400, "height": 800})
            page.goto(srv.url)
            page.wait_for_function("window.brepmatch && window.brepmatch.state.eff !== null", timeout=120_000)
            t4 = time.perf_counter()
            page.screenshot(path=str(out / f"viewer_{name}.png"))
            page.close()
            srv.shutdown()
            srv.server_close()
            render(a, b, m, out / f"render_{name}.png", title=f"{name} ({args.method})")
            print(
                f"{name[:40]:<40} {b.counts()['faces']:>6} {t1 - t0:>7.2f} {t2 - t1:>8.2f} {t3 - t2:>8.2f} "
                f"{t4 - t3:>7.2f} {t4 - t0:>8.2f}"
            )
        browser.close()
    print(f"screenshots and renders in {out}")


if __name__ == "__main__":
    main()
