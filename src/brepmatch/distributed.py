"""Work spread over processes or machines with Dask distributed.

``--cluster tcp://scheduler:8786`` sends the work to a running Dask cluster; ``--workers N``
(N > 1) without it starts a local one (N single-threaded worker processes); otherwise the
work runs in this process. The results are the same whichever way they ran: every job is a
pure function of its arguments (the generator seeds each part by its key), and results are
collected in job order.

Workers must see the same files at the same paths (the dataset, the corpus, the output
folder: a shared file system on a real cluster), and run as non-daemonic processes, since each
job reads CAD files in a child process (``dask worker`` with
``DASK_DISTRIBUTED__WORKER__DAEMON=False``; the local cluster is set up so).
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Iterator
from contextlib import contextmanager
from typing import Any

from brepmatch.errors import BadInputError
from brepmatch.extras import need


@contextmanager
def dask_client(cluster: str | None, workers: int) -> Iterator[Any]:
    """A Dask ``Client`` for ``cluster`` (an address), or for a local cluster of ``workers``
    processes when ``workers`` > 1, or None (run in this process)."""
    if not cluster and workers <= 1:
        yield None
        return
    need("cluster", "spreading work (--workers above 1, --cluster)")
    # Dask loads only when work is spread (--workers > 1 or --cluster)
    import dask
    from distributed import Client, LocalCluster

    if cluster:
        try:
            client = Client(cluster, timeout=30)
        except OSError as exc:
            raise BadInputError(f"no Dask scheduler answers at {cluster} ({exc})") from None
        try:
            yield client
        finally:
            client.close()
        return
    # workers log only CRITICAL: on a starved machine a worker's missed heartbeat is logged as an
    # ERROR with a traceback though the run goes on; a task that fails still raises in the client
    with dask.config.set({"distributed.worker.daemon": False, "distributed.admin.tick.limit": "60s"}):
        with (
            LocalCluster(
                n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None, silence_logs=50
            ) as local,
            Client(local) as client,
        ):
            yield client


def run_ordered(
    client: Any, fn: Callable[[Any], Any], jobs: Iterable[Any], on_done: Callable[[], None] | None = None
) -> list[Any]:
    """``[fn(job) for job in jobs]``, on the Dask ``client`` when given; ``on_done`` is called
    as each job finishes (a progress bar), the results are in job order."""
    jobs = list(jobs)
    if client is None:
        out = []
        for job in jobs:
            out.append(fn(job))
            if on_done:
                on_done()
        return out
    # Dask loads only when work is spread (--workers > 1 or --cluster)
    from distributed import as_completed

    futures = client.map(fn, jobs, pure=False)
    for _ in as_completed(futures):
        if on_done:
            on_done()
    return client.gather(futures)
