"""Whether two folders of matches files (two brepmatch versions on the same pairs, from
``brepmatch match --pairs``) hold the same matches, leaving out what a newer format version
adds (the ``bodies`` and ``features`` sections, each match's ``body``) and the version number.

    brepmatch match --pairs PAIRS.csv -o runs/new
    python benchmarks/same_matches.py runs/old runs/new

Prints one line per pair that differs and a count; exits 1 when any differs.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

#: what a newer version adds without changing a match
ADDED = ("version", "bodies", "features")


def comparable(data: dict) -> dict:
    """The matches file less what a newer version adds."""
    out = {k: v for k, v in data.items() if k not in ADDED}
    for kind in ("faces", "edges", "vertices"):
        out[kind] = [{k: v for k, v in m.items() if k != "body"} for m in data.get(kind, [])]
    return out


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("old", type=Path)
    ap.add_argument("new", type=Path)
    args = ap.parse_args()
    names = sorted(p.name for p in args.old.glob("*.json") if p.name != "errors.csv")
    differ = 0
    for name in names:
        theirs = args.new / name
        if not theirs.exists():
            print(f"{name}: missing in {args.new}")
            differ += 1
            continue
        a, b = (comparable(json.loads(p.read_text())) for p in (args.old / name, theirs))
        if a != b:
            keys = sorted(k for k in set(a) | set(b) if a.get(k) != b.get(k))
            print(f"{name}: differs in {', '.join(keys)}")
            differ += 1
    print(f"{len(names) - differ}/{len(names)} pairs give the same matches")
    return 1 if differ else 0


if __name__ == "__main__":
    sys.exit(main())
