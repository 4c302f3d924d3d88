"""How long ``brepmatch inspect FILE`` takes, as a whole process, against OpenCASCADE's own
plain read and transfer of the same file (``STEPControl_Reader``, in a fresh process too), in
one run, interleaved, median of ``--repeat`` runs each; prints both and the ratio.

    python benchmarks/inspect_speed.py ../shared/assemblies/Hotend_Mount_Bambu_X1C.step [--repeat 3]
        [--against OLD/src]

``--against`` times another checkout's ``inspect`` too (``git worktree add OLD REV``, then its
``src`` folder: run with ``PYTHONPATH``), interleaved in the same rounds, since the machine's
noise is larger than most changes.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import time

PLAIN = """
import sys
from OCP.STEPControl import STEPControl_Reader
r = STEPControl_Reader()
r.ReadFile(sys.argv[1])
r.TransferRoots()
r.OneShape()
"""


def _wall(cmd: list[str], env: dict[str, str] | None = None) -> float:
    t0 = time.perf_counter()
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, env=env)
    return time.perf_counter() - t0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("file")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--json", action="store_true", help="time inspect --json instead of the table")
    ap.add_argument("--against", help="another checkout's src folder, timed in the same rounds")
    args = ap.parse_args()
    inspect = [sys.executable, "-m", "brepmatch.cli.main", "inspect", args.file, *(["--json"] if args.json else [])]
    other_env = dict(os.environ, PYTHONPATH=args.against) if args.against else None
    plain, ours, other = [], [], []
    for _ in range(args.repeat):
        plain.append(_wall([sys.executable, "-c", PLAIN, args.file]))
        ours.append(_wall(inspect))
        if other_env is not None:
            other.append(_wall(inspect, other_env))
    p, o = statistics.median(plain), statistics.median(ours)
    print(f"plain OCCT read and transfer: {p:.2f} s; brepmatch inspect: {o:.2f} s; ratio {o / p:.2f}")
    if other:
        q = statistics.median(other)
        print(f"{args.against}: inspect {q:.2f} s; ratio {q / p:.2f}")


if __name__ == "__main__":
    main()
