"""brepmatch inside FreeCAD: export an imported part and the references to its sub-elements,
then put a new shape in its place and re-point every reference to the matched sub-elements.

Runs in FreeCAD's own Python (``freecadcmd`` or the GUI) and imports nothing of brepmatch:
FreeCAD and brepmatch each link their own OpenCASCADE, which must never share a process.
brepmatch does the matching in its own process (``brepmatch transfer OLD.brep NEW.step --refs
REFS.json --answers A.json -o NEW.brep``); this module only reads and writes plain JSON and
BREP files. Used by ``brepmatch freecad-update`` (through ``freecadcmd``, a job file named by
``BREPMATCH_FREECAD_JOB``) and by the macro ``BrepmatchUpdate.FCMacro``.

Sub-element names are FreeCAD's: ``Face{i+1}`` is brepmatch's face index ``i`` (both number
by OpenCASCADE's ``TopExp::MapShapes`` from 1). References re-pointed: every link-with-sub-
elements property of every object in the document that names the part (sketch ``Support`` and
``ExternalGeometry``, PartDesign dress-up ``Base``, FEM constraint ``References``, ...), and
``Part::Fillet`` / ``Part::Chamfer`` edge lists.
"""

from __future__ import annotations

import json
import os
import re
import sys
from collections.abc import Iterator
from typing import Any

import FreeCAD  # noqa: F401 - present inside FreeCAD only
import Part

#: FreeCAD property types that hold (object, [sub-element names]) links
LINK_SUB_TYPES = (
    "App::PropertyLinkSub",
    "App::PropertyLinkSubChild",
    "App::PropertyLinkSubGlobal",
    "App::PropertyLinkSubHidden",
    "App::PropertyLinkSubList",
    "App::PropertyLinkSubListChild",
    "App::PropertyLinkSubListGlobal",
    "App::PropertyLinkSubListHidden",
    "App::PropertyXLinkSub",
    "App::PropertyXLinkSubList",
)
#: properties that must name exactly one element (a split keeps only the main piece there)
SINGLE = ("Support", "AttachmentSupport")
_ELEMENT = re.compile(r"^(Face|Edge|Vertex)[1-9][0-9]*$")


def _links(value: Any) -> list[Any]:
    """A link property's value as a list of (object, [subs])."""
    if value is None:
        return []
    if isinstance(value, tuple) and len(value) == 2 and not isinstance(value[0], tuple):
        obj, subs = value
        return [(obj, [subs] if isinstance(subs, str) else list(subs or []))]
    return [(o, [s] if isinstance(s, str) else list(s or [])) for o, s in value]


def _properties(doc: Any, part: Any) -> Iterator[tuple[Any, str, str]]:
    """(object, property, "links" | "edges") for every property of another object that can
    name ``part``'s sub-elements: link-sub properties, and fillet/chamfer edge lists on it."""
    for obj in doc.Objects:
        if obj is part:
            continue
        for prop in obj.PropertiesList:
            kind = obj.getTypeIdOfProperty(prop)
            if kind in LINK_SUB_TYPES:
                yield obj, prop, "links"
            elif kind == "Part::PropertyFilletEdges" and getattr(obj, "Base", None) is part:
                yield obj, prop, "edges"


def references(doc: Any, part: Any) -> list[dict[Any, Any]]:
    """Every reference in ``doc`` to a sub-element of ``part``: object, property, element."""
    out = []
    for obj, prop, how in _properties(doc, part):
        if how == "edges":
            out += [_ref(obj, prop, f"Edge{row[0]}") for row in obj.getPropertyByName(prop)]
            continue
        for target, subs in _links(obj.getPropertyByName(prop)):
            out += [_ref(obj, prop, s) for s in subs if target is part and _ELEMENT.match(s or "")]
    return out


def _ref(obj: Any, prop: str, element: str) -> dict[Any, Any]:
    return {"object": obj.Name, "property": prop, "element": element}


def _global_shape(obj: Any) -> Any:
    """The object's shape where the document shows it: its own placement and its containers'."""
    shape = obj.Shape.copy()
    shape.Placement = obj.getGlobalPlacement()
    return shape


def imported_parts(doc: Any) -> list[Any]:
    """Every imported part of the document (plain ``Part::Feature`` objects with faces), in
    document order: what ``--all`` updates."""
    return [o for o in doc.Objects if o.TypeId == "Part::Feature" and o.Shape.Faces]


def export(doc_path: str, names: list[Any], brep_out: str) -> dict[Any, Any]:
    """Write the shapes of the named parts (every imported part for ``["*"]``), placed where the
    document shows them, as one BREP compound in that order, and return per part its name,
    label, entity counts and the references to its sub-elements."""
    doc = FreeCAD.openDocument(doc_path)
    try:
        objs = imported_parts(doc) if names == ["*"] else [_part(doc, n) for n in names]
        if not objs:
            raise LookupError(f"no imported part (Part::Feature) in {doc.FileName}")
        Part.makeCompound([_global_shape(o) for o in objs]).exportBrep(brep_out)
        rows = []
        for o in objs:
            counts = {"faces": len(o.Shape.Faces), "edges": len(o.Shape.Edges), "vertices": len(o.Shape.Vertexes)}
            rows.append({"name": o.Name, "label": o.Label, "counts": counts, "references": references(doc, o)})
        return {"objects": rows}
    finally:
        FreeCAD.closeDocument(doc.Name)


def _part(doc: Any, name: str) -> Any:
    obj = doc.getObject(name) or next(iter(doc.getObjectsByLabel(name)), None)
    if obj is None:
        raise LookupError(f"no object named {name!r} in {doc.FileName}")
    if not hasattr(obj, "Shape") or obj.TypeId != "Part::Feature":
        raise LookupError(f"{name!r} is a {obj.TypeId}, not an imported part (Part::Feature)")
    return obj


def mapping(answers: list[dict[Any, Any]]) -> dict[str, dict[Any, Any]]:
    """Old element name -> ``{"answer", "now": [new element names, main first]}`` from
    brepmatch's answers (``transfer --refs``)."""
    out = {}
    for a in answers:
        element = a["element"]
        if a["answer"] == "matched" or a["answer"] == "merged":
            now = [a["updated_element"]]
        elif a["answer"] == "split":
            now = list(a["piece_elements"])
        else:
            now = []
        out[element] = {"answer": a["answer"], "now": now}
    return out


def _renamed(subs: list[str], prop: str, moves: dict[Any, Any], report: list[Any], obj: Any) -> list[str]:
    new = []
    for s in subs:
        if not _ELEMENT.match(s or ""):
            new.append(s)
            continue
        m = moves.get(s, {"answer": "lost", "now": []})
        now = m["now"][:1] if prop in SINGLE else m["now"]
        report.append({"object": obj.Name, "property": prop, "element": s, "answer": m["answer"], "now": now})
        new += [x for x in now if x not in new]
    return new


def repoint(doc: Any, part: Any, moves: dict[Any, Any]) -> list[dict[Any, Any]]:
    """Re-point every reference to ``part``'s sub-elements by ``moves`` (see :func:`mapping`);
    a reference with no partner is dropped (never left naming another element). Returns one
    row per reference: object, property, element, answer, now."""
    report: list[dict[Any, Any]] = []
    for obj, prop, how in _properties(doc, part):
        if how == "links":
            _repoint_links(obj, prop, part, moves, report)
            continue
        new = []
        for row in obj.getPropertyByName(prop):
            new += [(int(e[4:]), *row[1:]) for e in _renamed([f"Edge{row[0]}"], prop, moves, report, obj)]
        setattr(obj, prop, new)
    return report


def _repoint_links(obj: Any, prop: str, part: Any, moves: dict[Any, Any], report: list[Any]) -> None:
    value = obj.getPropertyByName(prop)
    links = _links(value)
    if not any(target is part for target, _ in links):
        return
    new = [(t, _renamed(subs, prop, moves, report, obj) if t is part else subs) for t, subs in links]
    single = isinstance(value, tuple) and len(value) == 2 and not isinstance(value[0], tuple)
    if prop in SINGLE and any(t is part and not subs for t, subs in new):
        setattr(obj, prop, None)  # attached to a face that is gone: keep the last placement
        if hasattr(obj, "MapMode"):
            obj.MapMode = "Deactivated"
        return
    if single:
        setattr(obj, prop, (new[0][0], new[0][1]))
    else:
        setattr(obj, prop, [(t, subs) for t, subs in new if subs or t is not part])


def _put(obj: Any, brep: str) -> None:
    """Give ``obj`` the shape in ``brep`` (placed where the document is to show it)."""
    shape = Part.Shape()
    shape.importBrep(brep)
    inside = obj.getGlobalPlacement().multiply(obj.Placement.inverse())  # the containers' placement
    shape.Placement = inside.inverse().multiply(shape.Placement)
    obj.Shape = shape


def apply(doc_path: str, updates: list[Any], added: list[Any], out_doc: str) -> dict[Any, Any]:
    """Put each update's new shape (``{"object", "brep", "answers"}``) in its part's place and
    re-point the references to that part by its answers; add a part per ``added`` entry
    (``{"label", "brep"}``); recompute; save as ``out_doc``. Returns ``{"references": rows,
    "errors": [objects that failed], "added": [names]}``."""
    doc = FreeCAD.openDocument(doc_path)
    try:
        rows = []
        for job in updates:
            part = _part(doc, job["object"])
            _put(part, job["brep"])
            rows += repoint(doc, part, mapping(job["answers"]))
        names = []
        for job in added:
            obj = doc.addObject("Part::Feature", "Added")
            obj.Label = job["label"]
            _put(obj, job["brep"])
            names.append(obj.Name)
        doc.recompute()
        errors = [
            {"object": o.Name, "state": list(o.State)}
            for o in doc.Objects
            if "Invalid" in o.State or "Error" in o.State
        ]
        doc.saveAs(out_doc)
        return {"references": rows, "errors": errors, "added": names}
    finally:
        FreeCAD.closeDocument(doc.Name)


def run_job(path: str) -> None:
    """Run the job a JSON file describes and write its result beside it (``result``)."""
    with open(path) as fh:
        job = json.load(fh)
    try:
        if job["action"] == "export":
            result = export(job["document"], job["objects"], job["brep"])
        else:
            result = apply(job["document"], job["updates"], job["added"], job["output"])
    except Exception as exc:  # noqa: BLE001 - reported to brepmatch, which prints one line
        result = {"error": f"{type(exc).__name__}: {exc}"}
    with open(job["result"], "w") as fh:
        json.dump(result, fh)


if os.environ.get("BREPMATCH_FREECAD_JOB"):
    run_job(os.environ["BREPMATCH_FREECAD_JOB"])
    sys.stdout.flush()
