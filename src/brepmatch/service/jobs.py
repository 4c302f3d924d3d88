"""The work a service request does, run in a worker process that loaded the model once.

Every function takes and returns plain data (paths, numbers, JSON-ready dicts), so it crosses
the process boundary; bad input comes back as ``("bad", message)`` rather than an exception
type the parent would have to unpickle.
"""

from __future__ import annotations

import os
from collections.abc import Callable
from typing import Any

from brepmatch.settings import ReadLimits

Outcome = tuple[str, Any]  # ("ok", result) or ("bad", one-line message)


def warm(threads: int, weights: tuple[str | None, str | None] = (None, None)) -> None:
    """Worker start: one thread count, the weights files chosen (None: the shipped ones), and
    the learned matcher in memory."""
    # imported in the worker process that runs the job: the service's parent stays light
    from brepmatch.threads import configure

    configure(threads)
    # imported in the worker process that runs the job: the service's parent stays light
    from brepmatch.methods import loaded_model, use_weights

    use_weights(*weights)
    loaded_model("model")


def _guarded(fn: Callable[..., Any], *args: Any) -> Outcome:
    # imported in the worker process that runs the job: the service's parent stays light
    from brepmatch.errors import BadInputError

    try:
        return "ok", fn(*args)
    except BadInputError as exc:
        return "bad", str(exc)


def match_job(
    original: str,
    updated: str,
    method: str,
    threshold: float | None,
    align: bool,
    limits: ReadLimits,
    names: tuple[str | None, str | None],
) -> Outcome:
    """The matches file for two files (:func:`~brepmatch.pipeline.match_pair`), each part
    called by ``names`` where the client named an upload."""

    def run() -> dict[Any, Any]:
        # imported in the worker process that runs the job: the service's parent stays light
        from brepmatch.pipeline import MatchOptions, match_pair

        options = MatchOptions(method=method, threshold=threshold, align=align, limits=limits, workers=1)
        return match_pair(original, updated, options, names=names).document

    return _guarded(run)


def inspect_job(path: str, limits: ReadLimits, name: str | None) -> Outcome:
    """``inspect --json`` of one file."""

    def run() -> dict[Any, Any]:
        # imported in the worker process that runs the job: the service's parent stays light
        from brepmatch.loading.part import describe_file

        described = describe_file(path, limits=limits)
        if name is not None:
            described["path"] = name
        return described

    return _guarded(run)


def transfer_job(
    original: str,
    updated: str,
    refs: list[Any] | None,
    out: str | None,
    method: str,
    limits: ReadLimits,
    names: tuple[str | None, str | None],
) -> Outcome:
    """Answers for ``refs`` (the CLI's ``--refs`` answers file) and/or the updated part written
    to ``out`` with attributes carried."""

    def run() -> dict[Any, Any]:
        # imported in the worker process that runs the job: the service's parent stays light
        from brepmatch.loading.part import load
        from brepmatch.pipeline import MatchOptions, match_pair
        from brepmatch.transfer.refs import answers_document, check_refs, resolve
        from brepmatch.transfer.write import write_transferred

        a, b = load(original, limits=limits), load(updated, limits=limits)
        if refs is not None:
            check_refs(refs, a)  # a bad reference is refused before the matching work
        m = match_pair(a, b, MatchOptions(method=method, limits=limits, workers=1)).matches
        result: dict[Any, Any] = {"method": method}
        if refs is not None:
            result = answers_document(resolve(refs, a, b, m), a, b, m.method)
            for side, name in zip(("original", "updated"), names):
                result[side]["path"] = name or result[side]["path"]
        if out:
            result["carried"] = write_transferred(a, b, m, out).carried
            result["size"] = os.path.getsize(out)
        return result

    return _guarded(run)
