"""Degenerate geometry: every feature matrix is finite, or the part is refused in one line."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from brepmatch.errors import BadInputError
from brepmatch.loading.part import from_shape

sizes = st.floats(-9, 8).map(lambda e: 10.0**e)  # 1e-9 mm to 1e8 mm
# mostly near the origin (the cases that load), sometimes far beyond the 1 km limit
offsets = st.one_of(st.just(0.0), st.floats(-1e3, 1e3), st.floats(-1e9, 1e9))


def _shape(kind: str, a: float, b: float, c: float, at: tuple[float, float, float]):
    from OCP.BRepBuilderAPI import BRepBuilderAPI_MakeEdge, BRepBuilderAPI_MakeFace, BRepBuilderAPI_MakeWire
    from OCP.BRepPrimAPI import BRepPrimAPI_MakeBox, BRepPrimAPI_MakeCylinder
    from OCP.gp import gp_Ax2, gp_Dir, gp_Pnt

    p = gp_Pnt(*at)
    if kind == "box":
        return BRepPrimAPI_MakeBox(p, a, b, c).Shape()
    if kind == "cylinder":
        return BRepPrimAPI_MakeCylinder(gp_Ax2(p, gp_Dir(0, 0, 1)), a, b).Shape()
    # a sheet: one planar face a by b, or a sliver with a 1e-9 mm side
    q = [p, gp_Pnt(at[0] + a, at[1], at[2]), gp_Pnt(at[0] + a, at[1] + b, at[2]), gp_Pnt(at[0], at[1] + b, at[2])]
    wire = BRepBuilderAPI_MakeWire()
    for u, v in zip(q, q[1:] + q[:1]):
        wire.Add(BRepBuilderAPI_MakeEdge(u, v).Edge())
    return BRepBuilderAPI_MakeFace(wire.Wire(), True).Face()


def _all_finite(part) -> bool:
    f = part.features
    mats = [f.face, f.edge, f.vertex, f.loop, f.face_grid, f.edge_samples]
    return all(np.isfinite(np.asarray(m, dtype=float)).all() for m in mats)


@settings(max_examples=120, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.sampled_from(["box", "cylinder", "sheet"]), sizes, sizes, sizes, st.tuples(offsets, offsets, offsets))
def test_degenerate_shapes_are_finite_or_refused(kind, a, b, c, at):
    try:
        shape = _shape(kind, a, b, c, at)
    except Exception:  # noqa: BLE001 - the kernel would not build it: nothing to load
        return
    try:
        part = from_shape(shape)
    except BadInputError as exc:
        assert "\n" not in str(exc)
        return
    assert _all_finite(part), (kind, a, b, c, at)


@pytest.mark.parametrize("size", [1e-6, 1e-3, 1e7])
def test_tiny_and_huge_boxes(size):
    """A box of 1e-6 mm (the smallest the kernel builds) is a part with finite features or
    refused; a 1e7 mm one is refused (beyond the 1 km limit)."""
    try:
        part = from_shape(_shape("box", size, size, size, (0.0, 0.0, 0.0)))
    except BadInputError as exc:
        assert size > 1e6 and "1e+06 mm" in str(exc), str(exc)
        return
    assert size <= 1e6 and _all_finite(part)
