"""The worst-pair gallery of ``evaluate --out``: renders of the pairs where a method made the
most wrong face labels (incorrect + false positive), so a person can see what went wrong."""

from __future__ import annotations

from pathlib import Path

from brepmatch.evaluation.ablations import EVALUATED
from brepmatch.evaluation.harness import Record
from brepmatch.loading.part import load
from brepmatch.methods import match
from brepmatch.viewing.render import render


def worst_pairs(records: list[Record], method: str, threshold: float | None, count: int) -> list[tuple[str, int]]:
    """(pair, wrong face labels) of the ``count`` worst pairs for one method and threshold."""
    wrong: dict[str, int] = {}
    for r in records:
        if r.method == method and r.threshold == threshold and r.subset == "all" and r.kind == "faces":
            wrong[r.pair] = wrong.get(r.pair, 0) + r.counts[3] + r.counts[4]
    ranked = sorted(wrong.items(), key=lambda x: (-x[1], x[0]))
    return [(p, w) for p, w in ranked[:count] if w > 0]


def render_worst(
    dataset: str, records: list[Record], method: str, threshold: float | None, out: Path, count: int = 3
) -> list[Path]:
    """Render the worst pairs of ``method`` into ``out/worst`` (one PNG per pair)."""

    written = []
    for pair, wrong in worst_pairs(records, method, threshold, count):
        d = Path(dataset) / "pairs" / pair
        a, b = load(d / "original.step"), load(d / "updated.step")
        m = match(a, b, method, threshold=threshold, matcher=EVALUATED[method])  # ablations too
        tag = f"{method}" + (f"@{threshold:g}" if threshold is not None else "")
        path = out / "worst" / f"{pair}-{tag}.png"
        written.append(render(a, b, m, path, title=f"{pair}: {tag}, {wrong} wrong face labels"))
    return written
