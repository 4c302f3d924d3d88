"""Patterns that end split: the patterns recognised on either part whose members are partly
matched and partly not (a member is matched when any of its faces is), with each member's
state. The consistency figures of docs/features.md.

    python benchmarks/pattern_splits.py ../shared/revisions [--method model] [--limit N]
    python benchmarks/pattern_splits.py data/patterns --split val --methods model,model-patterns

A folder of pairs is one sub-folder per pair holding ``old.step`` and ``new.step`` (the shared
revision pairs' layout): every split pattern is listed. A dataset (``pairs/ID/original.step``,
``updated.step``, ``truth.json``) is scored against its truth: a pattern ends *split against
the truth* when its members' states differ from the truth's and the result splits it; members
*paired right* are those whose faces all have their true partners; the entities the member
completion paired (``source`` ``feature``) are counted with how many have their true partner.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

from tqdm import tqdm

from brepmatch.evaluation.ablations import EVALUATED
from brepmatch.evaluation.harness import dataset_pairs
from brepmatch.loading.part import Part, load
from brepmatch.matching.feature_changes import KIND_OF, feature_changes
from brepmatch.matching.result import Matches, read_for_parts
from brepmatch.methods import match
from brepmatch.pipeline import MatchOptions, match_pair
from brepmatch.recognition import Recognised, recognise


def _states(found: Recognised, matched: set[int]) -> list[tuple[int, list[bool]]]:
    """Per pattern, its index and each member's matched state."""
    out = []
    for k, p in enumerate(found.patterns):
        members = getattr(found, p.of)
        out.append((k, [bool(set(members[m].faces) & matched) for m in p.members]))
    return out


def _matched(m: Matches) -> tuple[set[int], set[int]]:
    faces = m.faces
    return {x.original for x in faces} | {o for x in faces for o in x.merged}, {x.updated for x in faces} | {
        u for x in faces for u in x.also
    }


def revision_splits(old: Path, new: Path, method: str) -> tuple[int, list[str]]:
    """(patterns on both parts, one text line per split pattern) for one revision pair."""
    res = match_pair(old, new, MatchOptions(method=method))
    lines, total = [], 0
    for side, part, matched in zip(
        ("original", "updated"), (res.original, res.updated), _matched(res.matches), strict=True
    ):
        found = recognise(part.graph, part.features)
        total += len(found.patterns)
        for k, state in _states(found, matched):
            if len(set(state)) > 1:
                lines.append(f"  {side} pattern {k}: {found.patterns[k].kind} of {len(state)}; matched {state}")
    return total, lines


def _member_changes(
    a: Part, b: Part, m: Matches, found: tuple[Recognised, Recognised]
) -> dict[tuple[str, int], tuple[Any, ...]]:
    """Per pattern member of the original (its kind and index), what the features section says
    became of it: change, partner (kind and index) and the names of the parameters it changed."""
    rows = {(r.kind, r.original): r for r in feature_changes(a, b, m, found) if r.original is not None}
    out = {}
    for p in found[0].patterns:
        kind = KIND_OF[p.of]
        for i in p.members:
            r = rows[(kind, i)]
            out[(kind, i)] = (r.change, r.updated_kind or kind, r.updated, tuple(sorted(c[0] for c in r.changed)))
    return out


def _feature_splits(
    found: Recognised, changes: dict[tuple[str, int], tuple[Any, ...]], truth: dict[tuple[str, int], tuple[Any, ...]]
) -> int:
    """Patterns whose members the features section leaves partly paired and partly not where
    the truth's does not."""
    out = 0
    for p in found.patterns:
        kind = KIND_OF[p.of]
        got = [changes[(kind, m)][0] in ("carried", "adapted") for m in p.members]
        true = [truth[(kind, m)][0] in ("carried", "adapted") for m in p.members]
        out += len(set(got)) > 1 and got != true
    return out


def _completed(got: Matches, truth: Matches) -> tuple[int, int]:
    """(entities the member completion paired, of them with a partner the truth gives them)."""
    made = right = 0
    for kind in ("faces", "edges", "vertices"):
        true = {m.original: {m.updated, *m.also} for m in truth.of(kind)}
        for m in got.of(kind):
            if m.source == "feature":
                made += 1
                right += m.updated in true.get(m.original, set())
    return made, right


def dataset_scores(pair: Path, methods: list[str]) -> dict[str, tuple[int, ...]]:
    """Per method: (patterns on the original, split against the truth, members, members paired
    right, members whose change the features section gives as the truth's, patterns the
    features section splits against the truth, entities completed through features, of them
    right)."""
    a, b = load(pair / "original.step", isolate=False, workers=1), load(pair / "updated.step", isolate=False, workers=1)
    truth, _, _ = read_for_parts(pair / "truth.json", a, b)
    found = recognise(a.graph, a.features)
    both = (found, recognise(b.graph, b.features))
    true_state = dict(_states(found, _matched(truth)[0]))
    true_map = truth.mapping("faces")
    true_changes = _member_changes(a, b, truth, both)
    out = {}
    for method in methods:
        got = match(a, b, method, threshold=0.7, matcher=EVALUATED[method])
        state, mp = dict(_states(found, _matched(got)[0])), got.mapping("faces")
        split = sum(1 for k, s in state.items() if len(set(s)) > 1 and s != true_state[k])
        if VERBOSE:
            for k, st in state.items():
                if len(set(st)) > 1 and st != true_state[k]:
                    p = found.patterns[k]
                    print(
                        f"  {pair.name} {method} pattern {k} ({p.kind} of {p.of}): matched {st}, truth {true_state[k]}",
                        file=sys.stderr,
                    )
        right = members = 0
        for p in found.patterns:
            for m in p.members:
                faces = getattr(found, p.of)[m].faces
                members += 1
                right += all(mp.get(f) == true_map.get(f) for f in faces)
        changes = _member_changes(a, b, got, both)
        said = sum(changes[k] == v for k, v in true_changes.items())
        if said < len(true_changes) and VERBOSE:
            for k, v in true_changes.items():
                if changes[k] != v:
                    print(f"  {pair.name} {method} {k}: truth {v}, got {changes[k]}", file=sys.stderr)
        apart = _feature_splits(found, changes, true_changes)
        out[method] = (len(found.patterns), split, members, right, said, apart, *_completed(got, truth))
    return out


VERBOSE = False


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("root", type=Path, help="a folder of revision pairs (old.step, new.step), or a dataset")
    ap.add_argument("--method", default="model", help="revision pairs: the method")
    ap.add_argument("--methods", default="model,model-patterns", help="a dataset: the methods compared")
    ap.add_argument("--split", default="val", help="a dataset: the split")
    ap.add_argument("--limit", type=int, default=None)
    ap.add_argument("--verbose", action="store_true", help="a dataset: list each member whose change differs")
    args = ap.parse_args()
    global VERBOSE
    VERBOSE = args.verbose
    if (args.root / "pairs").is_dir():
        methods = args.methods.split(",")
        pairs = dataset_pairs(str(args.root), args.split)[: args.limit]
        sums = {m: [0] * 8 for m in methods}
        for d in tqdm(pairs, desc="pairs", file=sys.stderr):
            for m, row in dataset_scores(d, methods).items():
                sums[m] = [x + y for x, y in zip(sums[m], row, strict=True)]
        for m, (n, split, members, right, said, apart, made, made_right) in sums.items():
            print(
                f"{m}: {len(pairs)} pairs, {n} patterns, {split} split against the truth; "
                f"{right}/{members} members paired right ({100 * right / max(members, 1):.1f} %); "
                f"{said}/{members} members' changes as the truth's ({100 * said / max(members, 1):.1f} %); "
                f"{apart} patterns the features section splits against the truth; "
                f"{made_right}/{made} entities completed through features with their true partner"
            )
        return 0
    pairs = sorted(d for d in args.root.iterdir() if (d / "old.step").exists() and (d / "new.step").exists())
    pairs = pairs[: args.limit] if args.limit else pairs
    total = split = 0
    for d in tqdm(pairs, desc="pairs", file=sys.stderr):
        n, lines = revision_splits(d / "old.step", d / "new.step", args.method)
        total += n
        split += len(lines)
        print(f"{d.name}: {n} pattern(s), {len(lines)} split")
        for line in lines:
            print(line)
    print(f"{len(pairs)} pairs, {total} patterns on the two sides, {split} split between matched and unmatched")
    return 0


if __name__ == "__main__":
    sys.exit(main())
