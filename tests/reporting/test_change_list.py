"""The change list by construction: a known edit must read as what it is."""

from __future__ import annotations

import numpy as np
import parts
import pytest

from brepmatch.kernel import ops
from brepmatch.loading.part import from_shape, placed
from brepmatch.matching.alignment import rotation_about
from brepmatch.pipeline import match_pair
from brepmatch.reporting.changes import difference, direction, number


def _changes(a, b, **kw):
    got = match_pair(a, b, **kw)
    return difference(got.original, got.updated, got.matches)


def _holed(x: float, r: float = 3.0):
    """A plate with a hole at ``x`` and a fixed smaller one (so no turn of it looks the same)."""
    return parts.hole(parts.hole(parts.box(40.0, 30.0, 8.0), x, 12.0, r), 32.0, 22.0, 2.0)


def _only(diff, kind="faces", change=None, type_=None):
    rows = [e for e in diff.of(kind) if (change is None or e.change == change) and (type_ is None or e.type == type_)]
    assert len(rows) == 1, [(e.change, e.type, e.details) for e in diff.of(kind)]
    return rows[0]


def test_a_hole_moved_5_mm_reads_as_its_cylinder_moved_along_x():
    diff = _changes(from_shape(_holed(10.0)), from_shape(_holed(15.0)))
    hole = _only(diff, change="moved", type_="cylinder")
    assert hole.details == ("moved 5.0 mm along +X",) and abs(hole.shift - 5.0) < 1e-6
    # the two faces the hole passes through keep their area and perimeter: their boundary changed
    assert [e.details for e in diff.of("faces") if e.change == "modified"] == [("boundary changed",)] * 2
    assert diff.counts("faces")["unchanged"] == 5


def test_the_same_edit_on_a_turned_part_reads_in_the_originals_frame():
    motion = np.eye(4)
    motion[:3, :3] = rotation_about(np.array([0.0, 0.0, 1.0]), 90.0)
    motion[:3, 3] = (100.0, -20.0, 5.0)
    turned = placed(from_shape(_holed(15.0)), motion)
    diff = _changes(from_shape(_holed(10.0)), turned)
    assert "alignment found" in diff.alignment
    assert _only(diff, change="moved", type_="cylinder").details == ("moved 5.0 mm along +X",)
    assert diff.counts("faces")["unchanged"] == 5  # carried by the part's motion: not "moved"


def test_a_fillet_radius_change_reads_radius_a_to_b():
    def filleted(radius):
        s = parts.box(30.0, 20.0, 10.0)
        return ops.fillet(s, [parts.edge_at(s, 15.0, 0.0, 10.0)], radius)[0]

    diff = _changes(from_shape(filleted(2.0)), from_shape(filleted(3.0)))
    fillet = _only(diff, type_="cylinder")
    assert fillet.change == "modified" and "radius 2.0 → 3.0 mm" in fillet.details
    assert any(d.startswith("area ") for d in fillet.details)


def test_a_taller_box_reads_as_an_offset_top_and_bigger_sides():
    diff = _changes(from_shape(parts.box(30.0, 20.0, 10.0)), from_shape(parts.box(30.0, 20.0, 12.0)))
    words = sorted("; ".join(e.details) for e in diff.of("faces"))
    assert "moved 2.0 mm along +Z" in words  # the top: its shape kept
    assert words.count("area 300.0 → 360.0 mm² (+20.0 %)") == 2 and words.count("area 200.0 → 240.0 mm² (+20.0 %)") == 2
    edges = [e for e in diff.of("edges") if e.change == "modified"]
    assert len(edges) == 4 and all(e.details == ("now 12.0 mm long (was 10.0 mm)",) for e in edges)


def test_added_and_removed_faces_are_listed_with_what_they_are():
    diff = _changes(
        from_shape(parts.box(40.0, 30.0, 8.0)), from_shape(parts.hole(parts.box(40.0, 30.0, 8.0), 10.0, 12.0, 3.0))
    )
    added = _only(diff, change="added")
    assert added.type == "cylinder" and added.original is None and added.details == ("area 150.8 mm²",)
    assert diff.summary()[0] == "faces 7: 4 unchanged, 2 modified, 0 moved, 1 added, 0 removed"


def test_an_unchanged_pair_lists_nothing():
    diff = _changes(from_shape(_holed(10.0)), from_shape(_holed(10.0)))
    assert all(diff.of(kind) == [] for kind in ("faces", "edges", "vertices"))


@pytest.mark.parametrize(
    ("x", "words"), [(2.0, "2.0"), (3.175, "3.175"), (0.0104, "0.01"), (40.0, "40.0"), (1234.56, "1234.6")]
)
def test_numbers_read_as_a_person_writes_them(x, words):
    assert number(x) == words


def test_directions_name_an_axis_only_when_they_are_one():
    assert direction(np.array([0.0, 0.0, -3.0])) == "-Z" and direction(np.array([1.0, 0.01, 0.0])) == "+X"
    assert direction(np.array([1.0, 1.0, 0.0])) == "(0.71, 0.71, 0.00)"


def _bodies(x: float, r: float):
    """A holed plate and a filleted block beside it, one compound (two bodies); the plate's
    hole at ``x``, the block moved by ``r`` along +Y."""
    from OCP.BRep import BRep_Builder
    from OCP.gp import gp_Trsf, gp_Vec
    from OCP.TopLoc import TopLoc_Location
    from OCP.TopoDS import TopoDS_Compound

    comp = TopoDS_Compound()
    b = BRep_Builder()
    b.MakeCompound(comp)
    b.Add(comp, _holed(x))
    t = gp_Trsf()
    t.SetTranslationPart(gp_Vec(80.0, r, 0.0))
    b.Add(comp, parts.filleted_chamfered_block().Moved(TopLoc_Location(t)))
    return comp


def test_a_body_moved_on_its_own_is_one_line_and_its_faces_stay_unchanged():
    diff = _changes(from_shape(_bodies(10.0, 0.0)), from_shape(_bodies(15.0, 12.0)))
    lines = {b.change: b for b in diff.bodies}
    assert set(lines) == {"moved", "modified"}
    assert lines["moved"].motion == "moved 12.0 mm along +Y" and lines["moved"].faces["unchanged"] > 0
    assert sum(v for k, v in lines["moved"].faces.items() if k != "unchanged") == 0
    assert lines["modified"].faces["moved"] == 1 and lines["modified"].faces["modified"] == 2
    hole = _only(diff, change="moved", type_="cylinder")
    assert hole.details == ("moved 5.0 mm along +X",) and hole.body
