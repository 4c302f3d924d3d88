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
from dataclasses import dataclass
from pathlib import Path

from brepmatch.errors import BadInputError
from brepmatch.settings import DEFAULT_FREECAD_TIMEOUT_S, ReadLimits

SCRIPT = Path(__file__).with_name("freecad") / "brepmatch_freecad.py"


@dataclass(frozen=True)
class Updated:
    """What one update did: each reference's row (object, property, element, answer, now) and
    the objects that failed to recompute."""

    output: str
    references: list[dict]
    errors: list[dict]

    @property
    def not_repointed(self) -> list[dict]:
        return [r for r in self.references if not r["now"]]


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


def _job(freecad: FreeCAD, tmp: Path, name: str, **job) -> dict:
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


def update(
    document: str,
    part: str,
    new_file: str,
    output: str,
    method: str | None = None,
    limits: ReadLimits = ReadLimits(),
    freecad: FreeCAD = FreeCAD(),
) -> Updated:
    """Update ``part`` of ``document`` to ``new_file`` and save as ``output`` (see the module);
    ``limits``: how ``new_file`` is read."""
    from brepmatch.kernel.io import write_brep
    from brepmatch.loading.part import load
    from brepmatch.pipeline import MatchOptions, match_pair
    from brepmatch.transfer.refs import resolve
    from brepmatch.vocabulary import DEFAULT_METHOD

    doc = Path(document)
    if not doc.is_file():
        raise BadInputError("no such FreeCAD document", document)
    options = MatchOptions(method=method or DEFAULT_METHOD, limits=limits)
    new = load(new_file, limits=limits)  # bad input refused before FreeCAD starts
    with tempfile.TemporaryDirectory(prefix="brepmatch-freecad-") as tmp_name:
        tmp = Path(tmp_name)
        exported = _job(
            freecad,
            tmp,
            "export",
            action="export",
            document=str(doc.resolve()),
            object=part,
            brep=str(tmp / "old.brep"),
        )
        got = match_pair(tmp / "old.brep", new, options)
        refs = [{"element": e} for e in sorted({r["element"] for r in exported["references"]})]
        answers = resolve(refs, got.original, new, got.matches)
        (tmp / "answers.json").write_text(json.dumps({"answers": [a.to_json() for a in answers]}))
        write_brep(new.shape, tmp / "new.brep")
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
                object=part,
                brep=str(tmp / "new.brep"),
                answers=str(tmp / "answers.json"),
                output=str(staged),
            )
            os.replace(staged, out)
        finally:
            staged.unlink(missing_ok=True)
    return Updated(str(output), applied["references"], applied["errors"])
