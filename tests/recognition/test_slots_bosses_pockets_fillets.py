"""Slots, bosses, pockets and fillet chains recognised on procedural parts with known ones, their
patterns, and all of them found again on the parts turned."""

from __future__ import annotations

import numpy as np
import parts
from hypothesis import given, settings
from hypothesis import strategies as st
from OCP.BRepAdaptor import BRepAdaptor_Curve
from OCP.BRepAlgoAPI import BRepAlgoAPI_Cut
from OCP.BRepFilletAPI import BRepFilletAPI_MakeFillet

from brepmatch.features import layout
from brepmatch.kernel.placement import moved
from brepmatch.loading.part import from_shape
from brepmatch.matching.alignment import random_motion
from brepmatch.recognition import Recognised, recognise


def _found(shape) -> tuple[Recognised, float]:
    part = from_shape(shape)
    box = part.features.bbox()
    return recognise(part.graph, part.features), 1e-6 * float(np.linalg.norm(box[3:] - box[:3]))


def _rounded_box(top_only: bool, r: float = 3.0):
    """A 40 x 30 x 20 box with its four top edges (or all twelve) rounded with radius ``r``."""
    b = parts.box(40.0, 30.0, 20.0)
    mk = BRepFilletAPI_MakeFillet(b)
    for e in parts.edges_of(b):
        c = BRepAdaptor_Curve(e)
        if not top_only or abs(c.Value(0.5 * (c.FirstParameter() + c.LastParameter())).Z() - 20.0) < 1e-9:
            mk.Add(r, e)
    return mk.Shape()


def _slotted():
    """A 60 x 30 x 8 plate with a through slot (8 wide, x 15..40 at y 15) and a blind one (4 wide,
    3 deep, x 10..30 at y 25)."""
    s = parts.stadium_slot(parts.box(60.0, 30.0, 8.0), 15.0, 40.0, 15.0, 4.0)
    return parts.blind_stadium_slot(s, 10.0, 30.0, 25.0, 2.0, 3.0, 8.0)


def test_through_and_blind_slots_are_found_with_width_length_depth_and_opening():
    found, tol = _found(_slotted())
    assert found.holes == [] and len(found.slots) == 2
    through, blind = sorted(found.slots, key=lambda x: x.width, reverse=True)
    assert through.through and not blind.through
    for x, (w, length, depth, centre) in zip(
        (through, blind), ((8.0, 33.0, 8.0, (27.5, 15.0)), (4.0, 24.0, 3.0, (20.0, 25.0))), strict=True
    ):
        assert max(abs(x.width - w), abs(x.length - length), abs(x.depth - depth)) <= tol
        assert np.abs(x.position[:2] - centre).max() <= tol and 1 - abs(x.direction[0]) <= 1e-12
    # the blind slot opens at the top and its floor (cut in pieces) is its own
    assert abs(blind.position[2] - 8.0) <= tol and np.abs(blind.axis - (0, 0, -1)).max() <= 1e-12
    assert len(blind.faces) > len(through.faces)
    # a slot's rounded ends are its own, not fillets
    assert not {f for c in found.fillets for f in c.faces} & {f for x in found.slots for f in x.faces}


def test_bosses_stand_on_a_face_and_shafts_or_rims_are_none():
    found, tol = _found(parts.bossed_plate())
    small, big = sorted(found.bosses, key=lambda b: b.diameter)
    assert abs(small.diameter - 8.0) <= tol and abs(small.height - 6.0) <= tol
    assert abs(big.diameter - 10.0) <= tol and abs(big.height - 8.0) <= tol
    for b, x in ((small, 15.0), (big, 40.0)):
        assert np.abs(b.position - (x, 20.0, 5.0)).max() <= tol and np.abs(b.axis - (0, 0, 1)).max() <= 1e-12
        assert len(b.faces) == 2  # the cylinder and its cap (the big one's holed by a hole of its own)
    (h,) = found.holes
    assert not set(h.faces) & set(big.faces) and abs(h.diameter - 4.0) <= tol
    for shape in (parts.cylinder(), parts.flange(), parts.box_with_holes()):
        assert _found(shape)[0].bosses == []


def test_a_pocket_is_found_with_its_depth_extents_and_corner_radius():
    for corner in (2.0, 0.0):
        found, tol = _found(parts.pocketed_plate(corner))
        (p,) = found.pockets
        assert max(abs(p.depth - 4.0), abs(p.length - 30.0), abs(p.width - 20.0), abs(p.corner_radius - corner)) <= tol
        assert np.abs(p.position - (30.0, 20.0, 6.0)).max() <= tol and np.abs(p.axis - (0, 0, -1)).max() <= 1e-12
        assert 1 - abs(p.direction[0]) <= 1e-12 and len(p.faces) == 1 + 4 + (4 if corner else 0)
    # a step or a slot through the side is open to a side: no pocket
    for shape in (parts.slotted_block(), parts.inner_fillet_block(), parts.box_with_holes()):
        assert _found(shape)[0].pockets == []


def test_fillet_chains_are_found_with_kind_radius_length_and_supports():
    found, tol = _found(_rounded_box(top_only=True))
    (chain,) = found.fillets
    # four rounds meeting at mitred corners: one chain, the whole loop of top edges long
    assert chain.kind == "round" and abs(chain.radius - 3.0) <= tol and len(chain.faces) == 4
    assert abs(chain.length - 140.0) <= tol and len(chain.supports) == 5  # the top and four sides
    (chain,) = _found(_rounded_box(top_only=False))[0].fillets
    assert len(chain.faces) == 20 and abs(chain.length - (4 * 34 + 4 * 24 + 4 * 14)) <= tol  # 12 rounds, 8 corners
    (chain,) = _found(parts.inner_fillet_block())[0].fillets
    assert chain.kind == "fillet" and abs(chain.radius - 3.0) <= tol and abs(chain.length - 30.0) <= tol
    # a shaft or a bore rests on nothing
    assert _found(parts.cylinder())[0].fillets == [] and _found(parts.box_with_holes())[0].fillets == []


def test_patterns_of_slots_and_bosses():
    s = parts.box(90.0, 40.0, 6.0)
    for k in range(3):
        s = parts.stadium_slot(s, 10.0 + 25.0 * k, 20.0 + 25.0 * k, 12.0, 3.0)
    s = parts.fuse_bosses(s, [(15.0 + 30.0 * k, 30.0) for k in range(3)], r=3.0, h=5.0, z=6.0)
    found, tol = _found(s)
    kinds = {p.of: p for p in found.patterns}
    assert set(kinds) == {"slots", "bosses"}
    for p, pitch in ((kinds["slots"], 25.0), (kinds["bosses"], 30.0)):
        assert p.kind == "linear" and p.counts == (3,) and abs(p.pitches[0] - pitch) <= tol
    faces, _, _ = kinds["slots"].entities(found.slots)
    assert set(faces) == {f for x in found.slots for f in x.faces}


def _everything():
    """One part holding a hole pattern, a slot, a boss, a pocket and a fillet."""
    s = parts.pocketed_plate(2.0)
    for x, y in ((5.0, 5.0), (55.0, 5.0), (5.0, 35.0), (55.0, 35.0)):
        s = parts.hole(s, x, y, 1.5)
    s = parts.stadium_slot(s, 20.0, 40.0, 4.0, 2.0)
    return parts.fuse_bosses(s, [(30.0, 36.0)], r=2.0, h=4.0, z=10.0)


@given(st.integers(0, 2**32 - 1))
@settings(max_examples=10, deadline=None)
def test_every_feature_is_found_again_on_the_part_turned(seed):
    shape = _everything()
    m = random_motion(np.random.default_rng(seed), 200.0)
    (a, tol), (b, _) = _found(shape), _found(moved(shape, m))
    r, t = m[:3, :3], m[:3, 3]
    assert [len(x) for x in a] == [len(x) for x in b] and [len(x) for x in a[:5]] == [4, 1, 1, 1, 4]
    for xs, ys in zip(a[:5], b[:5], strict=True):
        for x, y in zip(xs, ys, strict=True):
            assert (x.faces, x.edges, x.vertices) == (y.faces, y.edges, y.vertices)
            for key, v in x.describe().items():
                w = y.describe()[key]
                if key in ("axis", "direction"):
                    assert np.abs(r @ np.array(v) - w).max() <= 1e-9
                elif key == "position":
                    assert np.abs(r @ np.array(v) + t - w).max() <= 10 * tol
                elif isinstance(v, float):
                    assert abs(v - w) <= 10 * tol
                else:
                    assert v == w
    assert [(p.kind, p.of, p.members, p.counts) for p in a.patterns] == [
        (p.kind, p.of, p.members, p.counts) for p in b.patterns
    ]


def _valley_pocket(valley_x=25.0):
    """A 60 x 40 x 20 block with a pocket from x = 10 to 50, y = 10 to 30, whose floor is two
    planes sloping down to a valley along y at x = ``valley_x``, 8 below the top."""
    from OCP.BRepBuilderAPI import BRepBuilderAPI_MakeFace, BRepBuilderAPI_MakePolygon
    from OCP.BRepPrimAPI import BRepPrimAPI_MakePrism
    from OCP.gp import gp_Pnt, gp_Vec

    poly = BRepBuilderAPI_MakePolygon()
    for x, z in ((10.0, 21.0), (10.0, 15.0), (valley_x, 12.0), (50.0, 15.0), (50.0, 21.0)):
        poly.Add(gp_Pnt(x, 10.0, z))
    poly.Close()
    tool = BRepPrimAPI_MakePrism(BRepBuilderAPI_MakeFace(poly.Wire()).Face(), gp_Vec(0, 20.0, 0)).Shape()
    return BRepAlgoAPI_Cut(parts.box(60.0, 40.0, 20.0), tool).Shape()


def test_a_floor_in_two_planes_is_one_pocket_on_the_larger():
    part = from_shape(_valley_pocket())
    found = recognise(part.graph, part.features)
    (p,) = found.pockets
    area = part.features.face[:, layout.FACE["area"]][:, 0]
    floors = [
        f
        for f in p.faces
        if part.features.surfaces.code[f] == 0 and 0.05 < abs(part.features.face[f, layout.FACE["axis"]][2]) < 0.999
    ]
    assert len(p.faces) == 6 and len(floors) == 2 and p.floor == max(floors, key=lambda f: area[f])
    # the same pocket read on the mirror-image valley: the floor follows the larger plane
    q = from_shape(_valley_pocket(35.0))
    (r,) = recognise(q.graph, q.features).pockets
    assert abs(q.features.face[r.floor, layout.FACE["area"]][0] - area[p.floor]) <= 1e-6 * area[p.floor]
