"""Start-up, threads and the slow cases: the figures issue 19 asks for, as ratios within one run.

    python benchmarks/speed.py [--repeat 3] [--skip-pairs]

Every figure is a whole ``brepmatch`` process, as a user or an integration runs it:

* ``brepmatch --help`` and ``match --help`` wall time;
* ``match`` of the bundled example pair (12 faces), and a part matched against itself (the
  learned matcher is then never loaded), against its read time;
* ``match`` of the 631- and 859-face revision pairs: match time / read time, as the command
  prints them, with the default threads and with the libraries' own defaults (all CPUs);
* two such matches started together against one alone (wall per process), default threads
  and the libraries' defaults;
* the pathological ``bltouch_v8-05`` pair (a dataset pair, when ``data/complete`` is there);
* the peak resident memory of the matching process on the largest revision pair.

Medians of ``--repeat`` runs. Machines are shared and noisy: compare the ratios, not the
seconds, and rerun the baseline in the same run.
"""

from __future__ import annotations

import argparse
import os
import re
import resource
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
REVISIONS = ROOT.parent / "shared" / "revisions"
EXE = [sys.executable, "-m", "brepmatch.cli.main"]


def _env() -> dict[str, str]:
    """The environment with no thread settings of ours: brepmatch's defaults apply."""
    return {k: v for k, v in os.environ.items() if k not in ("BREPMATCH_THREADS", "OMP_NUM_THREADS", "GOMP_SPINCOUNT")}


def _run(argv: list[str], env: dict[str, str] | None = None) -> tuple[float, str]:
    t = time.perf_counter()
    out = subprocess.run([*EXE, *argv], capture_output=True, text=True, env=env or _env(), cwd=ROOT)
    if out.returncode != 0:
        raise SystemExit(f"{' '.join(argv)} failed: {out.stderr.strip()[-300:]}")
    return time.perf_counter() - t, out.stdout


def _read_match(stdout: str) -> tuple[float, float]:
    m = re.search(r"read ([0-9.]+) s, match ([0-9.]+) s", stdout)
    return float(m.group(1)), float(m.group(2))


def _pytorch_defaults() -> dict[str, str]:
    """The environment that gives the numerical libraries (OpenBLAS, PyTorch) their own
    defaults: as many threads as CPUs, OpenMP's long spin."""
    env = _env()
    env["BREPMATCH_THREADS"] = str(len(os.sched_getaffinity(0)))  # the libraries' default width
    env["GOMP_SPINCOUNT"] = "300000"  # libgomp's default
    return env


def _median(f, repeat: int) -> float:
    return statistics.median(f() for _ in range(repeat))


def startup(repeat: int) -> list[tuple[str, str]]:
    from brepmatch.loading.part import example_pair

    old, new = (str(p) for p in example_pair())
    rows = [
        ("brepmatch --help", f"{_median(lambda: _run(['--help'])[0], repeat):.2f} s"),
        ("brepmatch match --help", f"{_median(lambda: _run(['match', '--help'])[0], repeat):.2f} s"),
        ("match of the example pair (process)", f"{_median(lambda: _run(['match', old, new])[0], repeat):.2f} s"),
    ]
    return rows


def self_match(path: Path, repeat: int) -> tuple[str, str]:
    def one() -> float:
        wall, out = _run(["match", str(path), str(path)])
        read, match = _read_match(out)
        return match / read

    return (f"self-match of {path.parent.name[:28]} (match / read)", f"{_median(one, repeat):.2f}")


def pair_ratio(pair: Path, repeat: int, env: dict[str, str], label: str) -> tuple[str, str]:
    def one() -> float:
        read, match = _read_match(_run(["match", str(pair / "old.step"), str(pair / "new.step")], env)[1])
        return match / read

    return (f"{pair.name[:30]} match / read, {label}", f"{_median(one, repeat):.2f}")


def together(pair: Path, env: dict[str, str], label: str) -> tuple[str, str]:
    """Wall of one match alone, and the mean wall of two started together: their ratio."""
    argv = [*EXE, "match", str(pair / "old.step"), str(pair / "new.step"), "--quiet"]
    t = time.perf_counter()
    subprocess.run(argv, env=env, cwd=ROOT, check=True)
    alone = time.perf_counter() - t
    t = time.perf_counter()
    procs = [subprocess.Popen(argv, env=env, cwd=ROOT) for _ in range(2)]
    ends = []
    for p in procs:
        p.wait()
        ends.append(time.perf_counter() - t)
    return (f"two at once / one alone, {label}", f"{statistics.mean(ends) / alone:.2f} ({alone:.1f} s alone)")


def peak_memory(pair: Path) -> tuple[str, str]:
    before = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
    _run(["match", str(pair / "old.step"), str(pair / "new.step")])
    peak = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
    return (f"peak memory, match of {pair.name[:28]}", f"{max(peak, before) / 1024:.0f} MB")


def _revision_with(faces: int) -> Path | None:
    from brepmatch.kernel.io import read_shape
    from brepmatch.kernel.topology import entity_lists

    for p in sorted(REVISIONS.iterdir()) if REVISIONS.is_dir() else []:
        if (p / "old.step").exists() and len(entity_lists(read_shape(p / "old.step", "step"))[0]) == faces:
            return p
    return None


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--skip-pairs", action="store_true", help="only the start-up figures")
    args = ap.parse_args()
    rows = startup(args.repeat)
    if not args.skip_pairs:
        pairs = [p for p in (_revision_with(631), _revision_with(879)) if p is not None]
        if pairs:
            rows.append(self_match(pairs[0] / "old.step", args.repeat))
        for p in pairs:
            rows.append(pair_ratio(p, args.repeat, _env(), "default threads"))
            rows.append(pair_ratio(p, args.repeat, _pytorch_defaults(), "library defaults"))
        if pairs:
            rows.append(together(pairs[-1], _env(), "default threads"))
            rows.append(together(pairs[-1], _pytorch_defaults(), "library defaults"))
            rows.append(peak_memory(pairs[-1]))
        slow = ROOT / "data" / "complete" / "pairs" / "30c1167ac31e_bltouch_v8-05"
        if slow.is_dir():
            rows.append(_slow_pair(slow, args.repeat))
    width = max(len(k) for k, _ in rows)
    print(f"{os.cpu_count()} CPUs, {len(os.sched_getaffinity(0))} allowed")
    for k, v in rows:
        print(f"{k:<{width}}  {v}")


def _slow_pair(pair: Path, repeat: int) -> tuple[str, str]:
    def one() -> float:
        read, match = _read_match(_run(["match", str(pair / "original.step"), str(pair / "updated.step")])[1])
        return match / read

    return (f"{pair.name} match / read", f"{_median(one, repeat):.2f}")


if __name__ == "__main__":
    main()
