"""``render`` on the 23 revision pairs: does any part touch the picture's border?

    python benchmarks/render_revisions.py [--out runs/render-revisions] [--method exact]

Renders each pair (default view: auto) and checks that the outer 4 pixels of the picture and
the 8 columns around the middle (between the two panels) are background: no part is cropped
or runs into its neighbour. Prints one line per pair and the count that touch.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
REVISIONS = ROOT.parent / "shared" / "revisions"


def touches(png: Path, band: int = 4) -> bool:
    """Whether anything but white lies in the picture's outer band or around its middle."""
    import matplotlib.image as mpimg

    img = mpimg.imread(png)[..., :3]
    h, w = img.shape[:2]
    edge = np.concatenate(
        [
            img[:band].reshape(-1, 3),
            img[-band:].reshape(-1, 3),
            img[:, :band].reshape(-1, 3),
            img[:, -band:].reshape(-1, 3),
        ]
    )
    # the legend and titles sit in the middle column's top and bottom: check the panels' height
    middle = img[int(0.1 * h) : int(0.92 * h), w // 2 - band : w // 2 + band].reshape(-1, 3)
    return bool((edge < 0.98).any() or (middle < 0.98).any())


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="runs/render-revisions")
    ap.add_argument("--method", default="exact")
    args = ap.parse_args()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    bad = 0
    pairs = sorted(p for p in REVISIONS.iterdir() if (p / "old.step").exists())
    for p in pairs:
        png = out / f"{p.name}.png"
        t = time.perf_counter()
        cmd = [sys.executable, "-m", "brepmatch.cli.main", "render", str(p / "old.step"), str(p / "new.step")]
        subprocess.run([*cmd, "--method", args.method, "-o", str(png), "--quiet"], check=True, cwd=ROOT)
        hit = touches(png)
        bad += hit
        print(f"{p.name:<55} {'TOUCHES' if hit else 'clear'}  {time.perf_counter() - t:.1f} s")
    print(f"{bad} of {len(pairs)} pictures have a part touching the border or the other panel")


if __name__ == "__main__":
    main()
