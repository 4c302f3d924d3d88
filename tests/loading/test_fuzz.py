"""Fuzzing the readers: damaged copies of a STEP part, made at test time, each matched from the
command line in its own process. Every case ends with exit 0 or 2, no traceback, no signal,
no output file on failure, and never a silently different solid: a load that differs from the
clean part must come with a warning."""

from __future__ import annotations

import json
import random
import re
import subprocess
import sys

import pytest

from brepmatch.loading.part import example_pair

MODES = ("truncated", "flipped", "duplicated", "dropped", "shuffled", "garbled", "huge", "empty", "random")

DRIVER = """
import json, sys
from brepmatch.cli.main import main
code = main(["match", sys.argv[1], sys.argv[2], "--method", "exact", "-o", sys.argv[3], "--quiet"])
same = None
if code == 0:
    from brepmatch.loading.part import load
    a, b = load(sys.argv[1]), load(sys.argv[2])
    area = lambda p: float(p.features.surfaces.area.sum())
    same = a.counts() == b.counts() and abs(area(a) - area(b)) <= 1e-6 * area(b)
    print("WARNINGS " + json.dumps(a.warnings))
print("RESULT " + json.dumps({"code": code, "same": same}))
"""


def _damage(text: str, mode: str, rng: random.Random) -> bytes:
    lines = text.splitlines()
    body = [i for i, line in enumerate(lines) if line.startswith("#")]
    if mode == "truncated":
        return text.encode()[: rng.randrange(len(text) // 4, len(text) - 10)]
    if mode == "flipped":
        data = bytearray(text.encode())
        for i in rng.sample(range(len(data) // 3, len(data) - 40), 12):
            data[i] ^= 1 << rng.randrange(8)
        return bytes(data)
    if mode == "duplicated":
        for i in sorted(rng.sample(body, 6), reverse=True):
            lines.insert(i, lines[i])
    elif mode == "dropped":
        for i in sorted(rng.sample(body, 4), reverse=True):
            del lines[i]
    elif mode == "shuffled":  # references swapped between entities
        for i in rng.sample(body, 6):
            refs = re.findall(r"#\d+", lines[i].split("=", 1)[-1])
            if refs:
                lines[i] = lines[i].replace(refs[0], f"#{rng.randrange(1, len(body))}", 1)
    elif mode == "garbled":
        for i in rng.sample([i for i in body if "CARTESIAN_POINT" in lines[i]], 4):
            lines[i] = re.sub(r"\(([-0-9.E+]+),", "(1.E+30,", lines[i], count=1)
    elif mode == "huge":
        for i in rng.sample(body, 5):
            lines[i] = lines[i].replace("0.", "9e99", 1)
    elif mode == "empty":
        return b""
    elif mode == "random":
        return bytes(rng.randrange(256) for _ in range(4096))
    return ("\n".join(lines) + "\n").encode()


@pytest.mark.parametrize("seed", [0, 1])
@pytest.mark.parametrize("mode", MODES)
def test_damaged_step_is_loaded_honestly_or_refused(mode, seed, tmp_path):
    clean = example_pair()[0]
    damaged = tmp_path / f"{mode}.step"
    damaged.write_bytes(_damage(clean.read_text(), mode, random.Random(seed)))
    out = tmp_path / "m.json"
    run = subprocess.run(
        [sys.executable, "-c", DRIVER, str(damaged), str(clean), str(out)], capture_output=True, text=True, timeout=300
    )
    assert run.returncode == 0, f"the process died ({run.returncode}): {run.stderr[-500:]}"  # no signal, no crash
    assert "Traceback" not in run.stderr
    result = json.loads(run.stdout.rsplit("RESULT ", 1)[1])
    assert result["code"] in (0, 2)
    if result["code"] == 2:
        assert not out.exists() and len(run.stderr.strip().splitlines()) == 1
    else:
        warnings = json.loads(run.stdout.split("WARNINGS ", 1)[1].splitlines()[0])
        assert result["same"] or warnings, "loaded silently as another part"
