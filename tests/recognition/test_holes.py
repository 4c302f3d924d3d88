"""Holes recognised on procedural parts with known holes, and on the same parts turned."""

from __future__ import annotations

import numpy as np
import parts
from hypothesis import given, settings
from hypothesis import strategies as st

from brepmatch.features import surfaces as S
from brepmatch.kernel.placement import moved
from brepmatch.loading.part import from_shape
from brepmatch.matching.alignment import random_motion
from brepmatch.recognition import Recognised, recognise


def _found(shape) -> tuple[Recognised, float]:
    """What is recognised on ``shape``, and the tolerance a parameter must meet (1e-6 of the
    part's box diagonal)."""
    part = from_shape(shape)
    box = part.features.bbox()
    return recognise(part.graph, part.features), 1e-6 * float(np.linalg.norm(box[3:] - box[:3]))


def _plate():
    """An 80 x 40 x 10 plate with one hole of each kind along y = 10, top face at z = 10."""
    s = parts.box(80.0, 40.0, 10.0)
    s = parts.counterbored(s, 10.0, 10.0, 2.0, 4.0, 3.0, 10.0)
    s = parts.countersunk(s, 25.0, 10.0, 2.0, 4.0, 10.0)
    s = parts.blind(s, 40.0, 10.0, 2.5, 6.0, 10.0)
    s = parts.blind(s, 55.0, 10.0, 2.5, 6.0, 10.0, point=True)
    return parts.hole(s, 70.0, 10.0, 3.0)


def _by_x(found: Recognised) -> list:
    return sorted(found.holes, key=lambda h: h.position[0])


def test_simple_through_holes_are_found_with_their_diameter_depth_and_place():
    found, tol = _found(parts.box_with_holes())
    holes = sorted(found.holes, key=lambda h: (h.position[0], h.position[1]))
    assert [h.form for h in holes] == ["simple"] * 3 and all(h.through for h in holes)
    for h, (x, y, r) in zip(holes, ((10.0, 10.0, 3.0), (20.0, 22.0, 4.0), (30.0, 10.0, 2.0)), strict=True):
        assert abs(h.diameter - 2 * r) <= tol and abs(h.depth - 8.0) <= tol
        assert np.abs(h.position[:2] - (x, y)).max() <= tol and min(abs(h.position[2]), abs(h.position[2] - 8)) <= tol
        assert 1 - abs(h.axis[2]) <= 1e-12 and len(h.faces) == 1 and h.steps == ((h.diameter, h.depth),)


def test_each_form_of_hole_is_told_apart_with_its_steps_and_opening():
    found, tol = _found(_plate())
    cb, cs, flat, pointed, plain = _by_x(found)
    forms = [h.form for h in (cb, cs, flat, pointed, plain)]
    assert forms == ["counterbored", "countersunk", "simple", "simple", "simple"]
    assert [h.through for h in (cb, cs, flat, pointed, plain)] == [True, True, False, False, True]
    # counterbore: the 8 mm bore 3 deep from the top, then the 4 mm bore through
    assert len(cb.steps) == 2 and np.abs(np.array(cb.steps) - ((8.0, 3.0), (4.0, 7.0))).max() <= tol
    assert abs(cb.diameter - 4.0) <= tol and abs(cb.depth - 10.0) <= tol and len(cb.faces) == 3
    # the countersink opens at the top whatever way its bore's axis runs
    for h in (cb, cs, flat, pointed):
        assert abs(h.position[2] - 10.0) <= tol and np.abs(h.axis - (0, 0, -1)).max() <= 1e-9
    assert abs(flat.depth - 6.0) <= tol and len(flat.faces) == 2
    assert abs(pointed.depth - 8.5) <= tol and abs(pointed.steps[0][1] - 6.0) <= tol
    assert abs(plain.diameter - 6.0) <= tol and abs(plain.depth - 10.0) <= tol


def test_a_hole_lists_the_faces_edges_and_vertices_it_is_made_of():
    part = from_shape(_plate())
    found = recognise(part.graph, part.features)
    codes = part.features.surfaces.code
    for h in found.holes:
        assert all(codes[f] in (S.CYLINDER, S.CONE, S.PLANE) for f in h.faces)
        face_edges = {(int(f), int(e)) for f, e in part.graph.face_edges()}
        assert set(h.edges) == {e for f, e in face_edges if f in h.faces}
        assert set(h.vertices) == {int(v) for e in h.edges for v in part.graph.edge_vertices[e] if v >= 0}
    # the plate's outside faces belong to no hole
    in_holes = {f for h in found.holes for f in h.faces}
    assert len(in_holes) == sum(len(h.faces) for h in found.holes) and len(in_holes) < part.graph.n_faces - 5


def test_outside_cylinders_and_plain_solids_hold_no_hole():
    for shape in (parts.cylinder(), parts.box(), parts.sphere(), parts.filleted_chamfered_block()):
        found, _ = _found(shape)
        assert found.holes == [] and found.patterns == []
    # part turns of a cylinder are no bore: a concave fillet, a milled slot's two ends
    for shape in (parts.inner_fillet_block(), parts.stadium_slot(parts.box(60.0, 30.0, 8.0), 15.0, 40.0, 15.0, 4.0)):
        codes = from_shape(shape).features.surfaces.code
        assert (codes == S.CYLINDER).sum() >= 1 and _found(shape)[0].holes == []
    # a flange's rim is outside; its bore and ring of holes are inside
    found, _ = _found(parts.flange())
    assert len(found.holes) == 7 and max(h.diameter for h in found.holes) < 17.0


@given(st.integers(0, 2**32 - 1))
@settings(max_examples=12, deadline=None)
def test_the_same_holes_are_found_on_the_part_turned(seed):
    shape = _plate()
    m = random_motion(np.random.default_rng(seed), 200.0)
    (a, tol), (b, _) = _found(shape), _found(moved(shape, m))
    assert len(a.holes) == len(b.holes) == 5
    r, t = m[:3, :3], m[:3, 3]
    for h, g in zip(a.holes, b.holes, strict=True):
        assert (h.faces, h.edges, h.vertices, h.form, h.through) == (g.faces, g.edges, g.vertices, g.form, g.through)
        assert abs(h.diameter - g.diameter) <= tol and abs(h.depth - g.depth) <= tol
        assert np.abs(np.array(h.steps) - np.array(g.steps)).max() <= tol
        assert np.abs(r @ h.axis - g.axis).max() <= 1e-9 and np.abs(r @ h.position + t - g.position).max() <= tol
