"""Write the updated part as STEP with the original's attributes carried onto it."""

from __future__ import annotations

import os
import tempfile
from dataclasses import dataclass
from pathlib import Path

from brepmatch.kernel.xde import write_step_with_attributes
from brepmatch.matching.result import Matches
from brepmatch.transfer.attributes import carried


@dataclass(frozen=True)
class Transferred:
    """What :func:`write_transferred` wrote: where, and how many entities of each type took
    the original's attributes."""

    path: str
    carried: dict[str, int]


def write_brep_atomic(shape, path: str | os.PathLike[str]) -> None:
    """Write ``shape`` as OpenCASCADE BREP (exact; the same element order when read back)."""
    from brepmatch.kernel.io import write_brep

    _atomic(path, ".brep", lambda tmp: write_brep(shape, tmp))


def _atomic(path: str | os.PathLike[str], suffix: str, write) -> None:
    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{p.name}.", suffix=suffix, dir=p.parent)
    os.close(fd)
    try:
        write(tmp)
        os.chmod(tmp, 0o666 & ~_umask())
        os.replace(tmp, p)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def write_transferred(original, updated, matches: Matches, path: str | os.PathLike[str]) -> Transferred:
    """Write ``updated`` (as its file places it) to ``path`` as AP214 STEP, its solids, faces,
    edges and vertices named, coloured and layered as :func:`~brepmatch.transfer.attributes.carried`
    says. Atomic: ``path`` keeps its old content unless the whole file was written."""
    attrs, counts = carried(original, updated, matches)
    _atomic(path, ".step", lambda tmp: write_step_with_attributes(updated.shape, attrs, tmp))
    return Transferred(str(path), counts)


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask
