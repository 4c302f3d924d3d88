"""Patterns of holes recognised on procedural parts with known patterns, and turned."""

from __future__ import annotations

import numpy as np
import parts
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from OCP.BRepAlgoAPI import BRepAlgoAPI_Cut
from OCP.BRepPrimAPI import BRepPrimAPI_MakeCylinder
from OCP.gp import gp_Ax2, gp_Dir, gp_Pnt

from brepmatch.kernel.placement import moved
from brepmatch.loading.part import from_shape
from brepmatch.matching.alignment import random_motion
from brepmatch.recognition import Pattern, Recognised, recognise
from brepmatch.recognition.patterns import symmetries

TOL = 1e-6 * float(np.linalg.norm((90.0, 60.0, 8.0)))


def _found(shape) -> Recognised:
    part = from_shape(shape)
    return recognise(part.graph, part.features)


def _plate(holes, from_top=()):
    """A 90 x 60 x 8 plate with through holes (x, y, r); those listed in ``from_top`` are cut
    by a tool pointing down, so their bores' axes run the other way."""
    s = parts.box(90.0, 60.0, 8.0)
    for k, (x, y, r) in enumerate(holes):
        if k in from_top:
            tool = BRepPrimAPI_MakeCylinder(gp_Ax2(gp_Pnt(x, y, 9.0), gp_Dir(0, 0, -1)), r, 10.0).Shape()
            s = BRepAlgoAPI_Cut(s, tool).Shape()
        else:
            s = parts.hole(s, x, y, r)
    return s


def _xy(found: Recognised, members) -> np.ndarray:
    return np.array([found.holes[m].position[:2] for m in members])


def test_a_row_of_equal_holes_is_one_linear_pattern_in_place_order():
    row = [(10.0 * k + 10.0, 10.0, 2.0) for k in range(4)]
    found = _found(_plate(row, from_top=(1, 2)))
    (p,) = found.patterns
    assert p.kind == "linear" and p.counts == (4,) and abs(p.pitches[0] - 10.0) <= TOL
    xy = _xy(found, p.members)
    assert np.abs(np.diff(xy[:, 0]) - 10.0 * np.sign(p.directions[0][0])).max() <= TOL
    assert np.abs(np.abs(p.directions[0]) - (1, 0, 0)).max() <= 1e-9
    faces, edges, vertices = p.entities(found.holes)
    assert set(faces) == {f for h in found.holes for f in h.faces} and len(edges) and len(vertices)


def test_a_lattice_of_equal_holes_is_a_grid_row_by_row():
    lattice = [(10.0 + 12.0 * i, 10.0 + 15.0 * j, 1.5) for j in range(2) for i in range(3)]
    found = _found(_plate(lattice + [(80.0, 50.0, 3.0)]))
    (p,) = found.patterns
    assert p.kind == "grid" and sorted(p.counts) == [2, 3] and len(p.members) == 6
    pitches = dict(zip(p.counts, p.pitches, strict=True))
    assert abs(pitches[3] - 12.0) <= TOL and abs(pitches[2] - 15.0) <= TOL
    xy = _xy(found, p.members).reshape(p.counts[1], p.counts[0], 2)
    u, v = (np.array(d[:2]) for d in p.directions)
    assert np.abs(np.diff(xy, axis=1) - p.pitches[0] * u).max() <= TOL
    assert np.abs(np.diff(xy, axis=0) - p.pitches[1] * v).max() <= TOL
    assert found.holes[p.members[0]].faces[0] == min(found.holes[m].faces[0] for m in (p.members[0], p.members[-1]))


def test_a_ring_of_holes_is_circular_and_turns_right_handed_about_the_axis():
    found = _found(parts.flange(6))
    (p,) = found.patterns
    assert p.kind == "circular" and p.counts == (6,) and abs(p.pitches[0] - 60.0) <= 1e-6
    assert abs(p.radius - 20.0) <= TOL and np.abs(p.centre[:2]).max() <= TOL
    xy = _xy(found, p.members)
    turn = np.degrees(np.diff(np.unwrap(np.arctan2(xy[:, 1], xy[:, 0]))))
    assert np.abs(turn - 60.0 * np.sign(p.directions[0][2])).max() <= 1e-6
    # an arc of three, 40 degrees apart, is a ring's part; the bore is no member
    (arc,) = _found(parts.flange(3, 40.0)).patterns
    assert arc.kind == "circular" and arc.counts == (3,) and abs(arc.pitches[0] - 40.0) <= 1e-6


def test_unequal_or_irregular_holes_make_no_pattern_of_them():
    # the fourth hole is wider: the other three are the row
    found = _found(_plate([(10.0, 10.0, 2.0), (20.0, 10.0, 2.0), (30.0, 10.0, 2.0), (40.0, 10.0, 2.5)]))
    (p,) = found.patterns
    assert p.counts == (3,) and all(found.holes[m].diameter < 4.5 for m in p.members)
    # unequal steps, off the line, or an L of unequal arms: no pattern
    for holes in (
        [(10.0, 10.0, 2.0), (20.0, 10.0, 2.0), (35.0, 10.0, 2.0)],
        [(10.0, 10.0, 2.0), (20.0, 10.0, 2.0), (30.0, 12.0, 2.0)],
        [(10.0, 10.0, 2.0), (20.0, 10.0, 2.0), (10.0, 25.0, 2.0)],
    ):
        assert _found(_plate(holes)).patterns == []


@given(st.integers(0, 2**32 - 1), st.sampled_from(["row", "grid", "ring"]))
@settings(max_examples=12, deadline=None)
def test_the_same_patterns_are_found_on_the_part_turned(seed, kind):
    shape = {
        "row": lambda: _plate([(10.0 * k + 10.0, 10.0, 2.0) for k in range(5)], from_top=(3,)),
        "grid": lambda: _plate([(10.0 + 10.0 * i, 10.0 + 10.0 * j, 1.5) for j in range(2) for i in range(2)]),
        "ring": lambda: parts.flange(5),
    }[kind]()
    m = random_motion(np.random.default_rng(seed), 200.0)
    a, b = _found(shape), _found(moved(shape, m))
    assert len(a.patterns) == len(b.patterns) == 1
    p, q = a.patterns[0], b.patterns[0]
    assert (p.kind, p.members, p.counts) == (q.kind, q.members, q.counts)
    assert np.abs(np.array(p.pitches) - q.pitches).max() <= 1e-6 and abs(p.radius - q.radius) <= TOL
    for d, e in zip(p.directions, q.directions, strict=True):
        assert np.abs(m[:3, :3] @ d - e).max() <= 1e-9
    assert np.abs(m[:3, :3] @ p.centre + m[:3, 3] - q.centre).max() <= 10 * TOL


def _side_holes(dy=0.0):
    """A 40 x 30 x 20 block with a blind hole (radius 2, 5 deep) in each end face, facing each
    other at (y, z) = (15, 10), the second ``dy`` further along y."""
    s = parts.box(40.0, 30.0, 20.0)
    for x0, d in ((-1.0, 1.0), (41.0, -1.0)):
        y = 15.0 + (dy if d < 0 else 0.0)
        tool = BRepPrimAPI_MakeCylinder(gp_Ax2(gp_Pnt(x0, y, 10.0), gp_Dir(d, 0, 0)), 2.0, 6.0).Shape()
        s = BRepAlgoAPI_Cut(s, tool).Shape()
    return s


def test_two_holes_facing_each_other_are_a_mirrored_pair():
    found = _found(_side_holes())
    (p,) = found.patterns
    assert p.kind == "mirrored" and p.members == (0, 1) and p.counts == (2,)
    a, b = (found.holes[m] for m in p.members)
    assert abs(p.pitches[0] - 40.0) <= TOL and np.abs(np.abs(p.directions[0]) - (1, 0, 0)).max() <= 1e-9
    assert np.abs(p.centre - (20.0, 15.0, 10.0)).max() <= TOL and np.abs(a.axis + b.axis).max() <= 1e-9
    assert _found(_side_holes(dy=3.0)).patterns == []  # not each other's mirror image


def test_mirrored_patterns_are_found_again_on_the_part_turned():
    shape = _side_holes()
    for seed in range(3):
        m = random_motion(np.random.default_rng(seed), 200.0)
        (p,), (q,) = _found(shape).patterns, _found(moved(shape, m)).patterns
        assert (p.kind, p.members) == (q.kind, q.members)
        assert np.abs(m[:3, :3] @ p.centre + m[:3, 3] - q.centre).max() <= 10 * TOL


@pytest.mark.parametrize(
    ("kind", "counts", "pitch", "n_sym"),
    [
        ("linear", (4,), 10.0, 2),
        ("circular", (6,), 60.0, 12),
        ("circular", (3,), 40.0, 2),
        ("grid", (3, 2), 10.0, 4),
        ("grid", (2, 2), 10.0, 8),
        ("mirrored", (4,), 30.0, 2),
    ],
)
def test_a_pattern_reads_the_same_in_its_symmetries_only(kind, counts, pitch, n_sym):
    n = int(np.prod(counts))
    p = Pattern(kind, tuple(range(n)), counts, (pitch,) * len(counts), (np.eye(3)[0],), np.zeros(3), 0.0)
    sym = symmetries(p)
    assert len(sym) == len(set(sym)) == n_sym and all(sorted(s) == list(range(n)) for s in sym)
    assert tuple(range(n)) in sym
