"""``render``'s drawing stage on one pair, parts already loaded: tessellation, the view choice
and the picture, timed apart (the reading is ``inspect``'s business).

    python benchmarks/render_speed.py [PAIR_DIR] [--matches M.json] [--repeat 3]

PAIR_DIR holds old.step and new.step (default: the 859-face revision pair,
../shared/revisions/05_EnragedRabbitProject_6x_PatchWall_1-x_M6). Without --matches the pair is
matched first (not timed). Prints the best of ``--repeat`` runs per stage and in all.
"""

from __future__ import annotations

import argparse
import cProfile
import pstats
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PAIR = ROOT.parent / "shared" / "revisions" / "05_EnragedRabbitProject_6x_PatchWall_1-x_M6"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("pair", nargs="?", default=str(PAIR))
    ap.add_argument("--matches")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--profile", action="store_true", help="print the 25 costliest calls of one run")
    args = ap.parse_args()
    from brepmatch.pipeline import match_pair
    from brepmatch.viewing import render as rd

    pair = Path(args.pair)
    got = match_pair(pair / "old.step", pair / "new.step", matches_file=args.matches)
    print(f"{pair.name}: {got.original.counts()['faces']} / {got.updated.counts()['faces']} faces", file=sys.stderr)
    out = Path(tempfile.mkdtemp()) / "r.png"
    rd.render(got.original, got.updated, got.matches, out)  # warm: imports, first allocations
    if args.profile:
        prof = cProfile.Profile()
        prof.runcall(rd.render, got.original, got.updated, got.matches, out)
        pstats.Stats(prof).sort_stats("cumulative").print_stats(25)
        return
    best = float("inf")
    for _ in range(args.repeat):
        t = time.perf_counter()
        rd.render(got.original, got.updated, got.matches, out)
        best = min(best, time.perf_counter() - t)
    print(f"render (tessellation, view choice, picture): best of {args.repeat} {best:.2f} s")


if __name__ == "__main__":
    main()
