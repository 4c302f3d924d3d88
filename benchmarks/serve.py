"""``brepmatch serve`` under load: concurrent clients on the revision pairs.

    python benchmarks/serve.py [--requests 200] [--clients 8] [--pairs 12] [--workers N]

Starts ``brepmatch serve --root ../shared/revisions``, sends one request per pair from one
client (the service's own overhead: latency over the in-process read + match of the same pair,
the model warm in both), then ``--requests`` match requests (by path) from ``--clients``
concurrent clients, cycling over the ``--pairs`` smallest revision pairs, and checks every
answer against the in-process match. Prints failed and lost requests, latency percentiles
(with more clients than workers, a request also waits for the ones ahead of it), throughput,
and the time a bad request takes to be refused. Ratios within one run.
"""

from __future__ import annotations

import argparse
import json
import os
import socket
import statistics
import subprocess
import sys
import time
import urllib.error
import urllib.parse
import urllib.request
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
REVISIONS = ROOT.parent / "shared" / "revisions"


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _post(url: str, form: dict[str, str], timeout: float = 600) -> tuple[int, dict]:
    data = urllib.parse.urlencode(form).encode()
    try:
        with urllib.request.urlopen(urllib.request.Request(url, data=data), timeout=timeout) as r:
            return r.status, json.loads(r.read())
    except urllib.error.HTTPError as e:
        return e.code, json.loads(e.read() or b"{}")


def _pairs(n: int) -> list[str]:
    sizes = []
    for p in sorted(REVISIONS.iterdir()):
        if (p / "old.step").exists():
            sizes.append(((p / "old.step").stat().st_size + (p / "new.step").stat().st_size, p.name))
    return [name for _, name in sorted(sizes)[:n]]


def _in_process(names: list[str]) -> dict[str, tuple[float, list]]:
    """Per pair: warm in-process read + match seconds, one thread, and the face matches."""
    from brepmatch.threads import configure

    configure(1)
    from brepmatch.loading.part import load
    from brepmatch.matching.result import to_json
    from brepmatch.methods import match

    out = {}
    for name in names:
        t = time.perf_counter()
        a, b = load(REVISIONS / name / "old.step"), load(REVISIONS / name / "new.step")
        faces = to_json(match(a, b), a, b)["faces"]
        out[name] = (time.perf_counter() - t, faces)
    for name in names[:1]:  # the first call loaded the model: time it again warm
        t = time.perf_counter()
        a, b = load(REVISIONS / name / "old.step"), load(REVISIONS / name / "new.step")
        match(a, b)
        out[name] = (time.perf_counter() - t, out[name][1])
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--requests", type=int, default=200)
    ap.add_argument("--clients", type=int, default=8)
    ap.add_argument("--pairs", type=int, default=12)
    ap.add_argument("--workers", type=int, default=None)
    args = ap.parse_args()
    names = _pairs(args.pairs)
    base = _in_process(names)
    port = _free_port()
    cmd = [
        sys.executable,
        "-m",
        "brepmatch.cli.main",
        "serve",
        "--root",
        str(REVISIONS),
        "--port",
        str(port),
        "--quiet",
    ]
    if args.workers:
        cmd += ["--workers", str(args.workers)]
    server = subprocess.Popen(cmd, cwd=ROOT)
    url = f"http://127.0.0.1:{port}"
    try:
        for _ in range(600):
            try:
                urllib.request.urlopen(url + "/health", timeout=1)
                break
            except OSError:
                time.sleep(0.2)
        workers = json.loads(urllib.request.urlopen(url + "/health").read())["workers"]

        def one(k: int) -> tuple[str, int, float, bool]:
            name = names[k % len(names)]
            t = time.perf_counter()
            code, body = _post(
                url + "/match", {"original_path": f"{name}/old.step", "updated_path": f"{name}/new.step"}
            )
            same = code == 200 and body.get("faces") == base[name][1]
            return name, code, time.perf_counter() - t, same

        alone = [one(k) for k in range(len(names))]  # one client: the service's own overhead
        t0 = time.perf_counter()
        with ThreadPoolExecutor(args.clients) as ex:
            results = list(ex.map(one, range(args.requests)))
        wall = time.perf_counter() - t0
        t = time.perf_counter()
        bad_code, bad = _post(url + "/match", {"original_path": "../../etc/passwd", "updated_path": "x"})
        bad_s = time.perf_counter() - t
    finally:
        server.terminate()
        server.wait(30)
    lat = sorted(r[2] for r in results)
    failed = sum(r[1] != 200 for r in results)
    wrong = sum(r[1] == 200 and not r[3] for r in results)
    p50_base = statistics.median(base[r[0]][0] for r in results)
    p50, p90 = statistics.median(lat), lat[int(0.9 * (len(lat) - 1))]
    print(
        f"{os.cpu_count()} CPUs, {workers} workers, {args.clients} clients, "
        f"{args.requests} requests, {len(names)} pairs"
    )
    print(f"failed {failed}, answers differing from in-process {wrong}, lost {args.requests - len(results)}")
    print(f"latency p50 {p50:.2f} s, p90 {p90:.2f} s, max {lat[-1]:.2f} s")
    print(f"in-process read + match p50 {p50_base:.2f} s; latency p50 / in-process p50 {p50 / p50_base:.2f}")
    print(f"throughput {args.requests / wall:.2f} requests/s ({wall:.0f} s)")
    overhead = statistics.median(r[2] / base[r[0]][0] for r in alone)
    print(f"one client at a time: latency / in-process, median over the pairs {overhead:.2f}")
    print(f"bad path: {bad_code} in {bad_s * 1000:.0f} ms: {bad.get('detail')}")


if __name__ == "__main__":
    main()
