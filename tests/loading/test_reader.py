import os
import signal
import time

import parts
import pytest

from brepmatch.errors import BadInputError
from brepmatch.kernel.io import write_brep
from brepmatch.loading import reader
from brepmatch.loading.part import load
from brepmatch.settings import ReadLimits


def test_missing_file(tmp_path):
    with pytest.raises(BadInputError, match="no such file"):
        load(tmp_path / "nope.step")


def test_directory(tmp_path):
    with pytest.raises(BadInputError, match="directory"):
        load(tmp_path)


def test_empty(tmp_path):
    p = tmp_path / "e.step"
    p.write_bytes(b"")
    with pytest.raises(BadInputError, match="empty"):
        load(p)


def test_not_cad(tmp_path):
    p = tmp_path / "x.step"
    p.write_text("hello, this is not a CAD file\n" * 10)
    with pytest.raises(BadInputError, match="not a STEP, IGES, BREP or Parasolid"):
        load(p)


def test_truncated(tmp_path, step_file):
    good = step_file(parts.box_with_holes()).read_bytes()
    p = tmp_path / "t.step"
    p.write_bytes(good[: len(good) // 2])
    with pytest.raises(BadInputError, match="truncated"):
        load(p)


def test_no_geometry(tmp_path):
    p = tmp_path / "g.step"
    p.write_text(
        "ISO-10303-21;\nHEADER;\nFILE_DESCRIPTION((''),'2;1');\nFILE_NAME('g','',(''),(''),'','','');\n"
        "FILE_SCHEMA(('AUTOMOTIVE_DESIGN'));\nENDSEC;\nDATA;\nENDSEC;\nEND-ISO-10303-21;\n"
    )
    with pytest.raises(BadInputError, match=r"g\.step: "):
        load(p)


def test_too_large_says_both_sizes_in_real_units(tmp_path, step_file):
    p = step_file(parts.box())
    kib = p.stat().st_size / 1024
    with pytest.raises(
        BadInputError, match=rf"file is {kib:.3g} KiB, over the 1 KiB limit \(set BREPMATCH_MAX_FILE_MB"
    ):
        load(p, limits=ReadLimits(max_file_mb=1 / 1024))


def test_kernel_crash_becomes_bad_input(step_file, monkeypatch):
    p = step_file(parts.box())

    def crash(path, fmt, number_notes=True):
        os.kill(os.getpid(), signal.SIGSEGV)

    monkeypatch.setattr(reader, "_read_any", crash)  # what the reading child calls
    with pytest.raises(BadInputError, match="crashed"):
        load(p)


def test_hang_becomes_bad_input(step_file, monkeypatch):
    p = step_file(parts.box())

    def hang(path, fmt, number_notes=True):
        time.sleep(60)

    monkeypatch.setattr(reader, "_read_any", hang)
    t0 = time.perf_counter()
    with pytest.raises(BadInputError, match="longer than"):
        load(p, timeout=1.0)
    assert time.perf_counter() - t0 < 10


def test_formats_and_extensions(tmp_path, step_file):
    s = parts.box_with_holes()
    a = load(step_file(s, "upper.STP"))
    b_path = tmp_path / "p.brep"
    write_brep(s, b_path)
    b = load(b_path)
    from OCP.IGESControl import IGESControl_Writer

    w = IGESControl_Writer("MM", 1)
    w.AddShape(s)
    w.ComputeModel()
    assert w.Write(str(tmp_path / "p.igs"))
    c = load(tmp_path / "p.igs")
    assert a.counts() == b.counts()
    assert c.counts()["faces"] == a.counts()["faces"]
    assert a.fmt == "step" and b.fmt == "brep" and c.fmt == "iges"


def test_isolated_and_direct_reads_agree(step_file):
    p = step_file(parts.filleted_chamfered_block())
    a, b = load(p), load(p, isolate=False)
    assert a.counts() == b.counts()
    assert (a.features.face == b.features.face).all()
    assert (a.graph.coedge_edge == b.graph.coedge_edge).all()


def test_multi_solid(step_file):
    part = load(step_file(parts.multi_solid()))
    assert part.solids == 3
    assert part.counts()["faces"] == 6 + 6 + 3
    assert sorted(set(part.graph.face_solid.tolist())) == [0, 1, 2]
    assert not part.warnings


def test_sheet_is_accepted_with_warning(step_file):
    part = load(step_file(parts.single_face_sheet()))
    assert part.solids == 0
    assert part.counts()["faces"] == 1
    assert any("no solid" in w for w in part.warnings)
    assert (part.graph.edge_convexity == -1).all()


def test_shape_without_faces(tmp_path):
    from OCP.BRep import BRep_Builder
    from OCP.BRepBuilderAPI import BRepBuilderAPI_MakeEdge
    from OCP.gp import gp_Pnt
    from OCP.TopoDS import TopoDS_Compound

    comp = TopoDS_Compound()
    b = BRep_Builder()
    b.MakeCompound(comp)
    empty = tmp_path / "empty.brep"
    write_brep(comp, empty)
    with pytest.raises(BadInputError, match="no faces"):
        load(empty)
    b.Add(comp, BRepBuilderAPI_MakeEdge(gp_Pnt(0, 0, 0), gp_Pnt(1, 0, 0)).Edge())
    wire = tmp_path / "wire.brep"
    write_brep(comp, wire)
    with pytest.raises(BadInputError, match="1 edges and 2 vertices"):
        load(wire)


@pytest.mark.parametrize("seed", range(6))
def test_corrupted_step_never_escapes_as_internal_error(tmp_path, step_file, seed):
    import random

    src = bytearray(step_file(parts.filleted_chamfered_block()).read_bytes())
    rng = random.Random(seed)
    for _ in range(60):
        src[rng.randrange(len(src))] = rng.choice(b"#=(),;0123456789.E-'")
    p = tmp_path / "mut.step"
    p.write_bytes(bytes(src))
    try:
        part = load(p, timeout=30.0)  # a kernel that spins on a mutation is an error, not a stuck suite
    except BadInputError as exc:
        assert str(p) in str(exc)
    else:
        assert part.counts()["faces"] > 0
