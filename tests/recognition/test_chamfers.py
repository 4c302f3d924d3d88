"""Chamfer chains: bevels found with their distances, length and supports, one chain round a
mitred loop, none on a prism's sides, the same on the part turned; a chamfer made larger reads
as an adapted chain."""

from __future__ import annotations

import numpy as np
import parts
from hypothesis import given, settings
from hypothesis import strategies as st
from OCP.BRepAdaptor import BRepAdaptor_Curve
from OCP.BRepBuilderAPI import BRepBuilderAPI_MakeFace, BRepBuilderAPI_MakePolygon
from OCP.BRepFilletAPI import BRepFilletAPI_MakeChamfer
from OCP.BRepPrimAPI import BRepPrimAPI_MakePrism
from OCP.gp import gp_Pnt, gp_Vec

from brepmatch.kernel.placement import moved
from brepmatch.loading.part import from_shape
from brepmatch.matching.alignment import random_motion
from brepmatch.matching.feature_changes import feature_changes
from brepmatch.methods import match
from brepmatch.recognition import recognise


def _top_chamfered(d=1.5):
    """A 30 x 20 x 10 box with its four top edges chamfered ``d``."""
    s = parts.box()
    mk = BRepFilletAPI_MakeChamfer(s)
    for e in parts.edges_of(s):
        c = BRepAdaptor_Curve(e)
        if abs(c.Value((c.FirstParameter() + c.LastParameter()) / 2).Z() - 10.0) < 1e-9:
            mk.Add(d, e)
    return mk.Shape()


def _found(shape):
    part = from_shape(shape)
    box = part.features.bbox()
    return part, recognise(part.graph, part.features), 1e-6 * float(np.linalg.norm(box[3:] - box[:3]))


def test_a_loop_of_chamfers_is_one_chain_with_its_distances_length_and_supports():
    _, found, tol = _found(_top_chamfered())
    (chain,) = found.chamfers
    assert len(chain.faces) == 4 and np.abs(np.subtract(chain.distances, 1.5)).max() <= tol
    assert abs(chain.length - 100.0) <= tol and len(chain.supports) == 5  # the top and four sides
    assert found.fillets == [] and found.holes == []


def test_an_uneven_chamfer_says_both_distances():
    s = parts.box()
    edge = parts.edge_at(s, 15.0, 0.0, 10.0)
    mk = BRepFilletAPI_MakeChamfer(s)
    top = next(f for f in parts.faces_of(s) if _is_top(f))
    mk.Add(1.0, 2.5, edge, top)
    _, found, tol = _found(mk.Shape())
    (chain,) = found.chamfers
    assert np.abs(np.subtract(chain.distances, (1.0, 2.5))).max() <= tol and abs(chain.length - 30.0) <= tol


def _is_top(face):
    from OCP.BRepGProp import BRepGProp
    from OCP.GProp import GProp_GProps

    props = GProp_GProps()
    BRepGProp.SurfaceProperties_s(face, props)
    return abs(props.CentreOfMass().Z() - 10.0) < 1e-9


def test_the_sides_of_a_prism_and_a_chamfered_blocks_fillet_are_no_chamfers_of_each_other():
    poly = BRepBuilderAPI_MakePolygon()
    for k in range(8):
        poly.Add(gp_Pnt(10 * np.cos(k * np.pi / 4), 10 * np.sin(k * np.pi / 4), 0))
    poly.Close()
    prism = BRepPrimAPI_MakePrism(BRepBuilderAPI_MakeFace(poly.Wire()).Face(), gp_Vec(0, 0, 5)).Shape()
    assert _found(prism)[1].chamfers == []
    _, found, tol = _found(parts.filleted_chamfered_block())
    (chain,) = found.chamfers
    (fillet,) = found.fillets
    assert abs(chain.length - 10.0) <= tol and not set(chain.faces) & set(fillet.faces)


@given(st.integers(0, 2**32 - 1))
@settings(max_examples=10, deadline=None)
def test_chamfers_are_found_again_on_the_part_turned(seed):
    shape = _top_chamfered()
    (_, a, tol), (_, b, _) = _found(shape), _found(moved(shape, random_motion(np.random.default_rng(seed), 200.0)))
    assert [c.describe() for c in a.chamfers] == [c.describe() for c in b.chamfers] or all(
        (x.faces, x.supports) == (y.faces, y.supports)
        and np.abs(np.subtract(x.distances, y.distances)).max() <= 10 * tol
        and abs(x.length - y.length) <= 10 * tol
        for x, y in zip(a.chamfers, b.chamfers, strict=True)
    )
    assert len(b.chamfers) == 1


def test_a_larger_chamfer_is_the_chain_adapted():
    a, b = from_shape(_top_chamfered(1.5)), from_shape(_top_chamfered(2.0))
    rows = [r.to_json() for r in feature_changes(a, b, match(a, b))]
    (row,) = [r for r in rows if r["kind"] == "chamfer"]
    assert row["change"] == "adapted" and row["changed"]["distances"] == [[1.5, 1.5], [2.0, 2.0]]
