"""Link the source parts of one split of a dataset into a folder, to generate fresh pairs of
exactly those parts (another ``--seed``: other edits, still never a part chosen on):

    python scripts/split_sources.py data/patterns test /tmp/test-parts
    brepmatch generate --corpus /tmp/test-parts --out data/patterns-fresh --recipe patterns --seed 1
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("dataset", type=Path)
    ap.add_argument("split")
    ap.add_argument("out", type=Path)
    args = ap.parse_args()
    pairs = json.loads((args.dataset / "splits.json").read_text())[args.split]
    sources = sorted({json.loads((args.dataset / "pairs" / p / "edits.json").read_text())["source"] for p in pairs})
    args.out.mkdir(parents=True, exist_ok=True)
    for s in sources:
        link = args.out / Path(s).name
        if not link.exists():
            os.symlink(Path(s).resolve(), link)
    print(f"{len(sources)} source parts of {args.split} linked into {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
