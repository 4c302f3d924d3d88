"""The bodies of a file: for STEP through XDE's product tree (assembly → instance → part, each
instance's placement), else one body per solid. Plain data out: one :class:`BodyRecord` per
solid of the shape, in the shape's solid order (``TopExp::MapShapes``, as its entities).
"""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any, NamedTuple

import numpy as np
from OCP.collections import Sequence_TDF_Label
from OCP.TDataStd import TDataStd_Name
from OCP.TDF import TDF_Label
from OCP.TopAbs import TopAbs_SOLID
from OCP.TopLoc import TopLoc_Location
from OCP.TopoDS import TopoDS_Shape
from OCP.XCAFDoc import XCAFDoc_DocumentTool, XCAFDoc_ShapeTool

from brepmatch.kernel.topology import _map


class BodyRecord(NamedTuple):
    """One solid as the file places it: the part's ``name`` (the product's, where the file has
    one), the ``instance`` path of instance names from the top of the product tree (empty
    without one), the ``placement`` that puts the part where the file has it (4×4 row-major,
    mm; the identity without a product tree), and ``solid``, its index in the shape's solids."""

    name: str
    instance: tuple[str, ...]
    placement: np.ndarray
    solid: int


def solids_of(shape: TopoDS_Shape) -> list[TopoDS_Shape]:
    """The solids of ``shape`` in index order."""
    m = _map(shape, TopAbs_SOLID)
    return [m.FindKey(i) for i in range(1, m.Extent() + 1)]


def matrix_of(location: TopLoc_Location) -> np.ndarray:
    """A kernel location as a 4×4 row-major matrix (mm)."""
    t = location.Transformation()
    m = np.eye(4)
    for i in range(3):
        for j in range(4):
            m[i, j] = t.Value(i + 1, j + 1)
    return m


def _name(label: TDF_Label) -> str:
    name = TDataStd_Name()
    if label.IsAttribute(TDataStd_Name.GetID_s()) and label.FindAttribute(TDataStd_Name.GetID_s(), name):
        text = name.Get().ToExtString().strip()
        return "" if text == "$" else text
    return ""


def _find(solids: list[TopoDS_Shape], placed: TopoDS_Shape, taken: set[int]) -> int:
    """Index of ``placed`` among ``solids``: the same sub-shape, else the same solid under the same
    placement (a location composed another way); -1 if none."""
    for i, s in enumerate(solids):
        if i not in taken and s.IsSame(placed):
            return i
    want = matrix_of(placed.Location())
    for i, s in enumerate(solids):
        if i not in taken and s.IsPartner(placed) and np.allclose(matrix_of(s.Location()), want, atol=1e-9):
            return i
    return -1


class Leaf(NamedTuple):
    """A part label of an XDE document where the product tree places it: the label, its
    composed ``location``, the instance names from the top, and the product's name."""

    label: TDF_Label
    location: TopLoc_Location
    path: tuple[str, ...]
    product: str


def leaves(doc: Any) -> Iterator[Leaf]:
    """Every placed part of an XDE document, depth first in the file's order (free shapes, then
    each assembly's components). A leaf's label lives only until the next one is asked for."""

    def walk(label: TDF_Label, location: TopLoc_Location, path: tuple[str, ...]) -> Iterator[Leaf]:
        if not XCAFDoc_ShapeTool.IsAssembly_s(label):
            yield Leaf(label, location, path, _name(label))
            return
        components = Sequence_TDF_Label()  # its labels live as long as this sequence
        XCAFDoc_ShapeTool.GetComponents_s(label, components, False)
        seen: dict[str, int] = {}
        for i in range(1, components.Length() + 1):
            component = components.Value(i)
            referred = TDF_Label()
            if not XCAFDoc_ShapeTool.GetReferredShape_s(component, referred):
                continue
            product = _name(referred) or f"part {i}"
            name = _name(component)
            if not name:  # no instance name: the product's, numbered among its siblings
                seen[product] = seen.get(product, 0) + 1
                name = f"{product}:{seen[product]}"
            yield from walk(referred, location * XCAFDoc_ShapeTool.GetLocation_s(component), (*path, name))

    free = Sequence_TDF_Label()
    XCAFDoc_DocumentTool.ShapeTool_s(doc.Main()).GetFreeShapes(free)
    for i in range(1, free.Length() + 1):
        top = free.Value(i)
        path = (_name(top) or f"shape {i}",) if XCAFDoc_ShapeTool.IsAssembly_s(top) else ()
        yield from walk(top, TopLoc_Location(), path)


def product_tree(doc: Any, shape: TopoDS_Shape) -> list[BodyRecord]:
    """The bodies of an XDE document whose free shapes make ``shape``: one record per solid of
    ``shape``, in its solid order; solids the tree does not reach are named ``solid N``."""
    solids = solids_of(shape)
    records: dict[int, BodyRecord] = {}
    for leaf in leaves(doc):
        part = XCAFDoc_ShapeTool.GetShape_s(leaf.label)
        if part.IsNull():
            continue
        inner = solids_of(part.Moved(leaf.location))
        for k, placed in enumerate(inner):
            at = _find(solids, placed, set(records))
            if at < 0:
                continue
            name = leaf.product or f"solid {at + 1}"
            where = (*leaf.path, f"solid {k + 1}") if len(inner) > 1 and leaf.path else leaf.path
            records[at] = BodyRecord(name, where, matrix_of(leaf.location), at)
    return [records.get(i) or BodyRecord(f"solid {i + 1}", (), np.eye(4), i) for i in range(len(solids))]


def plain_bodies(shape: TopoDS_Shape, placements: list[np.ndarray] | None = None) -> list[BodyRecord]:
    """One record per solid of ``shape``, named ``solid N`` (``placements``: each solid's, where
    the reader knows them; else the identity)."""
    n = len(solids_of(shape))
    return [BodyRecord(f"solid {i + 1}", (), placements[i] if placements else np.eye(4), i) for i in range(n)]
