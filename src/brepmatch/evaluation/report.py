"""Reports of an evaluation: the paper-style table, CSV files and plots."""

from __future__ import annotations

import csv
from pathlib import Path
from typing import Any

from brepmatch.evaluation.metrics import CLASSES
from brepmatch.vocabulary import KINDS

LABELS = {
    "true_positive": "true positive",
    "true_negative": "true negative",
    "missed": "missed",
    "incorrect": "incorrect",
    "false_positive": "false positive",
}
COLOURS = {
    "true_positive": "#2e7d32",
    "true_negative": "#81c784",
    "missed": "#fbc02d",
    "incorrect": "#c62828",
    "false_positive": "#ef9a9a",
}


def _keys(pool: dict[Any, Any], subset: str) -> list[tuple[Any, ...]]:
    seen = []
    for m, t, s, _ in sorted(pool, key=lambda k: (k[0], -1 if k[1] is None else k[1])):
        if s == subset and (m, t) not in seen:
            seen.append((m, t))
    return seen


def table(pool: dict[Any, Any], subset: str = "all", methods: list[str] | None = None) -> str:
    """One block per method (and threshold): rows are classes, columns faces/edges/vertices."""
    lines = []
    order = _keys(pool, subset)
    if methods:
        order.sort(key=lambda mt: (methods.index(mt[0]) if mt[0] in methods else 99, mt[1] or 0))
    title = "all updated entities" if subset == "all" else "entities exact matching leaves unsettled"
    for method, t in order:
        name = method if t is None else f"{method} @ {t:g}"
        stats = {k: pool[(method, t, subset, k)] for k in KINDS if (method, t, subset, k) in pool}
        if not stats:
            continue
        anyk = next(iter(stats.values()))
        lines.append(f"== {name} — {title} ({anyk[1]} pairs, {anyk[2]:.3f} s/pair) ==")
        lines.append(f"{'':<22}" + "".join(f"{k:>10}" for k in KINDS))
        for c in CLASSES:
            lines.append(f"{LABELS[c]:<22}" + "".join(f"{100 * stats[k][0].rates()[c]:>9.1f}%" for k in KINDS))
        lines.append(f"{'correct (TP+TN)':<22}" + "".join(f"{100 * stats[k][0].correct():>9.1f}%" for k in KINDS))
        lines.append(f"{'wrong (inc.+FP)':<22}" + "".join(f"{100 * stats[k][0].wrong():>9.1f}%" for k in KINDS))
        lines.append(f"{'entities':<22}" + "".join(f"{stats[k][0].entities:>10}" for k in KINDS))
        lines.append("")
    return "\n".join(lines)


def write_metrics_csv(pool: dict[Any, Any], path: Path, subset: str = "all") -> None:
    """SPEC columns: method,threshold,entity,<five class rates>,pairs,entities."""
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["method", "threshold", *["entity"], *CLASSES, "pairs", "entities"])
        for (m, t, s, k), (c, pairs, _) in sorted(pool.items(), key=lambda kv: (kv[0][0], kv[0][1] or 0, kv[0][3])):
            if s != subset:
                continue
            r = c.rates()
            w.writerow([m, "" if t is None else t, k, *[f"{r[x]:.6f}" for x in CLASSES], pairs, c.entities])


def write_pairs_csv(records: list[Any], path: Path) -> None:
    """Per pair, method, threshold, subset and entity type: the class counts and time."""
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(
            ["pair", "method", "threshold", "subset", "entity", *CLASSES, "entities", "correct", "wrong", "seconds"]
        )
        for r in records:
            n = max(sum(r.counts), 1)
            w.writerow(
                [
                    r.pair,
                    r.method,
                    "" if r.threshold is None else r.threshold,
                    r.subset,
                    r.kind,
                    *r.counts,
                    sum(r.counts),
                    f"{(r.counts[0] + r.counts[1]) / n:.4f}",
                    f"{(r.counts[3] + r.counts[4]) / n:.4f}",
                    f"{r.seconds:.4f}",
                ]
            )


def plots(pool: dict[Any, Any], out: Path, subset: str = "all") -> list[Path]:
    """Stacked class bars per method (one bar per threshold) and the correct-vs-wrong trade-off."""
    # matplotlib (about 0.3 s) loads only when a picture is drawn
    import matplotlib

    matplotlib.use("Agg")
    # matplotlib (about 0.3 s) loads only when a picture is drawn
    import matplotlib.pyplot as plt

    written = []
    methods = sorted({m for m, _, s, _ in pool if s == subset})
    for method in methods:
        ts = sorted({t for m, t, s, _ in pool if m == method and s == subset}, key=lambda t: -1 if t is None else t)
        fig, axes = plt.subplots(1, 3, figsize=(12, 3.6), sharey=True)
        for ax, kind in zip(axes, KINDS):
            bottom = [0.0] * len(ts)
            for c in CLASSES:
                vals = [100 * pool[(method, t, subset, kind)][0].rates()[c] for t in ts]
                ax.bar(range(len(ts)), vals, bottom=bottom, color=COLOURS[c], label=LABELS[c])
                bottom = [b + v for b, v in zip(bottom, vals)]
            ax.set_xticks(range(len(ts)), ["—" if t is None else f"{t:g}" for t in ts])
            ax.set_title(kind)
            ax.set_xlabel("threshold")
        axes[0].set_ylabel("% of updated entities")
        axes[-1].legend(loc="lower right", fontsize=7)
        fig.suptitle(f"{method} ({'all entities' if subset == 'all' else 'entities exact leaves unsettled'})")
        fig.tight_layout()
        p = out / f"classes_{method}_{subset}.png"
        fig.savefig(p, dpi=110)
        plt.close(fig)
        written.append(p)

    fig, axes = plt.subplots(1, 3, figsize=(12, 3.8))
    colour = {m: plt.get_cmap("tab10")(k % 10) for k, m in enumerate(methods)}  # one colour per method
    for ax, kind in zip(axes, KINDS):
        for method in methods:
            ts = sorted({t for m, t, s, _ in pool if m == method and s == subset and t is not None})
            if ts:
                xs = [100 * pool[(method, t, subset, kind)][0].wrong() for t in ts]
                ys = [100 * pool[(method, t, subset, kind)][0].correct() for t in ts]
                ax.plot(xs, ys, marker=".", label=method, color=colour[method])
                for x, y, t in zip(xs, ys, ts):
                    ax.annotate(f"{t:g}", (x, y), fontsize=6, xytext=(2, 2), textcoords="offset points")
            elif (method, None, subset, kind) in pool:
                c = pool[(method, None, subset, kind)][0]
                ax.scatter([100 * c.wrong()], [100 * c.correct()], marker="s", label=method, color=colour[method])
        ax.set_title(kind)
        ax.set_xlabel("wrong (incorrect + FP), %")
        ax.set_ylabel("correct (TP + TN), %")
        ax.grid(alpha=0.3)
    axes[-1].legend(fontsize=7)
    fig.tight_layout()
    p = out / f"tradeoff_{subset}.png"
    fig.savefig(p, dpi=110)
    plt.close(fig)
    written.append(p)
    return written
