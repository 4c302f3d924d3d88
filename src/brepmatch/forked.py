"""Run ``fn(0) .. fn(n-1)`` in forked worker processes: each worker inherits ``fn`` and what it
reads (kernel shapes, loaded parts, model weights) from the parent's memory, so nothing but the
results crosses a pipe. Used where work splits into independent pieces that take seconds each
(the kernel pass body by body, body pairs matched one by one)."""

from __future__ import annotations

import multiprocessing as mp
from collections.abc import Callable
from typing import TypeVar, cast

T = TypeVar("T")

#: the function the workers run (set just before the pool forks, inherited by it)
_FN: Callable[[int], object] | None = None


def _call(i: int) -> object:
    assert _FN is not None
    return _FN(i)


def fork_map(fn: Callable[[int], T], n: int, workers: int) -> list[T]:
    """``[fn(i) for i in range(n)]``, in ``min(workers, n)`` forked processes when that is more
    than one (and the platform forks), in this process otherwise; results in order, the same
    either way. ``fn``'s results must pickle."""
    global _FN
    if workers <= 1 or n <= 1 or "fork" not in mp.get_all_start_methods() or _FN is not None:
        return [fn(i) for i in range(n)]
    _FN = fn
    try:
        with mp.get_context("fork").Pool(min(workers, n)) as pool:
            return cast(list[T], pool.map(_call, range(n), chunksize=1))
    finally:
        _FN = None
