"""Safe reading of CAD files: checks first, then the kernel in a child process with a time limit.

OpenCASCADE's STEP reader can crash the whole process on some corrupted files, or run for a
very long time. By default the file is read in a forked child that hands the shape back in the
kernel's exact binary form; a crash, a time-out or a failure becomes a :class:`BadInputError`
with one clear line, never a dead or hung brepmatch.
"""

from __future__ import annotations

import os
import shutil
import signal
import tempfile
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

from brepmatch.child import ChildResult, call_in_child
from brepmatch.errors import BadInputError
from brepmatch.settings import DEFAULT_MAX_FILE_MB, DEFAULT_READ_TIMEOUT_S

if TYPE_CHECKING:
    from brepmatch.kernel.assembly import BodyRecord


EXTENSIONS = {
    ".step": "step",
    ".stp": "step",
    ".p21": "step",
    ".iges": "iges",
    ".igs": "iges",
    ".brep": "brep",
    ".brp": "brep",
    ".x_t": "xt",
    ".xmt_txt": "xt",
    ".x_b": "xb",
    ".xmt_bin": "xb",
}


@dataclass
class ReadResult:
    shape: object  # TopoDS_Shape
    fmt: str
    warnings: list[str] = field(default_factory=list)
    #: per entity type, one dict per entity in index order (STEP names, colours and layers; XT
    #: attributes; None for other formats)
    attributes: dict[str, list[dict[str, Any]]] | None = None
    #: what ``then`` returned for the shape, computed in the reading child (None without it)
    derived: Any = None
    #: the file's bodies, one per solid in the shape's solid order (product tree and placements)
    bodies: list[BodyRecord] = field(default_factory=list)


def _size(n_bytes: float) -> str:
    """A size in the unit that shows it: bytes, KiB, MiB or GiB, three significant figures."""
    for unit, scale in (("GiB", 2**30), ("MiB", 2**20), ("KiB", 2**10)):
        if n_bytes >= scale:
            return f"{n_bytes / scale:.3g} {unit}"
    return f"{n_bytes:.0f} bytes"


def check_path(path: str | os.PathLike[str], max_mb: float | None = None) -> tuple[Path, str]:
    """Check that ``path`` is a non-empty file of a readable size in a format we read.

    Returns the path and its format; raises :class:`BadInputError` otherwise.
    """
    # the kernel loads only for a file that passed the checks above
    from brepmatch.kernel.io import sniff_format

    p = Path(path)
    name = str(path)
    if not p.exists():
        raise BadInputError("no such file", name)
    if p.is_dir():
        raise BadInputError("is a directory, not a CAD file", name)
    if not p.is_file():
        raise BadInputError("not a regular file", name)
    size = p.stat().st_size
    if size == 0:
        raise BadInputError("empty file", name)
    limit = DEFAULT_MAX_FILE_MB if max_mb is None else max_mb
    if size > limit * 2**20:
        raise BadInputError(
            f"file is {_size(size)}, over the {_size(limit * 2**20)} limit (set BREPMATCH_MAX_FILE_MB to raise it)",
            name,
        )
    try:
        fmt = sniff_format(p)
    except OSError as exc:
        raise BadInputError(f"cannot read: {exc.strerror or exc}", name) from None
    if fmt is None:
        raise BadInputError("not a STEP, IGES, BREP or Parasolid (.x_t, .x_b) file", name)
    return p, fmt


def _read_xt(path: str) -> tuple[object, dict[str, Any] | None, list[str], list[BodyRecord]]:
    # the kernel loads only for a file that passed the checks above
    from brepmatch.kernel.io import KernelReadError
    from brepmatch.loading.xt.read import XtReadError, read_xt

    try:
        with open(path, "rb") as fh:
            got = read_xt(fh.read())
    except XtReadError as exc:
        raise KernelReadError(f"XT: {exc}") from None
    # the kernel loads only for a file that passed the checks above
    from brepmatch.kernel.assembly import plain_bodies

    return got.shape, got.attributes, got.notes, plain_bodies(got.shape, got.placements)


def _read_any(
    path: str, fmt: str, number_notes: bool = True
) -> tuple[object, dict[str, Any] | None, list[str], list[BodyRecord]]:
    """(shape, attributes or None, notes, bodies) in this process: STEP through XDE (names,
    colours, layers and the product tree), XT through our reader (its attributes and instance
    placements), the rest through the plain readers (one body per solid). ``number_notes``
    False leaves a STEP file's number notes to the caller (:func:`_number_notes`)."""
    # the kernel loads only for a file that passed the checks above
    from brepmatch.kernel.assembly import plain_bodies
    from brepmatch.kernel.io import quiet_kernel, read_shape_noting

    quiet_kernel()
    if fmt in ("xt", "xb"):
        return _read_xt(path)
    if fmt == "step":
        # the kernel loads only for a file that passed the checks above
        from brepmatch.kernel.xde import read_step_assembly

        shape, notes, attrs, bodies = read_step_assembly(path, number_notes)
        return shape, attrs, notes, bodies
    shape, notes = read_shape_noting(path, fmt)
    return shape, None, notes, plain_bodies(shape)


def _number_notes(path: str, fmt: str) -> list[str]:
    """A STEP file's notes on damaged numbers (a scan of its text, no kernel call: safe in the
    parent while the child reads); none for other formats."""
    # the kernel loads only for a file that passed the checks above
    from brepmatch.kernel.io import step_number_notes

    return step_number_notes(path) if fmt == "step" else []


def _child(path: str, fmt: str, out: str | None, then: Callable[[object], object] | None = None) -> tuple[Any, ...]:
    # the kernel loads only for a file that passed the checks above
    from brepmatch.kernel.io import KernelReadError, write_bin

    try:
        shape, attrs, notes, bodies = _read_any(path, fmt, number_notes=False)
        if out is not None:  # the shape goes back to the caller
            write_bin(shape, out)
        derived = then(shape) if then is not None else None  # a crash here is the child's too
        return ("ok", "", attrs, notes, bodies, derived)
    except KernelReadError as exc:
        return ("bad", str(exc))
    except Exception as exc:  # noqa: BLE001 - report anything, the parent decides
        return ("bad", f"the kernel failed to read it ({type(exc).__name__}: {exc})")


def _refuse_failed(res: ChildResult, limit: float, name: str) -> None:
    """A :class:`BadInputError` for a reading child that ran out of time or died."""
    if res.timed_out:
        raise BadInputError(f"reading took longer than {limit:g} s (set BREPMATCH_READ_TIMEOUT to allow more)", name)
    if not res.done:
        code = res.exitcode or 0
        why = f"signal {signal.Signals(-code).name}" if code < 0 else f"exit code {code}"
        raise BadInputError(f"the CAD kernel crashed reading it ({why}); the file is probably corrupt", name)


def read(
    path: str | os.PathLike[str],
    *,
    isolate: bool = True,
    timeout: float | None = None,
    max_mb: float | None = None,
    then: Callable[[object], object] | None = None,
    ship_shape: bool = True,
) -> ReadResult:
    """Read a CAD file into one shape (mm), checking it first.

    ``isolate`` runs the kernel in a child process (default; set False only for files you
    wrote yourself). ``timeout`` is in seconds. ``then(shape)``, when given, runs right after
    the read, in the same child: whatever else asks the kernel about an untrusted shape (the
    part's graph and features) crashes the child, not the caller; its (picklable) result is
    ``ReadResult.derived``. ``ship_shape`` False leaves the shape in the child (``shape`` is
    None): for a caller that needs only what ``then`` derived. Raises :class:`BadInputError` on
    bad input.
    """
    # the kernel loads only for a file that passed the checks above
    from brepmatch.kernel.io import KernelReadError, read_shape

    p, fmt = check_path(path, max_mb)
    name = str(path)
    if not isolate:
        try:
            shape, attrs, notes, bodies = _read_any(str(p), fmt)
            kept = shape if ship_shape else None
            return ReadResult(kept, fmt, notes, attrs, then(shape) if then is not None else None, bodies)
        except KernelReadError as exc:
            raise BadInputError(str(exc), name) from None

    limit = DEFAULT_READ_TIMEOUT_S if timeout is None else timeout
    tmp = tempfile.mkdtemp(prefix="brepmatch-read-")
    out = os.path.join(tmp, "shape.bin")
    try:
        to = out if ship_shape else None
        res = call_in_child(  # the child may fork workers of its own
            _child, str(p), fmt, to, then, timeout=limit, daemon=False, meanwhile=lambda: _number_notes(str(p), fmt)
        )
        _refuse_failed(res, limit, name)
        status, text, *extra = res.value
        if status != "ok":
            raise BadInputError(text, name)
        attrs, notes, bodies, derived = extra
        notes = [*notes, *res.beside]
        if not ship_shape:
            return ReadResult(None, fmt, notes, attrs, derived, bodies)
        try:
            shape = read_shape(out, "bin")
        except KernelReadError as exc:
            raise BadInputError(f"could not take the shape over from the reader ({exc})", name) from None
        return ReadResult(shape, fmt, notes, attrs, derived, bodies)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
