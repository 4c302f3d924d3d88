"""Patterns that end split: on each pair, the patterns recognised on either part whose members
are partly matched by the default method and partly not (a member is matched when any of its
faces is), with each member's state. The consistency figure of docs/features.md.

    python benchmarks/pattern_splits.py ../shared/revisions [--method model] [--limit N]

A folder of pairs is one sub-folder per pair holding ``old.step`` and ``new.step`` (the shared
revision pairs' layout). Prints one block per split pattern and a count line per pair.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from tqdm import tqdm

from brepmatch.pipeline import MatchOptions, match_pair
from brepmatch.recognition import Recognised, recognise


def _split(found: Recognised, matched: set[int], side: str) -> list[str]:
    """One line per pattern of one side whose members are partly matched."""
    out = []
    for k, p in enumerate(found.patterns):
        members = getattr(found, p.of)
        state = ["matched" if set(members[m].faces) & matched else "unmatched" for m in p.members]
        if len(set(state)) > 1:
            faces = [members[m].faces for m in p.members]
            out.append(
                f"  {side} pattern {k}: {p.kind} of {len(p.members)} {p.of} ({' x '.join(map(str, p.counts))}); "
                + ", ".join(f"{s} faces {list(f)}" for s, f in zip(state, faces, strict=True))
            )
    return out


def splits(old: Path, new: Path, method: str) -> tuple[int, list[str]]:
    """(patterns on both parts, one text line per split pattern) for one pair."""
    res = match_pair(old, new, MatchOptions(method=method))
    faces = res.matches.faces
    lines, total = [], 0
    for side, part, matched in (
        ("original", res.original, {m.original for m in faces} | {o for m in faces for o in m.merged}),
        ("updated", res.updated, {m.updated for m in faces} | {u for m in faces for u in m.also}),
    ):
        found = recognise(part.graph, part.features)
        total += len(found.patterns)
        lines += _split(found, matched, side)
    return total, lines


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("root", type=Path, help="a folder of pair folders, each with old.step and new.step")
    ap.add_argument("--method", default="model")
    ap.add_argument("--limit", type=int, default=None)
    args = ap.parse_args()
    pairs = sorted(d for d in args.root.iterdir() if (d / "old.step").exists() and (d / "new.step").exists())
    pairs = pairs[: args.limit] if args.limit else pairs
    total = split = 0
    for d in tqdm(pairs, desc="pairs", file=sys.stderr):
        n, lines = splits(d / "old.step", d / "new.step", args.method)
        total += n
        split += len(lines)
        print(f"{d.name}: {n} pattern(s), {len(lines)} split")
        for line in lines:
            print(line)
    print(f"{len(pairs)} pairs, {total} patterns on the two sides, {split} split between matched and unmatched")
    return 0


if __name__ == "__main__":
    sys.exit(main())
