"""Answering references to the original's entities: where did each one go?

A reference names one entity of the original, or several that share a name:

* ``{"kind": "faces", "index": 3}``: by index (0-based, as ``inspect`` lists them);
* ``{"element": "Face4"}``: by FreeCAD / OpenCASCADE sub-element name (``Face{index+1}``,
  ``Edge{index+1}``, ``Vertex{index+1}``);
* ``{"name": "mount face"}``: by the name the original's file gives it (STEP, through XDE);
  optional ``"kind"`` narrows it; every entity with that name is answered;
* ``{"xt_id": 4711}``: by Parasolid export id (``.x_t`` files);
* ``{"feature": "hole", "index": 2}``: a recognised feature's faces (or those of ``"kind"``),
  numbered as ``inspect --features`` lists them (``hole``, ``slot``, ``boss``, ``pocket``,
  ``fillet``, ``chamfer``, ``pattern``: a pattern's members' entities);
* any of these with ``"body"``: the body's instance path (``"Rig/left bracket"``), its name
  when no other body has it, or its index (as ``inspect`` lists them); ``element`` and
  ``index`` then count within that body, as FreeCAD numbers each object of an imported
  assembly, and ``name`` / ``xt_id`` look only there. Its answers also name the updated body
  and the element in that body's numbering (``updated_body``, ``updated_body_element``).

Each may carry an ``"id"`` of the caller's, repeated in its answers. An answer for an entity in
a recognised feature also gives what became of that feature and of its pattern (``features``:
the matches file's rows). Answers fail closed:

* ``matched``: one partner (``updated``, ``score``, ``change``);
* ``split``: the entity became several (``pieces``, the main one first);
* ``merged``: it and others (``with``) became one updated entity (``updated``);
* ``ambiguous``: unmatched, but the updated part holds free entities that look exactly like it
  (same type, size and moments: :func:`~brepmatch.matching.registration.look_alikes`); the
  matcher could not tell which: ``candidates``, each with a nearness score
  (1 − centroid distance / part size, in [0, 1]);
* ``lost``: unmatched, and nothing in the updated part looks like it.

A reference that names nothing in the original (an index out of range, an unknown name) is
bad input: :class:`~brepmatch.errors.BadInputError`, never an answer.
"""

from __future__ import annotations

import json
import re
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING, Any, Literal

import numpy as np

from brepmatch.errors import BadInputError
from brepmatch.loading.part import body_part
from brepmatch.loading.xt import ID_ATTRIBUTE
from brepmatch.matching.feature_changes import LISTS, feature_changes
from brepmatch.matching.registration import look_alikes
from brepmatch.matching.result import Matches, part_header
from brepmatch.recognition import Recognised
from brepmatch.vocabulary import KINDS, Kind

if TYPE_CHECKING:
    from brepmatch.loading.part import Part

Answer = Literal["matched", "split", "merged", "ambiguous", "lost"]
ANSWERS: tuple[Answer, ...] = ("matched", "split", "merged", "ambiguous", "lost")
#: FreeCAD / OCCT sub-element names: ``Face1`` is face index 0
ELEMENT_PREFIX: dict[Kind, str] = {"faces": "Face", "edges": "Edge", "vertices": "Vertex"}
_ELEMENT = re.compile(r"^(Face|Edge|Vertex)([1-9][0-9]*)$")


def element_name(kind: Kind, index: int) -> str:
    """The FreeCAD / OpenCASCADE sub-element name of an entity: ``Face{index+1}``."""
    return f"{ELEMENT_PREFIX[kind]}{index + 1}"


def element_index(name: str) -> tuple[Kind, int]:
    """(kind, index) of a sub-element name (``Edge3`` -> ("edges", 2)); ValueError otherwise."""
    m = _ELEMENT.match(name.strip())
    if not m:
        raise ValueError(f"not a sub-element name (FaceN, EdgeN, VertexN with N >= 1): {name!r}")
    kind = next(k for k, p in ELEMENT_PREFIX.items() if p == m.group(1))
    return kind, int(m.group(2)) - 1


@dataclass(frozen=True)
class Candidate:
    updated: int
    score: float


@dataclass(frozen=True)
class Resolved:
    """The answer for one original entity a reference names."""

    ref: dict[str, Any]
    kind: Kind
    original: int
    answer: Answer
    updated: int | None = None
    score: float | None = None
    change: str | None = None
    pieces: tuple[int, ...] = ()
    merged_with: tuple[int, ...] = ()
    candidates: tuple[Candidate, ...] = field(default=())
    #: with a reference that names a body: the updated body the answer lies in and the
    #: answer's index in that body's own numbering
    updated_body: dict[str, Any] | None = None
    updated_in_body: int | None = None
    #: the rows of the matches file's ``features`` section for the features the entity is in
    features: tuple[dict[str, Any], ...] = ()

    def to_json(self) -> dict[str, Any]:
        out: dict[str, Any] = {"ref": self.ref, "kind": self.kind, "original": self.original}
        out["element"] = element_name(self.kind, self.original)
        out["answer"] = self.answer
        if self.updated is not None:
            out["updated"] = self.updated
            out["updated_element"] = element_name(self.kind, self.updated)
        if self.score is not None:
            out["score"] = round(self.score, 6)
        if self.change is not None:
            out["change"] = self.change
        if self.pieces:
            out["pieces"] = list(self.pieces)
            out["piece_elements"] = [element_name(self.kind, u) for u in self.pieces]
        if self.merged_with:
            out["with"] = list(self.merged_with)
        if self.candidates:
            out["candidates"] = [{"updated": c.updated, "score": round(c.score, 6)} for c in self.candidates]
        if self.updated_body is not None and self.updated_in_body is not None:
            out["updated_body"] = self.updated_body
            out["updated_body_element"] = element_name(self.kind, self.updated_in_body)
        if self.features:
            out["features"] = list(self.features)
        return out


def _by_attribute(part: Part, key: str, value: Any, kinds: tuple[Kind, ...]) -> list[tuple[Kind, int]]:
    attrs = part.attributes or {}
    return [(k, i) for k in kinds for i, a in enumerate(attrs.get(k, ())) if a and a.get(key) == value]


def body_of_ref(ref: dict[str, Any], part: Part) -> int | None:
    """The index of the body a reference names (``"body"``), None when it names none;
    :class:`BadInputError` when it names no body of ``part``, or several."""
    if "body" not in ref:
        return None
    want = ref["body"]
    if isinstance(want, int) and not isinstance(want, bool):
        if 0 <= want < len(part.bodies):
            return want
    elif isinstance(want, str):
        by_path = [k for k, b in enumerate(part.bodies) if b.instance and "/".join(b.instance) == want]
        by_name = [k for k, b in enumerate(part.bodies) if b.name == want]
        for found in (by_path, by_name):
            if len(found) == 1:
                return found[0]
        if len(by_name) > 1:
            raise BadInputError(f"body {want!r} names {len(by_name)} bodies of {part.path}: give its instance path")
    raise BadInputError(f"reference {json.dumps(ref)[:60]} names no body of {part.path}")


def targets(ref: object, original: Part, found: Recognised | None = None) -> list[tuple[Kind, int]]:
    """The original entities one reference names (whole-part indices); :class:`BadInputError`
    when it names none. ``found``: the original's features, for a reference that names one."""
    if not isinstance(ref, dict):
        raise BadInputError(f"a reference must be an object, got {json.dumps(ref)[:60]}")
    if "feature" in ref:
        return _feature_targets(ref, original, found)
    body = body_of_ref(ref, original)
    if body is not None and len(original.bodies) > 1:
        view = body_part(original, body)
        local = targets({k: v for k, v in ref.items() if k != "body"}, view.part)
        return [(k, int(view.of(k)[i])) for k, i in local]
    kind = ref.get("kind")
    if kind is not None and kind not in KINDS:
        raise BadInputError(f"unknown kind {kind!r} in reference {json.dumps(ref)[:60]} (known: {', '.join(KINDS)})")
    kinds = (kind,) if kind else KINDS
    if "element" in ref:
        try:
            got = [element_index(str(ref["element"]))]
        except ValueError as exc:
            raise BadInputError(str(exc)) from None
    elif "index" in ref:
        if kind is None or not isinstance(ref["index"], int):
            raise BadInputError(f"an index reference needs 'kind' and an integer 'index': {json.dumps(ref)[:60]}")
        got = [(kind, ref["index"])]
    elif "name" in ref:
        got = _by_attribute(original, "name", ref["name"], kinds)
    elif "xt_id" in ref:
        got = _by_attribute(original, ID_ATTRIBUTE, str(ref["xt_id"]), kinds)
    else:
        raise BadInputError(f"a reference needs 'index', 'element', 'name' or 'xt_id': {json.dumps(ref)[:60]}")
    counts = original.counts()
    bad = [(k, i) for k, i in got if not 0 <= i < counts[k]]
    if not got or bad:
        raise BadInputError(f"reference {json.dumps(ref)[:60]} names no entity of {original.path}")
    return got


def _feature_targets(ref: dict[str, Any], original: Part, found: Recognised | None) -> list[tuple[Kind, int]]:
    """The entities of the feature ``{"feature": KIND, "index": N}`` names (its faces, or those
    of ``"kind"``; a pattern's are all its members')."""
    what, index, kind = ref["feature"], ref.get("index"), ref.get("kind", "faces")
    if what not in LISTS:
        raise BadInputError(f"unknown feature {what!r} in reference {json.dumps(ref)[:60]} (known: {', '.join(LISTS)})")
    if kind not in KINDS:
        raise BadInputError(f"unknown kind {kind!r} in reference {json.dumps(ref)[:60]} (known: {', '.join(KINDS)})")
    found = found or original.recognised()
    items = getattr(found, LISTS[what])
    if not isinstance(index, int) or isinstance(index, bool) or not 0 <= index < len(items):
        raise BadInputError(
            f"reference {json.dumps(ref)[:60]} names no {what} of {original.path} (it has {len(items)})"
        )
    x = items[index]
    members = [getattr(found, x.of)[m] for m in x.members] if what == "pattern" else [x]
    return [(kind, int(i)) for i in sorted({i for m in members for i in getattr(m, kind)})]


def _feature_rows(
    original: Part, updated: Part, matches: Matches, found: tuple[Recognised, Recognised]
) -> dict[tuple[str, int], tuple[dict[str, Any], ...]]:
    """(entity kind, original entity) -> the ``features`` rows of the features that hold it."""
    rows = feature_changes(original, updated, matches, found)
    out: dict[tuple[str, int], list[dict[str, Any]]] = {}
    for row in rows:
        if row.original is None:
            continue
        x = getattr(found[0], LISTS[row.kind])[row.original]
        members = [getattr(found[0], x.of)[m] for m in x.members] if row.kind == "pattern" else [x]
        for kind in KINDS:
            for i in {i for m in members for i in getattr(m, kind)}:
                out.setdefault((kind, int(i)), []).append(row.to_json())
    return {k: tuple(v) for k, v in out.items()}


def _look_alike_candidates(
    original: Part, updated: Part, matches: Matches, kind: Kind, o: int
) -> tuple[Candidate, ...]:
    """Free updated entities that look exactly like original entity ``o`` (faces and edges)."""
    if kind == "vertices":
        return ()
    nf_a, nf_b = original.counts()["faces"], updated.counts()["faces"]
    lk = look_alikes(original, updated)
    row = o if kind == "faces" else nf_a + o
    taken = set(matches.claimed(kind, "updated"))
    size = max(original.size(), updated.size(), 1e-9)
    out = []
    for j in lk.pairs[lk.pairs[:, 0] == row, 1].tolist():
        u = j if kind == "faces" else j - nf_b
        if (kind == "faces") != (j < nf_b) or u in taken:
            continue
        near = 1.0 - min(1.0, float(np.linalg.norm(lk.ca[row] - lk.cb[j])) / size)
        out.append(Candidate(int(u), near))
    return tuple(sorted(out, key=lambda c: (-c.score, c.updated)))


def resolve_one(ref: dict[str, Any], kind: Kind, o: int, original: Part, updated: Part, matches: Matches) -> Resolved:
    """The answer for original entity ``o`` of ``kind`` (see the module)."""
    for m in matches.of(kind):
        if m.original == o or o in m.merged:
            if m.merged:
                others = tuple(sorted(x for x in (m.original, *m.merged) if x != o))
                return Resolved(ref, kind, o, "merged", m.updated, m.score, m.change, merged_with=others)
            if m.also:
                return Resolved(ref, kind, o, "split", m.updated, m.score, m.change, pieces=(m.updated, *m.also))
            return Resolved(ref, kind, o, "matched", m.updated, m.score, m.change)
    cands = _look_alike_candidates(original, updated, matches, kind, o)
    return Resolved(ref, kind, o, "ambiguous", candidates=cands) if cands else Resolved(ref, kind, o, "lost")


def check_refs(refs: list[Any], original: Part, found: Recognised | None = None) -> None:
    """Raise :class:`BadInputError` for the first reference that names no entity of ``original``."""
    if not isinstance(refs, list):
        raise BadInputError('references must be a list (or {"refs": [...]})')
    for ref in refs:
        targets(ref, original, found)


def _in_body(answer: Resolved, updated: Part) -> Resolved:
    """``answer`` with the updated body it lies in, and its index in that body's numbering."""
    if answer.updated is None:
        return answer
    for k, body in enumerate(updated.bodies):
        if answer.updated in set(body.of(answer.kind).tolist()):
            local = (
                body_part(updated, k).of(answer.kind).tolist().index(answer.updated)
                if len(updated.bodies) > 1
                else answer.updated
            )
            side = {"index": k, "name": body.name, "instance": list(body.instance)}
            return replace(answer, updated_body=side, updated_in_body=local)
    return answer


def resolve(refs: list[Any], original: Part, updated: Part, matches: Matches) -> list[Resolved]:
    """Answers for a list of references (see the module), in order; a reference naming several
    entities gets one answer each; an entity in a recognised feature carries what became of
    the feature (and of its pattern)."""
    ra = original.recognised()
    check_refs(refs, original, ra)
    rows = _feature_rows(original, updated, matches, (ra, updated.recognised()))
    out = []
    for ref in refs:
        for kind, o in targets(ref, original, ra):
            got = replace(resolve_one(ref, kind, o, original, updated, matches), features=rows.get((kind, o), ()))
            out.append(_in_body(got, updated) if "body" in ref else got)
    return out


def read_refs(path: str) -> list[Any]:
    """The references in a JSON file: a list, or an object with a ``refs`` list."""
    try:
        with open(path) as fh:
            data = json.load(fh)
    except FileNotFoundError:
        raise BadInputError("no such file", path) from None
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise BadInputError(f"not a JSON references file ({exc})", path) from None
    refs = data.get("refs") if isinstance(data, dict) else data
    if not isinstance(refs, list):
        raise BadInputError('expected a list of references, or {"refs": [...]}', path)
    return refs


#: the answers file (``transfer --refs``, the service's ``/transfer``): its format and version
REFS_FORMAT = "brepmatch.refs"
REFS_VERSION = 1


def answers_document(answers: list[Resolved], original: Part, updated: Part, method: str) -> dict[str, Any]:
    """The answers file for ``answers``: the format and version, both parts' headers (as a
    matches file has them), the method, and one entry per answer."""
    return {
        "format": REFS_FORMAT,
        "version": REFS_VERSION,
        "original": part_header(original),
        "updated": part_header(updated),
        "method": method,
        "answers": [a.to_json() for a in answers],
    }
