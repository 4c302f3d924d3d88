"""Binary ``.x_b`` and multi-body / assembly XT files, made at test time from the shared text
samples (skipped without ../shared/xt): the writer's round trip, then loading them."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import xt_files

from brepmatch.errors import BadInputError
from brepmatch.loading.part import load
from brepmatch.loading.xt.parser import XtFormatError, parse, parse_binary, parse_bytes
from brepmatch.loading.xt.writer import write_binary, write_text

XT = Path(__file__).resolve().parents[3].parent / "shared" / "xt"
ONSHAPE = XT / "onshape-variations" / "BrepsWithReference"
need = pytest.mark.skipif(not ONSHAPE.exists(), reason="../shared/xt not present")


def _parsed(path: Path):
    return parse(path.read_text(encoding="latin-1"))


def _samples(k: int) -> list[Path]:
    return sorted(ONSHAPE.glob("*V0.x_t"))[:k]


def _same_nodes(a, b) -> bool:
    return list(a.nodes) == list(b.nodes) and all(a.nodes[i].fields == b.nodes[i].fields for i in a.nodes)


@need
def test_writer_round_trips_every_sample_as_text_and_binary():
    files = sorted(XT.rglob("*.x_t"))
    assert len(files) >= 20
    for f in files:
        x = _parsed(f)
        t, b = parse(write_text(x)), parse_binary(write_binary(x))
        assert _same_nodes(x, t) and _same_nodes(x, b), f.name
        assert b.schema == x.schema and b.modeller_version == x.modeller_version
        assert b.header["FORMAT"] == "binary"


@need
def test_binary_part_loads_as_its_text_twin(tmp_path):
    src = _samples(1)[0]
    xb = tmp_path / "part.x_b"
    xb.write_bytes(write_binary(_parsed(src)))
    a, b = load(src), load(xb)
    assert b.fmt == "xb" and a.counts() == b.counts()
    assert np.array_equal(a.features.face, b.features.face) and np.array_equal(a.features.edge, b.features.edge)
    assert b.attributes == a.attributes  # XT attributes (ids, names) come through too


@need
def test_binary_without_a_text_header_loads(tmp_path):
    data = write_binary(_parsed(_samples(1)[0]))
    bare = data[data.index(b"PS") :]
    assert parse_bytes(bare).nodes.keys() == parse_bytes(data).nodes.keys()


@need
@pytest.mark.parametrize("cut", [0.1, 0.5, 0.97])
def test_truncated_binary_is_one_clear_error(tmp_path, cut):
    data = write_binary(_parsed(_samples(1)[0]))
    p = tmp_path / "cut.x_b"
    p.write_bytes(data[: int(len(data) * cut)])
    with pytest.raises(BadInputError):
        load(p)
    r = subprocess.run([sys.executable, "-m", "brepmatch.cli.main", "inspect", str(p)], capture_output=True, text=True)
    assert r.returncode == 2 and r.stderr.count("\n") == 1 and "Traceback" not in r.stderr


def test_binary_garbage_after_ps_is_refused():
    with pytest.raises(XtFormatError):
        parse_bytes(b"PS\x00\x00\x00\x05hello")
    with pytest.raises(XtFormatError, match="65535 bytes in a 9-byte file"):
        parse_bytes(b"PS\x00\x00\xff\xffabc")
    with pytest.raises(XtFormatError, match="truncated"):
        parse_bytes(b"PS\x00\x00\x00\x05ab")


def _centres(shape) -> np.ndarray:
    """Each face's first-sample centre (mm), in the part's face order."""
    from brepmatch.kernel.topology import entity_lists
    from brepmatch.kernel.xt_build import centre

    return np.array([centre(f) for f in entity_lists(shape)[0]])


@need
def test_two_bodies_in_one_file_load_as_two_solids(tmp_path):
    a_path, b_path = _samples(2)
    a, b = _parsed(a_path), _parsed(b_path)
    p = tmp_path / "two.x_t"
    p.write_text(write_text(xt_files.several_bodies([a, b])), encoding="latin-1")
    both, pa, pb = load(p), load(a_path), load(b_path)
    assert both.solids == 2
    assert both.counts() == {k: pa.counts()[k] + pb.counts()[k] for k in pa.counts()}
    assert any("2 bodies read as one part" in w for w in both.warnings)


@need
def test_an_assembly_places_its_bodies_by_their_transforms(tmp_path):
    from brepmatch.kernel.ops import volume

    a_path, b_path = _samples(2)
    a, b = _parsed(a_path), _parsed(b_path)
    turn = xt_files.rotation_z(90.0, (250.0, -40.0, 10.0))
    p = tmp_path / "asm.x_b"  # binary too: both new readings at once
    p.write_bytes(write_binary(xt_files.assembly([a, b, b], [None, turn, np.eye(4)])))
    asm, pa, pb = load(p), load(a_path), load(b_path)
    assert asm.solids == 3
    na, nb = pa.counts()["faces"], pb.counts()["faces"]
    assert asm.counts()["faces"] == na + 2 * nb
    got, ref = _centres(asm.shape), _centres(pb.shape)
    want = ref @ turn[:3, :3].T + turn[:3, 3]
    assert np.abs(got[na : na + nb] - want).max() < 1e-6  # the turned instance
    assert np.abs(got[na + nb :] - ref).max() < 1e-6  # the identity instance
    assert np.abs(got[:na] - _centres(pa.shape)).max() < 1e-9  # the body with no transform
    assert abs(volume(asm.shape) - volume(pa.shape) - 2 * volume(pb.shape)) < 1e-4 * volume(
        asm.shape
    )  # volume integration noise


@need
def test_a_scaling_instance_is_refused(tmp_path):
    a = _parsed(_samples(1)[0])
    x = xt_files.assembly([a], [np.eye(4)])
    tr = next(n for n in x.nodes.values() if n.name == "TRANSFORM")
    tr.fields["scale"] = 2.0
    p = tmp_path / "scaled.x_t"
    p.write_text(write_text(x), encoding="latin-1")
    with pytest.raises(BadInputError, match="scales"):
        load(p)
