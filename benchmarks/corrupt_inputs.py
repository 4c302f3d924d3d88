"""Robustness: mutate real STEP files at random and check every outcome is a clean load or a
one-line exit 2, never an internal error, crash or hang.

    python benchmarks/corrupt_inputs.py [--corpus ../shared/corpus] [--files 46] [--seed 0]
"""

from __future__ import annotations

import argparse
import collections
import random
import subprocess
import sys
import tempfile
from pathlib import Path

from tqdm import tqdm

ROOT = Path(__file__).resolve().parent.parent


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--corpus", default=str(ROOT.parent / "shared" / "corpus"))
    ap.add_argument("--files", type=int, default=46)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    rng = random.Random(args.seed)
    files = sorted(p for p in Path(args.corpus).rglob("*") if p.suffix.lower() in (".step", ".stp"))
    files = sorted(rng.sample(files, min(args.files, len(files))), key=lambda p: p.stat().st_size)
    outcomes = collections.Counter()
    messages = collections.Counter()
    with tempfile.TemporaryDirectory() as tmp:
        for i, f in enumerate(tqdm(files, unit="file")):
            data = bytearray(f.read_bytes())
            for _ in range(max(20, len(data) // 2000)):
                data[rng.randrange(len(data))] = rng.choice(b"#=(),;0123456789.E-'")
            p = Path(tmp) / f"mut{i}.step"
            p.write_bytes(bytes(data))
            r = subprocess.run(
                [sys.executable, "-m", "brepmatch.cli.main", "inspect", str(p), "--json", "--quiet"],
                capture_output=True,
                text=True,
                timeout=600,
            )
            lines = r.stderr.strip().splitlines()
            outcomes[r.returncode] += 1
            if r.returncode == 2:
                ok = len(lines) == 1 and "Traceback" not in r.stderr
                messages[lines[-1].split(": ", 3)[-1] if ok else "MALFORMED ERROR OUTPUT"] += 1
            elif r.returncode != 0:
                tqdm.write(f"exit {r.returncode}: {f.name}: {r.stderr.strip()[-300:]}")
    print(f"mutated files {len(files)}: " + ", ".join(f"exit {k}: {v}" for k, v in sorted(outcomes.items())))
    for m, n in messages.most_common():
        print(f"  {n} x {m}")


if __name__ == "__main__":
    main()
