"""How long ``brepmatch inspect FILE`` takes, as a whole process, against OpenCASCADE's own
plain read and transfer of the same file (``STEPControl_Reader``, in a fresh process too), in
one run, interleaved, median of ``--repeat`` runs each; prints both and the ratio.

    python benchmarks/inspect_speed.py ../shared/assemblies/Hotend_Mount_Bambu_X1C.step [--repeat 3]
"""

from __future__ import annotations

import argparse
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


def _wall(cmd: list[str]) -> float:
    t0 = time.perf_counter()
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
    return time.perf_counter() - t0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("file")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--json", action="store_true", help="time inspect --json instead of the table")
    args = ap.parse_args()
    inspect = [sys.executable, "-m", "brepmatch.cli.main", "inspect", args.file, *(["--json"] if args.json else [])]
    plain, ours = [], []
    for _ in range(args.repeat):
        plain.append(_wall([sys.executable, "-c", PLAIN, args.file]))
        ours.append(_wall(inspect))
    p, o = statistics.median(plain), statistics.median(ours)
    print(f"plain OCCT read and transfer: {p:.2f} s; brepmatch inspect: {o:.2f} s; ratio {o / p:.2f}")


if __name__ == "__main__":
    main()
