"""How many threads the numerical libraries may use, and spin-waiting that cannot hurt.

Matching runs the learned model in NumPy, whose BLAS (OpenBLAS) is as wide as the machine by
default; training runs PyTorch, whose CPU build runs its operators on an OpenMP pool as wide
as the machine, whose idle threads spin for a while before sleeping. On a shared machine two such processes spin against
each other: measured on 2 cores (``benchmarks/speed.py``), two matches of an 859-face pair at
once took 6.5x as long each with PyTorch's defaults, and 1.1x with one thread each. So:

* the default is half the CPUs this process may use (``os.sched_getaffinity``), at least one:
  1 on 2 cores, where one thread is also within 15 % of two alone; :func:`configure` sets it
  (the command line passes ``--threads N``, ``BREPMATCH_THREADS`` or ``OMP_NUM_THREADS``, read
  once by :mod:`brepmatch.settings`), never above the CPUs allowed, and the count holds for the
  rest of the process and its forked children (spawned workers configure their own);
* OpenMP's spin is cut to a few microseconds (``GOMP_SPINCOUNT``, ``OMP_WAIT_POLICY`` left to
  the user) unless the environment says otherwise; this must happen before PyTorch is first
  imported, so :func:`configure` runs at the start of the command line and of
  :mod:`brepmatch.learning`;
* the same count goes to OpenBLAS (``OPENBLAS_NUM_THREADS`` before NumPy is imported,
  ``threadpoolctl`` after).
"""

from __future__ import annotations

import os
import sys

#: OpenMP spin iterations before an idle thread sleeps (GNU libgomp's default is 300000)
SPIN_COUNT = "10000"

#: the count :func:`configure` chose in this process (None: not configured yet)
_configured: int | None = None


def cpus() -> int:
    """CPUs this process may run on (its affinity mask; all of them where there is none)."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except (AttributeError, OSError):  # pragma: no cover - macOS, Windows
        return max(1, os.cpu_count() or 1)


def threads(requested: int | None = None) -> int:
    """The intra-op thread count: ``requested``, else the count this process was configured
    with, else half the CPUs allowed; always within 1 .. :func:`cpus`."""
    if requested is None:
        requested = _configured if _configured is not None else max(1, cpus() // 2)
    return max(1, min(int(requested), cpus()))


def configure(requested: int | None = None) -> int:
    """Apply :func:`threads`: before PyTorch and NumPy are imported through the environment they
    read (``OMP_NUM_THREADS``, ``OPENBLAS_NUM_THREADS``; ``GOMP_SPINCOUNT`` unless set), after
    them through ``torch.set_num_threads`` and ``threadpoolctl``. ``requested`` None keeps
    the count already configured (or the default). Returns the count."""
    global _configured
    n = threads(requested)
    _configured = n  # later calls in this process, and forked children, agree
    os.environ.setdefault("GOMP_SPINCOUNT", SPIN_COUNT)
    if "numpy" in sys.modules:
        # needed only when NumPy's BLAS is already loaded (else the environment does it)
        from threadpoolctl import threadpool_limits

        threadpool_limits(limits=n, user_api="blas")  # stays set: the object is not used as a context
    else:
        os.environ["OPENBLAS_NUM_THREADS"] = str(n)
    if "torch" in sys.modules:
        # only when PyTorch is already loaded: configuring must not load it
        import torch

        torch.set_num_threads(n)
    else:
        os.environ["OMP_NUM_THREADS"] = str(n)
    return n
