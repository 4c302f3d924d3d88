"""The work a service request does, run in a worker process that loaded the model once.

Every function takes and returns plain data (paths, numbers, JSON-ready dicts), so it crosses
the process boundary; bad input comes back as ``("bad", message)`` rather than an exception
type the parent would have to unpickle.
"""

from __future__ import annotations

import os
from typing import Any

Outcome = tuple[str, Any]  # ("ok", result) or ("bad", one-line message)


def warm(threads: int) -> None:
    """Worker start: one thread count for PyTorch, and the shipped model in memory."""
    # imported in the worker process that runs the job: the service's parent stays light
    from brepmatch.threads import configure

    configure(threads)
    # imported in the worker process that runs the job: the service's parent stays light
    from brepmatch.methods import loaded_model

    loaded_model("model")


def _guarded(fn, *args) -> Outcome:
    # imported in the worker process that runs the job: the service's parent stays light
    from brepmatch.errors import BadInputError

    try:
        return "ok", fn(*args)
    except BadInputError as exc:
        return "bad", str(exc)


def match_job(original: str, updated: str, method: str, threshold: float | None, align: bool) -> Outcome:
    """The matches file (version 2) for two files."""

    def run() -> dict:
        # imported in the worker process that runs the job: the service's parent stays light
        from brepmatch.loading.part import load

        # imported in the worker process that runs the job: the service's parent stays light
        from brepmatch.methods import match
        from brepmatch.matching.result import to_json

        a, b = load(original), load(updated)
        return to_json(match(a, b, method, threshold=threshold, align=align), a, b)

    return _guarded(run)


def inspect_job(path: str) -> Outcome:
    """``inspect --json`` of one file."""

    def run() -> dict:
        # imported in the worker process that runs the job: the service's parent stays light
        from brepmatch.loading.part import load

        return load(path).describe()

    return _guarded(run)


def transfer_job(original: str, updated: str, refs: list | None, out: str | None, method: str) -> Outcome:
    """Answers for ``refs`` and/or the updated part written to ``out`` with attributes carried."""

    def run() -> dict:
        # imported in the worker process that runs the job: the service's parent stays light
        from brepmatch.loading.part import load

        # imported in the worker process that runs the job: the service's parent stays light
        from brepmatch.methods import match
        from brepmatch.transfer.refs import check_refs, resolve
        from brepmatch.transfer.write import write_transferred

        a, b = load(original), load(updated)
        if refs is not None:
            check_refs(refs, a)
        m = match(a, b, method)
        result: dict = {"method": method}
        if refs is not None:
            result["answers"] = [x.to_json() for x in resolve(refs, a, b, m)]
        if out:
            result["carried"] = write_transferred(a, b, m, out).carried
            result["size"] = os.path.getsize(out)
        return result

    return _guarded(run)
