"""Robustness: mutate real STEP files at random and check every outcome is a clean load or a
one-line exit 2, never an internal error, crash or hang. ``--lines N``: instead, damage the
bundled example part N times line by line (duplicated, dropped and garbled lines, huge
coordinates) and say how each load ended: refused, loaded with a warning, loaded the same as the
clean file, or loaded silently as another part (the case that must not happen).

    python benchmarks/corrupt_inputs.py [--corpus ../shared/corpus] [--files 46] [--seed 0]
    python benchmarks/corrupt_inputs.py --lines 40 [--seed 1]
"""

from __future__ import annotations

import argparse
import collections
import random
import re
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
    ap.add_argument("--lines", type=int, default=0, help="damage the example part this many times instead")
    args = ap.parse_args()
    rng = random.Random(args.seed)
    if args.lines:
        return line_damage(args.lines, rng)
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


def _damaged(lines: list[str], mode: int, rng: random.Random) -> list[str]:
    out = list(lines)
    body = [i for i, line in enumerate(out) if line.startswith("#")]
    if mode == 0:  # duplicated lines
        for i in rng.sample(body, 8):
            out.insert(i, out[i])
    elif mode == 1:  # a number garbled into a huge one
        for i in rng.sample(body, 6):
            out[i] = out[i].replace("0.", "9e99", 1)
    elif mode == 2:  # dropped lines
        for i in sorted(rng.sample(body, 5), reverse=True):
            del out[i]
    else:  # huge coordinates
        pts = [i for i in body if "CARTESIAN_POINT" in out[i]]
        for i in rng.sample(pts, 4):
            out[i] = re.sub(r"\(([-0-9.E+]+),", "(1.E+30,", out[i], count=1)
    return out


def line_damage(count: int, rng: random.Random) -> None:
    """Damage the example part ``count`` times and tally how each load ended."""
    from brepmatch.errors import BadInputError
    from brepmatch.loading.part import example_pair, load

    clean_path = example_pair()[0]
    clean = load(clean_path)
    area = float(clean.features.surfaces.area.sum())
    lines = clean_path.read_text().splitlines()
    tally = collections.Counter()
    with tempfile.TemporaryDirectory() as tmp:
        for k in range(count):
            p = Path(tmp) / f"damaged{k}.step"
            p.write_text("\n".join(_damaged(lines, k % 4, rng)) + "\n")
            try:
                part = load(p)
            except BadInputError:
                tally["refused (exit 2)"] += 1
                continue
            same = (
                part.counts() == clean.counts() and abs(float(part.features.surfaces.area.sum()) - area) < 1e-6 * area
            )
            tally[
                "loaded with a warning"
                if part.warnings
                else "loaded, the same part"
                if same
                else "loaded silently as another part"
            ] += 1
    print(f"{count} damaged copies of {clean_path.name}: " + ", ".join(f"{k} {v}" for k, v in sorted(tally.items())))


if __name__ == "__main__":
    main()
