"""Reading and writing shapes with OpenCASCADE (STEP, IGES, BREP, binary BREP).

These functions run the kernel in the calling process; untrusted files go through
:mod:`brepmatch.loading.reader`, which calls them in a child process with a time limit.
Lengths are millimetres: the STEP and IGES readers convert to the session unit (mm).
"""

from __future__ import annotations

import os
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from OCP.BinTools import BinTools
from OCP.BRep import BRep_Builder
from OCP.BRepTools import BRepTools
from OCP.IFSelect import IFSelect_ReturnStatus
from OCP.IGESControl import IGESControl_Reader
from OCP.Interface import Interface_Static
from OCP.Message import Message, Message_Gravity
from OCP.STEPControl import STEPControl_AsIs, STEPControl_Reader, STEPControl_Writer
from OCP.TopoDS import TopoDS_Shape

FORMATS = ("step", "iges", "brep")


class KernelReadError(Exception):
    """The kernel could not turn the file into a shape; the message says why, in one line."""


def quiet_kernel() -> None:
    """Silence OpenCASCADE's own console messages (they would mix with our one-line errors)."""
    printers = Message.DefaultMessenger_s().Printers()
    for i in range(1, printers.Length() + 1):
        printers.Value(i).SetTraceLevel(Message_Gravity.Message_Fail)


def sniff_format(path: str | os.PathLike[str]) -> str | None:
    """The CAD format of a file from its first bytes, or None when it is none we read.

    Content decides, not the extension: a renamed file is still read, and a text file named
    ``.step`` is refused.
    """
    with open(path, "rb") as fh:
        head = fh.read(4096)
    text = head.lstrip(b"\xef\xbb\xbf").lstrip()
    if text.startswith(b"ISO-10303-21"):
        return "step"
    if text.startswith(b"**ABCDEFGHIJKLMNOPQRSTUVWXYZ"):
        return "xb" if b"FORMAT=binary" in head else "xt"
    if text.startswith(b"T51 : TRANSMIT FILE"):
        return "xt"
    if head.startswith(b"PS\x00") or head.startswith(b"PS\x01") or b"BINARY TRANSMIT" in head[:128]:
        return "xb"
    if text.startswith(b"DBRep_DrawableShape") or text.startswith(b"CASCADE Topology"):
        return "brep"
    if head.startswith(b"Open CASCADE Topology") or b"BinTools" in head[:64]:
        return "bin"
    lines = head.split(b"\n")
    first = lines[0].rstrip(b"\r")
    if len(first) >= 73 and first[72:73] == b"S":
        return "iges"
    return None


def check_step_complete(path: Path) -> None:
    size = path.stat().st_size
    with open(path, "rb") as fh:
        fh.seek(max(0, size - 4096))
        tail = fh.read()
    if b"END-ISO-10303-21" not in tail:
        raise KernelReadError("truncated STEP file (no END-ISO-10303-21 trailer)")


#: a failure on a parameter that names or describes an entity, not its geometry: many
#: exporters write ``$`` (unset) where the standard requires a string there
_BENIGN_FAIL = re.compile(r"\((?:\w+\.)*(?:name|description|id)\) not a quoted String")


@dataclass(frozen=True)
class Fails:
    """What a reader's checks counted: ``count`` failures that may touch geometry or topology,
    ``benign`` ones on a name or description only (not damage), and ``where`` (up to three
    ``#N TYPE`` of the entities the counted failures are on)."""

    count: int = 0
    benign: int = 0
    where: tuple[str, ...] = ()

    def __add__(self, other: Fails) -> Fails:
        return Fails(self.count + other.count, self.benign + other.benign, (self.where + other.where)[:3])


def read_fails(checks: Any, model: Any = None) -> Fails:
    """The failures in an ``Interface_CheckIterator`` (entities named from ``model`` when given)."""
    count = benign = 0
    where: list[str] = []
    checks.Start()
    while checks.More():
        check = checks.Value()
        for i in range(1, check.NbFails() + 1):
            text = check.CFail(i)
            text = text if isinstance(text, str) else text.ToCString()
            if _BENIGN_FAIL.search(text):
                benign += 1
                continue
            count += 1
            number = checks.Number()
            if len(where) < 3 and model is not None and 0 < number <= model.NbEntities():
                where.append(f"#{number} {model.Value(number).DynamicType().Name().partition('_')[2]}")
        checks.Next()
    return Fails(count, benign, tuple(where))


def read_shape(path: str | os.PathLike[str], fmt: str) -> TopoDS_Shape:
    """Read ``path`` in format ``fmt`` (one of :data:`FORMATS` or ``"bin"``) into one shape.

    Raises :class:`KernelReadError` when the kernel reports failure or transfers nothing.
    """
    return read_shape_noting(path, fmt)[0]


def read_shape_noting(path: str | os.PathLike[str], fmt: str) -> tuple[TopoDS_Shape, list[str]]:
    """:func:`read_shape`, and what the reader says it lost: for STEP and IGES, one note with
    the failures its checks counted while parsing and while transferring (none when clean)."""
    p = Path(path)
    if fmt == "step":
        check_step_complete(p)
        reader = STEPControl_Reader()
        check_step_read(reader.ReadFile(str(p)), reader)
        parsed = read_fails(reader.WS().ModelCheckList(True), reader.WS().Model())
        reader.TransferRoots()
        return one_shape(reader), step_loss_notes(reader, parsed) + step_number_notes(p)
    if fmt == "iges":
        reader = IGESControl_Reader()
        status = reader.ReadFile(str(p))
        if status != IFSelect_ReturnStatus.IFSelect_RetDone:
            raise KernelReadError(f"not a readable IGES file ({status.name.removeprefix('IFSelect_')})")
        parsed = read_fails(reader.WS().ModelCheckList(True), reader.WS().Model())
        reader.TransferRoots()
        transferred = read_fails(reader.WS().TransferReader().LastCheckList(), reader.WS().Model())
        return one_shape(reader), _loss_notes(parsed, transferred)
    if fmt == "brep":
        shape = TopoDS_Shape()
        if not BRepTools.Read_s(shape, str(p), BRep_Builder()):
            raise KernelReadError("not a readable BREP file")
    elif fmt == "bin":
        shape = TopoDS_Shape()
        if not BinTools.Read_s(shape, str(p)):
            raise KernelReadError("not a readable binary BREP file")
    else:
        raise KernelReadError(f"unknown format {fmt!r}")
    if shape is None or shape.IsNull():
        raise KernelReadError("the file holds no geometry")
    return shape, []


#: a number beyond this in a STEP point or direction is a damaged one (the loader refuses
#: geometry beyond 1e6 mm; a point out there that the shape does not reach was lost by it)
STEP_NUMBER_LIMIT = 1e6
_STEP_TUPLE = re.compile(rb"(CARTESIAN_POINT|DIRECTION)\s*\(\s*'[^']*'\s*,\s*\(([^)]*)\)")


#: a tuple of plain numbers with at most 6 digits before the point and no positive exponent:
#: every one of them within :data:`STEP_NUMBER_LIMIT` (anything else is parsed number by number)
_PLAIN_NUMBER = rb"\s*[+-]?(?:\d{1,6}(?:\.\d*)?|\.\d+)(?:[eE](?:-\d+|\+?0+))?\s*"
_PLAIN_TUPLE = re.compile(_PLAIN_NUMBER + rb"(?:," + _PLAIN_NUMBER + rb")*")


def bad_step_tuple(numbers: bytes) -> bool:
    """Does one comma-separated tuple of a point or direction hold a number beyond
    :data:`STEP_NUMBER_LIMIT`, or something that is not a number?"""
    if _PLAIN_TUPLE.fullmatch(numbers):
        return False  # the fast path: nothing here can be out of range
    try:
        return any(not abs(float(x)) <= STEP_NUMBER_LIMIT for x in numbers.split(b","))
    except ValueError:
        return True


def step_number_notes(path: str | os.PathLike[str]) -> list[str]:
    """A note when the file's ``CARTESIAN_POINT`` or ``DIRECTION`` entities hold numbers no
    part has (beyond :data:`STEP_NUMBER_LIMIT`, or not numbers): damage the reader itself
    does not report, and that can change the shape read (a garbled direction is still a
    direction, a far point may be trimmed away)."""
    data = Path(path).read_bytes()
    bad = sum(bad_step_tuple(m.group(2)) for m in _STEP_TUPLE.finditer(data))
    if not bad:
        return []
    return [
        f"{bad} points or directions in the file hold numbers beyond {STEP_NUMBER_LIMIT:g} "
        "(damaged numbers?): the shape read may differ from the one written"
    ]


def check_step_read(status: Any, reader: Any) -> None:
    """Raise :class:`KernelReadError` unless a STEP ``ReadFile`` worked and left roots to transfer."""
    if status != IFSelect_ReturnStatus.IFSelect_RetDone:
        raise KernelReadError(f"not a readable STEP file ({status.name.removeprefix('IFSelect_')})")
    if reader.NbRootsForTransfer() == 0:
        raise KernelReadError("STEP file has no shape to transfer")


def step_loss_notes(reader: Any, parsed: Fails) -> list[str]:
    """The loss note for a STEP read: ``parsed`` failures (counted before the transfer) and the
    transfer's own."""
    return _loss_notes(parsed, read_fails(reader.WS().TransferReader().LastCheckList(), reader.WS().Model()))


def one_shape(reader: Any) -> TopoDS_Shape:
    shape = reader.OneShape()
    if shape is None or shape.IsNull():
        raise KernelReadError("the file holds no geometry")
    return shape


def _loss_notes(parsed: Fails, transferred: Fails) -> list[str]:
    """One note when the checks counted failures that may touch geometry or topology (a ``$``
    where a name is required is not one), naming the first entities they are on."""
    if not parsed.count and not transferred.count:
        return []
    where = (parsed + transferred).where
    on = f" (on {', '.join(where)}{', ...' if parsed.count + transferred.count > len(where) else ''})" if where else ""
    return [
        f"the reader counted {parsed.count} failures parsing the file and {transferred.count} turning it into a "
        f"shape{on}: entities may be missing or wrong (the file is probably damaged)"
    ]


def write_bin(shape: TopoDS_Shape, path: str | os.PathLike[str]) -> None:
    """Write ``shape`` in OpenCASCADE's binary form: exact, fast, and keeps sub-shape order."""
    if not BinTools.Write_s(shape, str(path)):
        raise OSError(f"could not write {path}")


def write_step(shape: TopoDS_Shape, path: str | os.PathLike[str], fixed_time: bool = False) -> None:
    """Write ``shape`` as an AP214 STEP file in mm. Raises OSError on failure.

    ``fixed_time`` writes a constant time stamp in the header and a constant product name, so
    the same shape always gives the same bytes (the dataset generator's runs are reproducible
    to the byte, whatever the process read or wrote before).
    """
    quiet_kernel()
    Interface_Static.SetCVal_s("write.step.schema", "AP214IS")
    Interface_Static.SetCVal_s("write.step.unit", "MM")
    writer = STEPControl_Writer()
    writer.Transfer(shape, STEPControl_AsIs)
    if writer.Write(str(path)) != IFSelect_ReturnStatus.IFSelect_RetDone:
        raise OSError(f"could not write STEP file {path}")
    if fixed_time:
        data = Path(path).read_bytes()
        head, sep, rest = data.partition(b"ENDSEC;")
        head = re.sub(rb"'\d{4}-\d\d-\d\dT\d\d:\d\d:\d\d'", b"'2000-01-01T00:00:00'", head, count=1)
        # the product is named after a count of the process's STEP transfers (reads through
        # XDE included): the same shape must not be written differently for what ran before
        rest = re.sub(rb"(STEP translator [0-9.]+) \d+'", rb"\1 1'", rest)
        Path(path).write_bytes(head + sep + rest)


def write_brep(shape: TopoDS_Shape, path: str | os.PathLike[str]) -> None:
    """Write ``shape`` as an OpenCASCADE text ``.brep`` file."""
    if not BRepTools.Write_s(shape, str(path)):
        raise OSError(f"could not write {path}")
