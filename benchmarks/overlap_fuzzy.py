"""What the overlap step's fuzzy common area (faces δ apart count as on one surface) costs and
changes: on every revision pair in ``../shared/revisions`` (real files, no truth) and on the
bundled example pair with the updated part moved by a distance far below any tolerance, the
overlap seeds (``unique_face_overlaps``) and the default ``match`` with ``overlap.FUZZY`` on and
off, alternately in one process, one thread; the time ratio within the run is the figure.

    python benchmarks/overlap_fuzzy.py [--repeat 2] [--shifts 1e-6,1e-5,1e-4]
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from brepmatch.loading.part import example_pair, load, placed
from brepmatch.matching import overlap
from brepmatch.methods import match
from brepmatch.threads import configure

REVISIONS = Path(__file__).resolve().parents[1].parent / "shared" / "revisions"


def run(orig, upd, fuzzy: bool, repeat: int) -> tuple[float, int, int]:
    """(best seconds of ``repeat`` default matches, overlap seeds, entities matched)."""
    overlap.FUZZY = fuzzy
    seeds = sum(m.source == "overlap" for m in overlap.unique_face_overlaps(orig, upd).faces)
    best, n = float("inf"), 0
    for _ in range(repeat):
        t = time.perf_counter()
        got = match(orig, upd)
        best = min(best, time.perf_counter() - t)
        n = sum(len(got.of(k)) for k in ("faces", "edges", "vertices"))
    return best, seeds, n


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=2)
    ap.add_argument("--shifts", default="1e-6,1e-5,1e-4")
    args = ap.parse_args()
    configure(1)
    a, b = (load(p, isolate=False) for p in example_pair())
    print("example pair, updated part moved by d mm (x and z): overlap seeds, entities matched, off / on")
    for d in [0.0] + [float(x) for x in args.shifts.split(",")]:
        move = np.eye(4)
        move[0, 3] = move[2, 3] = d
        moved = placed(b, move)
        off, on = run(a, moved, False, 1), run(a, moved, True, 1)
        print(f"  d = {d:g}: seeds {off[1]} / {on[1]}, matched {off[2]} / {on[2]}")
    print("revision pairs: match seconds off / on, overlap seeds off / on, entities matched off / on")
    total = np.zeros(2)
    for pair in sorted(p for p in REVISIONS.iterdir() if p.is_dir()):
        if not (pair / "old.step").exists() or not (pair / "new.step").exists():
            continue
        orig, upd = load(pair / "old.step", isolate=False), load(pair / "new.step", isolate=False)
        off, on = run(orig, upd, False, args.repeat), run(orig, upd, True, args.repeat)
        total += (off[0], on[0])
        print(f"  {pair.name[:40]:<40} {off[0]:6.2f} {on[0]:6.2f}   {off[1]:>3} {on[1]:>3}   {off[2]:>5} {on[2]:>5}")
    print(f"match time, fuzzy on / off: {total[1] / total[0]:.3f} (sum {total[1]:.1f} s / {total[0]:.1f} s)")


if __name__ == "__main__":
    main()
