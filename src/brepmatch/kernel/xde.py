"""Names, colours and layers on a shape and its faces, edges and vertices, through OpenCASCADE's
XDE (the STEP reader and writer that keep them).

Attributes are plain data: per entity type (``faces``, ``edges``, ``vertices``, and ``solids``
for the solids), one dict per entity in index order (the order of
:func:`~brepmatch.kernel.topology.entity_lists`), empty where the file says nothing. Keys:

* ``name``: the entity's name (a STEP ``name`` on its item, written by XDE's sub-shape names);
* ``colour``: ``[r, g, b]``, the three numbers of the file's ``COLOUR_RGB`` (0–1);
* ``layers``: the names of the layers (STEP presentation layers) that hold the entity.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import numpy as np
from OCP.collections import IndexedMap_TopoDS_Shape_TopTools_ShapeMapHasher as ShapeMap
from OCP.collections import Sequence_TDF_Label
from OCP.IFSelect import IFSelect_ReturnStatus
from OCP.Interface import Interface_Static
from OCP.Quantity import Quantity_Color, Quantity_TypeOfColor
from OCP.STEPCAFControl import STEPCAFControl_Controller, STEPCAFControl_Reader, STEPCAFControl_Writer
from OCP.STEPControl import STEPControl_AsIs
from OCP.TCollection import TCollection_ExtendedString
from OCP.TDataStd import TDataStd_Name
from OCP.TDF import TDF_Label
from OCP.TDocStd import TDocStd_Document
from OCP.TopAbs import TopAbs_EDGE, TopAbs_FACE, TopAbs_SOLID, TopAbs_VERTEX
from OCP.TopLoc import TopLoc_Location
from OCP.TopoDS import TopoDS_Shape
from OCP.XCAFDoc import XCAFDoc_ColorTool, XCAFDoc_ColorType, XCAFDoc_DocumentTool, XCAFDoc_ShapeTool

from brepmatch.kernel.assembly import BodyRecord, leaves, product_tree, solids_of
from brepmatch.kernel.io import (
    KernelReadError,
    check_step_complete,
    check_step_read,
    quiet_kernel,
    read_fails,
    step_loss_notes,
    step_number_notes,
)
from brepmatch.kernel.ops import compound
from brepmatch.kernel.placement import rigid_trsf
from brepmatch.kernel.topology import _map, entity_lists

Attributes = dict[str, list[dict[Any, Any]]]
ATTRIBUTE_KINDS = ("solids", "faces", "edges", "vertices")
_RGB = Quantity_TypeOfColor.Quantity_TOC_RGB
_KIND_OF = {TopAbs_SOLID: "solids", TopAbs_FACE: "faces", TopAbs_EDGE: "edges", TopAbs_VERTEX: "vertices"}
#: the colour types XDE keeps per entity type, most specific first
_COLOUR_TYPES = {
    "solids": (XCAFDoc_ColorType.XCAFDoc_ColorGen, XCAFDoc_ColorType.XCAFDoc_ColorSurf),
    "faces": (XCAFDoc_ColorType.XCAFDoc_ColorSurf, XCAFDoc_ColorType.XCAFDoc_ColorGen),
    "edges": (XCAFDoc_ColorType.XCAFDoc_ColorCurv, XCAFDoc_ColorType.XCAFDoc_ColorGen),
    "vertices": (XCAFDoc_ColorType.XCAFDoc_ColorGen,),
}


def _init() -> None:
    """XDE's switches exist only after its controller is initialised; names on sub-shapes are
    off by default in both directions."""
    STEPCAFControl_Controller.Init_s()
    Interface_Static.SetIVal_s("read.stepcaf.subshapes.name", 1)
    Interface_Static.SetIVal_s("write.stepcaf.subshapes.name", 1)


def _document() -> TDocStd_Document:
    return TDocStd_Document(TCollection_ExtendedString("BinXCAF"))


def _entities(shape: TopoDS_Shape) -> dict[str, list[Any]]:
    faces, edges, vertices = entity_lists(shape)
    return {"solids": solids_of(shape), "faces": faces, "edges": edges, "vertices": vertices}


def _label_attributes(doc: Any, label: TDF_Label, kind: str) -> dict[Any, Any]:
    """The name, colour and layers XDE holds on one label."""
    out: dict[Any, Any] = {}
    name = TDataStd_Name()
    if label.IsAttribute(TDataStd_Name.GetID_s()) and label.FindAttribute(TDataStd_Name.GetID_s(), name):
        text = name.Get().ToExtString()
        if text:
            out["name"] = text
    colour = Quantity_Color()
    for ctype in _COLOUR_TYPES[kind]:
        if XCAFDoc_ColorTool.GetColor_s(label, ctype, colour):
            out["colour"] = [round(colour.Red(), 6), round(colour.Green(), 6), round(colour.Blue(), 6)]
            break
    layers = XCAFDoc_DocumentTool.LayerTool_s(doc.Main()).GetLayers(label)
    if layers is not None and layers.Length():
        out["layers"] = [layers.Value(i).ToExtString() for i in range(1, layers.Length() + 1)]
    return out


def read_step_with_attributes(path: str | os.PathLike[str]) -> tuple[TopoDS_Shape, list[str], Attributes]:
    """Read a STEP file through XDE: (the shape, exactly as :func:`~brepmatch.kernel.io.read_shape`
    gives it, what the reader lost as in :func:`~brepmatch.kernel.io.read_shape_noting`, the
    attributes). Raises :class:`~brepmatch.kernel.io.KernelReadError` when it cannot be read."""
    return read_step_assembly(path)[:3]


def read_step_assembly(
    path: str | os.PathLike[str], number_notes: bool = True
) -> tuple[TopoDS_Shape, list[str], Attributes, list[BodyRecord]]:
    """:func:`read_step_with_attributes` and the file's bodies, one per solid, from its product
    tree (:func:`~brepmatch.kernel.assembly.product_tree`). ``number_notes`` False leaves out
    :func:`~brepmatch.kernel.io.step_number_notes` (for a caller that scans the text itself)."""
    check_step_complete(Path(path))
    _init()
    doc = _document()
    reader = STEPCAFControl_Reader()
    for mode in (reader.SetNameMode, reader.SetColorMode, reader.SetLayerMode):
        mode(True)
    plain = reader.Reader()
    check_step_read(reader.ReadFile(str(path)), plain)
    parsed = read_fails(plain.WS().ModelCheckList(True), plain.WS().Model())
    if not reader.Transfer(doc):
        raise KernelReadError("the STEP file's shapes could not be transferred")
    shape = _free_shape(doc)
    notes = step_loss_notes(plain, parsed) + (step_number_notes(path) if number_notes else [])
    return shape, notes, _attributes_of(doc, shape), product_tree(doc, shape)


def _free_shape(doc: Any) -> TopoDS_Shape:
    """The document's top-level shape; several are put in one compound, in the file's order
    (as the plain reader's ``OneShape`` does)."""
    labels = Sequence_TDF_Label()
    XCAFDoc_DocumentTool.ShapeTool_s(doc.Main()).GetFreeShapes(labels)
    shapes = [XCAFDoc_ShapeTool.GetShape_s(labels.Value(i)) for i in range(1, labels.Length() + 1)]
    shapes = [s for s in shapes if not s.IsNull()]
    if not shapes:
        raise KernelReadError("the file holds no geometry")
    return shapes[0] if len(shapes) == 1 else compound(*shapes)


def _labels(doc: Any) -> list[TDF_Label]:
    """Every shape label of the document: top-level shapes, assembly components' prototypes,
    and the sub-shape labels (faces, edges, ...) XDE made for names, colours and layers."""
    shapes = XCAFDoc_DocumentTool.ShapeTool_s(doc.Main())
    top = Sequence_TDF_Label()
    shapes.GetShapes(top)
    out = []
    for i in range(1, top.Length() + 1):
        label = top.Value(i)
        out.append(label)
        subs = Sequence_TDF_Label()
        if XCAFDoc_ShapeTool.GetSubShapes_s(label, subs):
            out += [subs.Value(j) for j in range(1, subs.Length() + 1)]
    return out


def _attributes_of(doc: Any, shape: TopoDS_Shape) -> Attributes:
    """The attributes XDE holds for ``shape`` and each of its entities: each labelled shape is
    found among the entities by identity, so the cost follows the labels, not the entities."""
    entities = _entities(shape)
    attrs: Attributes = {kind: [{} for _ in items] for kind, items in entities.items()}
    maps = {kind: ShapeMap() for kind in entities}
    for of, items in entities.items():
        for item in items:
            maps[of].Add(item)
    for label in _labels(doc):
        labelled = XCAFDoc_ShapeTool.GetShape_s(label)
        if labelled.IsNull():
            continue
        kind = _KIND_OF.get(labelled.ShapeType())
        if kind is None and len(inner := solids_of(labelled)) == 1:
            kind, labelled = "solids", inner[0]  # a compound holding one solid names that solid
            at = maps[kind].FindIndex(labelled)
            if at > 0:  # the solid's own label, if any, wins
                attrs[kind][at - 1] = {**_label_attributes(doc, label, kind), **attrs[kind][at - 1]}
            continue
        at = maps[kind].FindIndex(labelled) if kind else 0
        if kind and at > 0:
            attrs[kind][at - 1] = {**attrs[kind][at - 1], **_label_attributes(doc, label, kind)}
    for leaf in leaves(doc):  # a part placed by an assembly: its sub-shapes' labels, placed
        if leaf.location.IsIdentity():
            continue  # found by identity above
        subs = Sequence_TDF_Label()  # its labels live as long as this sequence
        if not XCAFDoc_ShapeTool.GetSubShapes_s(leaf.label, subs):
            continue
        for j in range(1, subs.Length() + 1):
            label = subs.Value(j)
            labelled = XCAFDoc_ShapeTool.GetShape_s(label)
            kind = _KIND_OF.get(labelled.ShapeType()) if not labelled.IsNull() else None
            at = maps[kind].FindIndex(labelled.Moved(leaf.location)) if kind else 0
            if kind and at > 0:
                attrs[kind][at - 1] = {**attrs[kind][at - 1], **_label_attributes(doc, label, kind)}
    return attrs


def _set(doc: Any, label: TDF_Label, attrs: dict[Any, Any], kind: str) -> None:
    if "name" in attrs:
        TDataStd_Name.Set_s(label, TCollection_ExtendedString(str(attrs["name"])))
    if "colour" in attrs:
        r, g, b = (float(x) for x in attrs["colour"])
        colour = Quantity_Color(r, g, b, _RGB)
        XCAFDoc_DocumentTool.ColorTool_s(doc.Main()).SetColor(label, colour, _COLOUR_TYPES[kind][0])
    for layer in attrs.get("layers", ()):
        XCAFDoc_DocumentTool.LayerTool_s(doc.Main()).SetLayer(label, TCollection_ExtendedString(str(layer)))


def _write_doc(doc: Any, path: str | os.PathLike[str], what: str) -> None:
    """Write an XDE document as AP214 STEP (mm) with names, colours and layers; OSError on failure."""
    Interface_Static.SetCVal_s("write.step.schema", "AP214IS")
    Interface_Static.SetCVal_s("write.step.unit", "MM")
    writer = STEPCAFControl_Writer()
    for mode in (writer.SetNameMode, writer.SetColorMode, writer.SetLayerMode):
        mode(True)
    if not writer.Transfer(doc, STEPControl_AsIs):
        raise OSError(f"could not translate {what} for {path}")
    if writer.Write(str(Path(path))) != IFSelect_ReturnStatus.IFSelect_RetDone:
        raise OSError(f"could not write STEP file {path}")


def write_step_with_attributes(shape: TopoDS_Shape, attrs: Attributes, path: str | os.PathLike[str]) -> None:
    """Write ``shape`` as AP214 STEP (mm) with ``attrs`` on its solids, faces, edges and
    vertices (indexed as :data:`Attributes`). Raises OSError on failure."""
    _init()
    quiet_kernel()
    doc = _document()
    shapes = XCAFDoc_DocumentTool.ShapeTool_s(doc.Main())
    entities = _entities(shape)  # the indices ``attrs`` refers to
    solids = entities["solids"]
    if len(solids) == 1 and _map(solids[0], TopAbs_FACE).Extent() == _map(shape, TopAbs_FACE).Extent():
        shape = solids[0]  # one solid in a compound: the solid is the product (and keeps its name)
    top = shapes.AddShape(shape, False)
    for kind in ATTRIBUTE_KINDS:
        for item, a in zip(entities[kind], attrs.get(kind, ())):
            if not a:
                continue
            same = kind == "solids" and item.IsSame(shape)
            label = top if same else shapes.AddSubShape(top, item)
            if label.IsNull():
                raise OSError(f"could not label a sub-shape of {kind} for {path}")
            _set(doc, label, a, kind)
    _write_doc(doc, path, "the shape")


def write_step_keeping_tree(source: str | os.PathLike[str], attrs: Attributes, path: str | os.PathLike[str]) -> None:
    """Write the STEP file ``source`` again to ``path`` (AP214, mm) with its product tree,
    product and instance names and its own colours kept, and ``attrs`` (indexed as the shape
    :func:`read_step_assembly` gives for ``source``) put on its parts' faces, edges and vertices.
    A part placed by several instances holds one set of names: the first instance's. Raises
    :class:`~brepmatch.kernel.io.KernelReadError` when ``source`` cannot be read, OSError when
    the file cannot be written."""
    _init()
    doc = _document()
    reader = STEPCAFControl_Reader()
    for mode in (reader.SetNameMode, reader.SetColorMode, reader.SetLayerMode):
        mode(True)
    check_step_read(reader.ReadFile(str(source)), reader.Reader())
    if not reader.Transfer(doc):
        raise KernelReadError("the STEP file's shapes could not be transferred")
    shape = _free_shape(doc)
    whole = _entities(shape)
    maps = {kind: ShapeMap() for kind in ("faces", "edges", "vertices")}
    for kind, m in maps.items():
        for item in whole[kind]:
            m.Add(item)
    shapes = XCAFDoc_DocumentTool.ShapeTool_s(doc.Main())
    done: set[tuple[str, int]] = set()

    for leaf in leaves(doc):
        part = XCAFDoc_ShapeTool.GetShape_s(leaf.label)
        if part.IsNull():
            continue
        mine, placed = _entities(part), _entities(part.Moved(leaf.location))
        for kind in ("faces", "edges", "vertices"):
            for sub, there in zip(mine[kind], placed[kind]):
                at = maps[kind].FindIndex(there) - 1
                if at < 0 or (kind, at) in done or not attrs.get(kind) or not attrs[kind][at]:
                    continue
                done.add((kind, at))
                sub_label = shapes.AddSubShape(leaf.label, sub)
                if sub_label.IsNull():
                    raise OSError(f"could not label a sub-shape of {kind} for {path}")
                _set(doc, sub_label, attrs[kind][at], kind)
    _write_doc(doc, path, "the assembly")


def write_step_assembly(
    name: str,
    parts: list[tuple[str, TopoDS_Shape]],
    instances: list[tuple[int, str, np.ndarray]],
    path: str | os.PathLike[str],
) -> None:
    """Write an AP214 STEP assembly (mm) named ``name``: each part ``(product name, shape)``
    once, and each instance ``(part index, instance name, placement)`` as a component placed by
    its 4×4 rigid motion (row-major, mm). Raises OSError on failure."""
    _init()
    quiet_kernel()
    doc = _document()
    shapes = XCAFDoc_DocumentTool.ShapeTool_s(doc.Main())
    root = shapes.NewShape()
    TDataStd_Name.Set_s(root, TCollection_ExtendedString(name))
    labels = []
    for product, shape in parts:
        label = shapes.AddShape(shape, False)
        TDataStd_Name.Set_s(label, TCollection_ExtendedString(product))
        labels.append(label)
    for k, instance, matrix in instances:
        component = shapes.AddComponent(root, labels[k], TopLoc_Location(rigid_trsf(matrix)))
        if component.IsNull():
            raise OSError(f"could not add instance {instance!r} for {path}")
        TDataStd_Name.Set_s(component, TCollection_ExtendedString(instance))
    shapes.UpdateAssemblies()
    _write_doc(doc, path, "the assembly")


__all__ = [
    "ATTRIBUTE_KINDS",
    "Attributes",
    "read_step_assembly",
    "read_step_with_attributes",
    "write_step_assembly",
    "write_step_keeping_tree",
    "write_step_with_attributes",
]
