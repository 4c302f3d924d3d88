"""Does the report show every change? On the 23 revision pairs: each added, removed, modified
and moved face must cover at least ``MIN_PIXELS`` pixels of its colour in the main view or a
close-up (the id buffer the pictures are drawn from).

    python benchmarks/report_coverage.py [--matches-dir runs/rev] [--method model]

Matches files named PAIR.json in --matches-dir are used where present (else the pair is
matched). Prints per pair the changed faces of each side, the close-ups, the faces not shown
and the seconds the drawing took.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
REVISIONS = ROOT.parent / "shared" / "revisions"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--matches-dir", default="runs/rev")
    ap.add_argument("--method", default="model")
    args = ap.parse_args()
    from brepmatch.pipeline import MatchOptions, match_pair
    from brepmatch.reporting.changes import difference
    from brepmatch.viewing import picture

    total_hidden = total_changed = total_insets = 0
    for pair in sorted(p for p in REVISIONS.iterdir() if (p / "old.step").exists()):
        given = Path(args.matches_dir) / f"{pair.name}.json"
        got = match_pair(
            pair / "old.step",
            pair / "new.step",
            MatchOptions(method=args.method),
            matches_file=given if given.exists() else None,
        )
        diff = difference(got.original, got.updated, got.matches)
        t = time.perf_counter()
        d = picture.draw(got.original, got.updated, got.matches, diff, (700, 574), most_insets=picture.REPORT_INSETS)
        hidden = [d.hidden(s) for s in picture.SIDES]
        total_hidden += sum(map(len, hidden))
        total_changed += int(d.changed[0].sum() + d.changed[1].sum())
        total_insets += len(d.insets)
        print(
            f"{pair.name:<52} changed {int(d.changed[0].sum()):>4} / {int(d.changed[1].sum()):>4}  "
            f"close-ups {len(d.insets):>3}  not shown {len(hidden[0])} / {len(hidden[1])}  "
            f"{time.perf_counter() - t:.1f} s",
            flush=True,
        )
    print(f"{total_changed} changed faces (both sides), {total_insets} close-ups, {total_hidden} not shown")


if __name__ == "__main__":
    main()
