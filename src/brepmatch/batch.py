"""Many pairs in one run: ``brepmatch match --pairs pairs.csv -o DIR``.

``pairs.csv`` has a header row and the columns ``original``, ``updated`` and, optionally,
``name`` (the output file's stem; default: the row number, from 1). Relative paths are taken
from the CSV file's folder. Each pair's matches file goes to ``DIR/NAME.json``; a pair that
cannot be matched (a damaged file, say) is listed in ``DIR/errors.csv`` with its one-line
reason, and the others carry on. In one process the model is loaded once; ``workers`` > 1 or a
Dask ``cluster`` spread the pairs (:mod:`brepmatch.distributed`), with the same files.
``DIR/index.html`` lists every pair: its counts by change class, its largest changes, its
failure; ``report --pairs`` also writes each pair's change report (``DIR/NAME.html``).
"""

from __future__ import annotations

import csv
import re
from dataclasses import dataclass, replace
from pathlib import Path

from tqdm import tqdm

from brepmatch.distributed import dask_client, run_ordered
from brepmatch.errors import BadInputError
from brepmatch.matching.result import write_bytes_atomic
from brepmatch.methods import use_weights
from brepmatch.pipeline import MatchOptions, match_pair
from brepmatch.reporting.changes import difference
from brepmatch.reporting.html import report_html, thumbnail
from brepmatch.reporting.index import PairRow, index_html, pair_row
from brepmatch.threads import configure


@dataclass(frozen=True)
class PairJob:
    """One row of the CSV as a worker runs it: its name, both paths, the matches file to write,
    the options, and the weights files of the learned matcher and the contrastive baseline
    (None: the shipped ones)."""

    name: str
    original: str
    updated: str
    out: str
    options: MatchOptions
    weights: tuple[str | None, str | None] = (None, None)
    #: also write the pair's HTML change report (NAME.html) beside its matches file
    report: bool = False


def read_pairs(path: str) -> list[tuple[str, str, str]]:
    """(name, original, updated) per row; BadInputError for a file that is not such a CSV."""
    p = Path(path)
    try:
        with open(p, newline="") as fh:
            rows = list(csv.DictReader(fh))
    except FileNotFoundError:
        raise BadInputError("no such file", path) from None
    except (OSError, UnicodeDecodeError, csv.Error) as exc:
        raise BadInputError(f"not a CSV file ({exc})", path) from None
    if not rows or not {"original", "updated"} <= set(rows[0]):
        raise BadInputError("expected a header row with the columns original,updated[,name]", path)
    out, seen = [], set()
    for k, row in enumerate(rows, 1):
        name = (row.get("name") or str(k)).strip()
        if not re.fullmatch(r"[A-Za-z0-9._-]+", name) or name in seen:
            raise BadInputError(f"row {k}: name {name!r} is not a unique file name ([A-Za-z0-9._-])", path)
        seen.add(name)
        here = lambda s: str((p.parent / s.strip()) if not Path(s.strip()).is_absolute() else Path(s.strip()))  # noqa: E731
        out.append((name, here(row["original"] or ""), here(row["updated"] or "")))
    return out


def _one(job: PairJob) -> PairRow:
    """Match one pair and write its files; its index row (with the one-line reason when it
    could not be matched)."""

    configure(1)
    use_weights(*job.weights)
    try:
        got = match_pair(job.original, job.updated, job.options, output=job.out)
        diff = difference(got.original, got.updated, got.matches, got.document.get("features"))
        links: tuple[str, ...] = (Path(job.out).name,)
        thumb = None
        if job.report:
            page = Path(job.out).with_suffix(".html")
            title = f"{job.name}: original {Path(job.original).name} | updated {Path(job.updated).name}"
            text, drawing = report_html(got.original, got.updated, got.matches, diff, title, matches_path=job.out)
            write_bytes_atomic(text.encode(), page)
            links, thumb = (page.name, *links), thumbnail(drawing)
    except BadInputError as exc:
        return PairRow(job.name, job.original, job.updated, {}, (), (), failure=str(exc))
    return pair_row(job.name, diff, links, thumb)


def match_pairs(
    pairs_csv: str,
    out_dir: str,
    options: MatchOptions = MatchOptions(),
    workers: int = 1,
    cluster: str | None = None,
    progress: bool = True,
    weights: tuple[str | None, str | None] = (None, None),
    report: bool = False,
) -> dict[str, str]:
    """Match every pair of ``pairs_csv`` into ``out_dir`` with ``options`` (each pair through
    :func:`~brepmatch.pipeline.match_pair`); returns name -> reason for the pairs that failed
    (also written to ``errors.csv``). ``weights``: the weights files of the learned matcher and the
    contrastive baseline for every worker (None: the shipped ones). ``index.html`` lists every
    pair (:mod:`brepmatch.reporting.index`); ``report``: each pair's change report too, as
    ``NAME.html``, with a thumbnail on the index."""

    rows = read_pairs(pairs_csv)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    one = replace(options, workers=1)  # the pairs run side by side: each in one process
    jobs = [PairJob(n, a, b, str(out / f"{n}.json"), one, weights, report) for n, a, b in rows]
    bar = tqdm(total=len(jobs), unit="pair", disable=not progress, desc="match")
    with dask_client(cluster, workers) as client:
        done = run_ordered(client, _one, jobs, lambda: bar.update(1))
    bar.close()
    failed = {row.name: row.failure for row in done if row.failure is not None}
    title = f"{'reports' if report else 'matches'} of {Path(pairs_csv).name}"
    write_bytes_atomic(index_html(done, title).encode(), out / "index.html")
    lines = ["name,reason"] + [f'{n},"{r.replace(chr(34), chr(39))}"' for n, r in failed.items()]
    write_bytes_atomic(("\n".join(lines) + "\n").encode(), out / "errors.csv")
    return failed
