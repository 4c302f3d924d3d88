"""Placing and re-encoding shapes: rigid motions, B-spline conversion, IGES round trips.

Rigid motions are applied as a location on the same topology (``TopoDS_Shape.Moved``), so a
moved shape lists its faces, edges and vertices in exactly the original order. The re-encodings
(:func:`nurbs_converted`, :func:`iges_round_trip`) are what another system's exporter does to a
part; they are used to test and measure that matching does not depend on the encoding.
"""

from __future__ import annotations

import os
import tempfile
from typing import TYPE_CHECKING, Any

import numpy as np
from OCP.BRepBuilderAPI import BRepBuilderAPI_NurbsConvert
from OCP.gp import gp_Trsf
from OCP.IGESControl import IGESControl_Controller, IGESControl_Writer
from OCP.ShapeUpgrade import ShapeUpgrade_ShapeDivideClosed
from OCP.TopLoc import TopLoc_Location
from OCP.TopoDS import TopoDS

from brepmatch.kernel.io import quiet_kernel, read_shape
from brepmatch.kernel.topology import ShapeIndex

if TYPE_CHECKING:
    from OCP.TopoDS import TopoDS_Shape


def rigid_trsf(matrix: np.ndarray) -> gp_Trsf:
    """The kernel transformation of a 4×4 rigid motion (row-major, mm): x' = R x + t.

    Raises ValueError when the 3×3 block is not a rotation (orthonormal, determinant +1)."""
    m = np.asarray(matrix, dtype=float)
    if m.shape != (4, 4) or not np.isfinite(m).all():
        raise ValueError("a transform must be a finite 4x4 matrix")
    r = m[:3, :3]
    if np.abs(r @ r.T - np.eye(3)).max() > 1e-6 or np.linalg.det(r) < 0:
        raise ValueError("the transform's 3x3 block is not a rotation")
    if np.abs(m[3] - (0, 0, 0, 1)).max() > 1e-12:
        raise ValueError("the transform's last row must be 0 0 0 1")
    t = gp_Trsf()
    t.SetValues(*m[0], *m[1], *m[2])
    return t


def moved(shape: TopoDS_Shape, matrix: np.ndarray) -> TopoDS_Shape:
    """``shape`` moved rigidly by ``matrix`` (4×4, mm); same sub-shapes in the same order."""
    return shape.Moved(TopLoc_Location(rigid_trsf(matrix)))


def moved_index(index: ShapeIndex, matrix: np.ndarray) -> ShapeIndex:
    """The index of ``moved(index.shape, matrix)`` without walking the topology again: every
    handle moved by the same location, which is what exploring the moved shape hands back (the
    location composes from the root down). Same entities, same order."""
    loc = TopLoc_Location(rigid_trsf(matrix))

    def each(handles: list[Any], cast: Any) -> list[Any]:
        return [cast(h.Moved(loc)) for h in handles]

    return ShapeIndex(
        shape=index.shape.Moved(loc),
        faces=each(index.faces, TopoDS.Face),
        edges=each(index.edges, TopoDS.Edge),
        vertices=each(index.vertices, TopoDS.Vertex),
        loops=each(index.loops, lambda s: s),
        coedges=each(index.coedges, TopoDS.Edge),
        solids=index.solids,
        shells=index.shells,
    )


def nurbs_converted(shape: TopoDS_Shape) -> Any:
    """``shape`` with every curve and surface rewritten as a B-spline (``BRepBuilderAPI_NurbsConvert``),
    and a function mapping an original sub-shape to its converted image (or None)."""

    mk = BRepBuilderAPI_NurbsConvert(shape, True)

    def image(s: TopoDS_Shape) -> Any:
        got = mk.ModifiedShape(s)
        return None if got.IsNull() else got

    return mk.Shape(), image


def write_iges(shape: TopoDS_Shape, path: str) -> None:
    """Write ``shape`` to an IGES file (5.3, B-rep mode, mm); OSError when the writer fails."""
    quiet_kernel()
    IGESControl_Controller.Init_s()
    writer = IGESControl_Writer("MM", 1)
    writer.AddShape(shape)
    writer.ComputeModel()
    if not writer.Write(path):
        raise OSError("could not write the IGES file")


def iges_round_trip(shape: TopoDS_Shape) -> Any:
    """``shape`` written to IGES (5.3, B-rep mode) and read back in this process: what an IGES
    exchange returns. (OCCT's IGES reader has been seen to loop for ever on one such file in a
    long-lived process: read untrusted or many files with ``loading.part.load``, in a child.)"""
    fd, path = tempfile.mkstemp(suffix=".igs")
    os.close(fd)
    try:
        write_iges(shape, path)
        return read_shape(path, "iges")
    finally:
        os.unlink(path)


def closed_faces_split(shape: TopoDS_Shape, pieces: int = 2) -> Any:
    """``shape`` with every closed face (a full cylinder, a sphere) split into ``pieces`` faces
    along its closed direction, as some exporters write them (``ShapeUpgrade_ShapeDivideClosed``)."""

    op = ShapeUpgrade_ShapeDivideClosed(shape)
    op.SetNbSplitPoints(pieces - 1)
    op.Perform()
    return op.Result()
