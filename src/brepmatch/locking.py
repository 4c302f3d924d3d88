"""One writer per output folder: ``generate``, ``train`` and ``evaluate --out`` hold an
exclusive lock on the folder they write, so a second run on it stops at once with one line
instead of interleaving files with the first.

The lock is ``flock`` on ``FOLDER/.brepmatch.lock``: the kernel drops it when the holder exits,
however it exits, so a crashed run never leaves a stale lock behind. The file names the holder.
"""

from __future__ import annotations

import fcntl
import os
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from brepmatch.errors import BadInputError

LOCK_NAME = ".brepmatch.lock"


@contextmanager
def output_lock(folder: str | os.PathLike[str], what: str) -> Iterator[Path]:
    """Hold the folder's lock (creating the folder) while the block runs; ``what`` names the run.
    Raises :class:`BadInputError` when another run holds it."""
    path = Path(folder)
    path.mkdir(parents=True, exist_ok=True)
    fh = open(path / LOCK_NAME, "a+")  # noqa: SIM115 - held open for the whole block
    try:
        try:
            fcntl.flock(fh, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            fh.seek(0)
            holder = fh.read().strip() or "another run"
            raise BadInputError(
                f"{holder} is writing here; wait for it to end or choose another folder", str(path)
            ) from None
        fh.seek(0)
        fh.truncate()
        fh.write(f"brepmatch {what} (pid {os.getpid()})\n")
        fh.flush()
        yield path
    finally:
        fh.close()  # closing drops the lock
