"""Update an imported part in a FreeCAD document to a new file, re-pointing every reference to
its sub-elements (``brepmatch freecad-update DOC.FCStd OBJECT NEW.step -o OUT.FCStd``).

Three steps, FreeCAD and brepmatch each in their own process (each links its own
OpenCASCADE): ``freecadcmd`` exports the part's shape (BREP, FreeCAD's own element order) and
lists the references to it; brepmatch matches it against the new file and answers each
referenced element (:func:`~brepmatch.transfer.refs.resolve`); ``freecadcmd`` puts the new shape
(as brepmatch read it, written as BREP so the element order is the one matched) in the part's
place, re-points the references, recomputes and saves.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import tempfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from brepmatch.errors import BadInputError
from brepmatch.settings import DEFAULT_FREECAD_TIMEOUT_S, ReadLimits

if TYPE_CHECKING:
    from brepmatch.loading.part import Part
    from brepmatch.matching.result import Matches

SCRIPT = Path(__file__).with_name("freecad") / "brepmatch_freecad.py"


@dataclass(frozen=True)
class Updated:
    """What one update did: each reference's row (object, property, element, answer, now), the
    objects that failed to recompute, and per part updated its row (object, label, what became
    of it: ``updated``, ``left`` with why, or ``added``, and its bodies' changes)."""

    output: str
    references: list[dict[Any, Any]]
    errors: list[dict[Any, Any]]
    objects: list[dict[Any, Any]] = field(default_factory=list)

    @property
    def not_repointed(self) -> list[dict[Any, Any]]:
        return [r for r in self.references if not r["now"]]

    @property
    def left(self) -> list[dict[Any, Any]]:
        """The parts left as they were (their bodies not found in the new file, or ambiguous)."""
        return [o for o in self.objects if o["now"] == "left"]


@dataclass(frozen=True)
class FreeCAD:
    """How FreeCAD is run: its command-line executable (None: ``freecadcmd`` on the PATH) and
    the seconds one step may take."""

    command: str | None = None
    timeout_s: float = DEFAULT_FREECAD_TIMEOUT_S


def freecadcmd(command: str | None = None) -> str:
    """The FreeCAD command-line executable: ``command``, else ``freecadcmd`` on the PATH."""
    for name in (command, "freecadcmd", "FreeCADCmd"):
        if name and shutil.which(name):
            return str(shutil.which(name))
    raise BadInputError("FreeCAD's freecadcmd was not found (install FreeCAD, or set BREPMATCH_FREECADCMD)")


def _job(freecad: FreeCAD, tmp: Path, name: str, **job: Any) -> dict[Any, Any]:
    """Run one step of the FreeCAD side; its result, or BadInputError with its one line."""
    path, result = tmp / f"{name}.json", tmp / f"{name}.result.json"
    path.write_text(json.dumps({**job, "result": str(result)}))
    env = {**os.environ, "BREPMATCH_FREECAD_JOB": str(path)}
    limit = freecad.timeout_s
    try:
        done = subprocess.run(
            [freecadcmd(freecad.command), str(SCRIPT)], env=env, capture_output=True, text=True, timeout=limit
        )
    except subprocess.TimeoutExpired:
        raise BadInputError(f"FreeCAD took longer than {limit:g} s ({name})") from None
    if not result.exists():
        tail = (done.stderr or done.stdout).strip().splitlines()[-1:] or ["no output"]
        raise BadInputError(f"FreeCAD failed ({name}): {tail[0][:200]}")
    out = json.loads(result.read_text())
    if "error" in out:
        raise BadInputError(f"FreeCAD: {out['error']}")
    return out


class _Plan:
    """What brepmatch asks FreeCAD to do: per part its new shape and answers, or why it is left,
    and the new file's bodies to add as parts of their own."""

    def __init__(self, tmp: Path) -> None:
        self.tmp = tmp
        self.updates: list[dict[Any, Any]] = []
        self.added: list[dict[Any, Any]] = []
        self.objects: list[dict[Any, Any]] = []

    def brep(self, shapes: list[Any], name: str) -> str:
        """Write ``shapes`` (one shape, or several as one compound) as BREP; its path."""
        # the kernel loads when a document is updated, not when the command starts
        from brepmatch.kernel.io import write_brep
        from brepmatch.kernel.ops import compound

        path = self.tmp / f"{name}.brep"
        write_brep(shapes[0] if len(shapes) == 1 else compound(*shapes), path)
        return str(path)


def _held(old: Part, exported: list[dict[Any, Any]]) -> list[list[int]]:
    """Per exported part, the indices of the old part's bodies it holds (the export is one
    compound of the parts in order, so each part holds the next run of faces)."""
    counts = [row["counts"] for row in exported]
    if any(sum(c[k] for c in counts) != old.counts()[k] for k in ("faces", "edges", "vertices")):
        raise BadInputError("the parts share faces, edges or vertices; update them one at a time")
    ends = np.cumsum([c["faces"] for c in counts])
    starts = ends - [c["faces"] for c in counts]
    held: list[list[int]] = [[] for _ in exported]
    for k, body in enumerate(old.bodies):
        first = int(body.faces[0]) if len(body.faces) else -1
        o = int(np.searchsorted(ends, first, side="right"))
        if first < 0 or o >= len(exported) or int(body.faces[-1]) >= ends[o] or first < starts[o]:
            raise BadInputError("a body of the exported parts spans two of them; update them one at a time")
        held[o].append(k)
    return held


def _namer(new: Part, bodies: list[int]) -> Any:
    """For the new shape made of ``bodies`` (their shapes in that order): the element name of
    a whole-part entity of ``new`` in it, or None when it is not in it."""
    # the kernel loads when a document is updated, not when the command starts
    from brepmatch.kernel.ops import compound
    from brepmatch.kernel.topology import extract, positions_in
    from brepmatch.loading.part import body_part

    shapes = [body_part(new, k).part.shape for k in bodies]
    index = extract(shapes[0] if len(shapes) == 1 else compound(*shapes))[0]
    finders = {kind: positions_in(getattr(index, kind)) for kind in ("faces", "edges", "vertices")}

    def name(kind: str, j: int) -> str | None:
        # the names are those answers carry
        from brepmatch.transfer.refs import element_name

        at = finders[kind]([getattr(new.index, kind)[j]])
        return element_name(kind, at[0]) if at else None  # type: ignore[arg-type]

    return name


def _answers(
    row: dict[Any, Any], offset: dict[str, int], old: Part, new: Part, matches: Matches, name: Any
) -> list[dict[Any, Any]]:
    """The answers for one part's referenced elements, named in its new shape (an answer
    outside that shape is lost: never re-pointed elsewhere)."""
    # the kernel loads when a document is updated, not when the command starts
    from brepmatch.transfer.refs import element_index, resolve

    out = []
    for element in sorted({r["element"] for r in row["references"]}):
        kind, n = element_index(element)
        got = resolve([{"kind": kind, "index": offset[kind] + n}], old, new, matches)[0]
        now = [name(kind, j) for j in ((got.updated, *got.pieces[1:]) if got.updated is not None else ())]
        item: dict[str, Any] = {"element": element, "answer": got.answer}
        if now and None not in now:
            item.update(updated_element=now[0], piece_elements=now)
        elif got.answer != "ambiguous":
            item["answer"] = "lost"
        out.append(item)
    return out


def plan_update(exported: list[dict[Any, Any]], old: Part, new: Part, matches: Matches, tmp: Path, add: bool) -> _Plan:
    """What to do with each exported part (``exported``: FreeCAD's rows; ``old``: their shapes
    as one part) given the matches to ``new``; ``add``: add the new file's unpaired bodies as
    parts of their own."""
    plan = _Plan(tmp)
    partner = {row.original: row for row in matches.bodies if row.original is not None}
    offset = {k: 0 for k in ("faces", "edges", "vertices")}
    for o, (row, bodies) in enumerate(zip(exported, _held(old, exported))):
        changes = [{"body": old.bodies[k].label, **_pairing(partner.get(k), new)} for k in bodies]
        now = [u for k in bodies if k in partner and (u := partner[k].updated) is not None]
        entry = {"object": row["name"], "label": row["label"], "bodies": changes}
        if not now:
            why = "ambiguous" if any(c["change"] == "ambiguous" for c in changes) else "not in the new file"
            plan.objects.append({**entry, "now": "left", "why": why})
        else:
            name = _namer(new, now)
            answers = _answers(row, offset, old, new, matches, name)
            brep = plan.brep([new_shape(new, k) for k in now], f"new-{o}")
            plan.updates.append({"object": row["name"], "brep": brep, "answers": answers})
            plan.objects.append({**entry, "now": "updated"})
        for k in offset:
            offset[k] += row["counts"][k]
    if add:
        for pair in matches.bodies:
            if pair.original is None and pair.updated is not None and pair.change == "added":
                body = new.bodies[pair.updated]
                brep = plan.brep([new_shape(new, pair.updated)], f"added-{pair.updated}")
                plan.added.append({"label": body.label, "brep": brep})
                plan.objects.append({"object": None, "label": body.label, "bodies": [], "now": "added"})
    return plan


def new_shape(new: Part, k: int) -> Any:
    """Body ``k`` of ``new`` as a shape of its own, where the file places it."""
    # the kernel loads when a document is updated, not when the command starts
    from brepmatch.loading.part import body_part

    return body_part(new, k).part.shape


def _pairing(row: Any, new: Part) -> dict[Any, Any]:
    if row is None or row.updated is None:
        return {"change": row.change if row is not None else "removed", "updated": None}
    return {"change": row.change, "updated": new.bodies[row.updated].label}


def update(
    document: str,
    parts: list[str] | None,
    new_file: str,
    output: str,
    method: str | None = None,
    limits: ReadLimits = ReadLimits(),
    freecad: FreeCAD = FreeCAD(),
) -> Updated:
    """Update the named imported parts of ``document`` (None: every imported part, and the new
    file's bodies none of them pairs with added as parts of their own) to ``new_file`` and save
    as ``output`` (see the module): the parts' shapes are matched to ``new_file`` as one part,
    body by body, so each part gets the body (or bodies) its own pair with. ``limits``: how
    ``new_file`` is read."""
    from brepmatch.loading.part import load
    from brepmatch.pipeline import MatchOptions, match_pair
    from brepmatch.vocabulary import DEFAULT_METHOD

    doc = Path(document)
    if not doc.is_file():
        raise BadInputError("no such FreeCAD document", document)
    options = MatchOptions(method=method or DEFAULT_METHOD, limits=limits)
    new = load(new_file, limits=limits)  # bad input refused before FreeCAD starts
    with tempfile.TemporaryDirectory(prefix="brepmatch-freecad-") as tmp_name:
        tmp = Path(tmp_name)
        old_brep = tmp / "old.brep"
        names = ["*"] if parts is None else list(parts)
        exported = _job(
            freecad, tmp, "export", action="export", document=str(doc.resolve()), objects=names, brep=str(old_brep)
        )
        got = match_pair(old_brep, new, options)
        plan = plan_update(exported["objects"], got.original, new, got.matches, tmp, add=parts is None)
        out = Path(output).resolve()
        out.parent.mkdir(parents=True, exist_ok=True)
        staged = out.with_name(f".{out.stem}.{os.getpid()}.partial.FCStd")  # saved whole, then moved
        try:
            applied = _job(
                freecad,
                tmp,
                "apply",
                action="apply",
                document=str(doc.resolve()),
                updates=plan.updates,
                added=plan.added,
                output=str(staged),
            )
            os.replace(staged, out)
        finally:
            staged.unlink(missing_ok=True)
    added = iter(applied["added"])
    objects = [{**o, "object": next(added)} if o["now"] == "added" else o for o in plan.objects]
    return Updated(str(output), applied["references"], applied["errors"], objects)
