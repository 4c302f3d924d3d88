"""Fuzzing the readers: damaged copies of a STEP part and of a Parasolid part (text and binary,
the latter from a shared sample, skipped without ../shared/xt), made at test time, each matched
from the command line in its own process. Every case ends with exit 0 or 2, no traceback, no signal,
no output file on failure, and never a silently different solid: a load that differs from the
clean part must come with a warning."""

from __future__ import annotations

import json
import random
import re
import subprocess
import sys
from pathlib import Path

import pytest

from brepmatch.loading.part import example_pair

XT_SAMPLE = (
    Path(__file__).resolve().parents[2].parent
    / "shared/xt/onshape-variations/BrepsWithReference"
    / "00f13aa3fd066c6d0da0978e_9c73eaea6ee23dccda0cfa8a_2b546eafcdd67fcf3feb5955_default_jjeeiV0.x_t"
)
XT_MODES = ("truncated", "flipped", "duplicated", "dropped", "shuffled", "garbled", "huge", "empty", "random")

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
    print("WARNINGS " + json.dumps([w for w in a.warnings if w not in b.warnings]))  # new ones only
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


def _damage_xt_nodes(clean: Path, mode: str, rng: random.Random) -> str:
    """Damage inside the node graph, written back as text: pointers sent to other nodes, or
    point coordinates garbled (nudged by a few mm) or made huge."""
    from brepmatch.loading.xt.parser import parse
    from brepmatch.loading.xt.writer import write_text

    x = parse(clean.read_text(encoding="latin-1"))
    if mode == "shuffled":
        fins = [n for n in x.nodes.values() if n.name in ("FIN", "EDGE", "LOOP")]
        for n in rng.sample(fins, 6):
            key = rng.choice([k for k, v in n.fields.items() if isinstance(v, int) and v > 1])
            n.fields[key] = rng.choice(list(x.nodes))
    else:
        points = [n for n in x.nodes.values() if n.name == "POINT"]
        for n in rng.sample(points, 3):
            p, k = list(n.fields["pvec"]), rng.randrange(3)
            p[k] = 1e30 if mode == "huge" else p[k] + rng.uniform(0.002, 0.01)  # metres
            n.fields["pvec"] = tuple(p)
    return write_text(x)


def _damage_xt(clean: Path, mode: str, rng: random.Random, binary: bool) -> bytes:
    from brepmatch.loading.xt.parser import parse
    from brepmatch.loading.xt.writer import write_binary

    if mode in ("shuffled", "garbled", "huge"):
        text = _damage_xt_nodes(clean, mode, rng)
        return write_binary(parse(text)) if binary else text.encode("latin-1")
    text = clean.read_text(encoding="latin-1")
    if binary:
        data = write_binary(parse(text))
        if mode == "truncated":
            return data[: rng.randrange(len(data) // 4, len(data) - 10)]
        if mode == "flipped":
            flipped = bytearray(data)
            for i in rng.sample(range(len(data) // 3, len(data) - 40), 12):
                flipped[i] ^= 1 << rng.randrange(8)
            return bytes(flipped)
    lines = text.splitlines()
    start = next(i for i, line in enumerate(lines) if line.startswith("**END_OF_HEADER")) + 1
    if mode in ("duplicated", "dropped"):
        for i in sorted(rng.sample(range(start + 1, len(lines) - 1), 3), reverse=True):
            if mode == "duplicated":
                lines.insert(i, lines[i])
            else:
                del lines[i]
        return ("\n".join(lines) + "\n").encode("latin-1")
    return _damage(text, mode, rng)


def _run_damaged(damaged: Path, clean: Path, tmp_path: Path) -> None:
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


@pytest.mark.parametrize("seed", [0, 1])
@pytest.mark.parametrize("mode", MODES)
def test_damaged_step_is_loaded_honestly_or_refused(mode, seed, tmp_path):
    clean = example_pair()[0]
    damaged = tmp_path / f"{mode}.step"
    damaged.write_bytes(_damage(clean.read_text(), mode, random.Random(seed)))
    _run_damaged(damaged, clean, tmp_path)


@pytest.mark.skipif(not XT_SAMPLE.exists(), reason="../shared/xt not present")
@pytest.mark.parametrize("binary", [False, True], ids=["x_t", "x_b"])
@pytest.mark.parametrize("mode", XT_MODES)
def test_damaged_parasolid_is_loaded_honestly_or_refused(mode, binary, tmp_path):
    if binary and mode in ("duplicated", "dropped"):
        pytest.skip("line damage is for text")
    damaged = tmp_path / f"{mode}.{'x_b' if binary else 'x_t'}"
    damaged.write_bytes(_damage_xt(XT_SAMPLE, mode, random.Random(3), binary))
    _run_damaged(damaged, XT_SAMPLE, tmp_path)
