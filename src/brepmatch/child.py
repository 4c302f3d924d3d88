"""Run a function in a forked child process with a time limit, so that a kernel crash or hang
becomes a result the caller can report instead of a dead or stuck brepmatch."""

from __future__ import annotations

import faulthandler
import multiprocessing as mp
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any


@dataclass
class ChildResult:
    value: Any  # what the function returned, None if it produced nothing
    done: bool  # the function returned (or raised) and its value came back
    timed_out: bool  # killed at the time limit
    exitcode: int | None  # the child's exit code (negative: killed by that signal)
    beside: Any = None  # what ``meanwhile`` returned, computed here while the child ran


def call_in_child(
    fn: Callable[..., Any],
    *args: Any,
    timeout: float,
    daemon: bool = True,
    meanwhile: Callable[[], Any] | None = None,
) -> ChildResult:
    """``fn(*args)`` in a forked child (spawned where fork is missing); exceptions in the child
    are the function's business: let it return what should be reported. ``daemon=False`` lets
    the child start children of its own (the generator's part workers read files in children).
    ``meanwhile()``, when given, runs in this process while the child works (safe work only: it
    is not isolated); its value is ``beside``. ``timeout`` (seconds) counts from the start."""
    ctx = mp.get_context("fork" if "fork" in mp.get_all_start_methods() else "spawn")
    parent, child = ctx.Pipe(duplex=False)
    proc = ctx.Process(target=_run, args=(fn, args, child), daemon=daemon)  # type: ignore[attr-defined]
    t0 = time.monotonic()
    proc.start()
    child.close()
    try:
        beside = meanwhile() if meanwhile is not None else None
    except BaseException:
        proc.kill()  # no child left behind
        proc.join()
        raise
    value, done = None, False
    if parent.poll(max(0.0, timeout - (time.monotonic() - t0))):
        try:
            value, done = parent.recv(), True
        except EOFError:
            pass
    proc.join(5.0 if done else 0.1)
    timed_out = False
    if proc.is_alive():
        proc.kill()
        proc.join()
        timed_out = not done
    return ChildResult(value, done, timed_out, proc.exitcode, beside)


def _run(fn: Callable[..., Any], args: tuple[Any, ...], conn: Any) -> None:

    faulthandler.disable()  # a crash is reported by the parent, in one line
    try:
        conn.send(fn(*args))
    finally:
        conn.close()
