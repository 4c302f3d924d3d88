"""What a dataset's truth calls "the same" edge and vertex, read from exact matching and the
truth's own face pairs (a diagnosis: it reads the truth; no model runs).

* Exact matching's labels, correct / wrong % per type as ``evaluate`` scores them: on the
  released pairs its wrong labels are entities the tracking renamed though they did not move, a
  floor under the wrong share of any method that keeps exact matches.
* Exact edge matches by whether their faces agree (both faces of the original edge are the true
  partners of the updated edge's faces) and whether the truth pairs the two edges: an edge that
  stays in place while one of its faces is another face is the same edge in one truth and a
  new one in another.
* Vertices by their faces: an updated vertex whose faces are the true partners of exactly one
  original vertex's faces (all of them, no other), and whether the truth pairs the two.
* How far the truth of one type follows from the truth of the types below it, scored as
  ``evaluate`` scores a method: edges = exact matching's edges plus the edge closure
  (``matching.closure.edge_closure``) on the truth's own faces; vertices = exact matching's
  vertices plus the vertex closure (``vertex_closure``) on the truth's own faces and edges. A
  method that derives edges from faces and vertices from edges cannot do better than this
  with perfect faces (edges) or perfect faces and edges (vertices), unless it breaks those rules.

    python benchmarks/truth_semantics.py data/xt-onshape:all data/complete:val [--limit N]
"""

from __future__ import annotations

import argparse
from collections import Counter, defaultdict

from brepmatch.evaluation.harness import dataset_pairs
from brepmatch.evaluation.metrics import Counts, classify
from brepmatch.loading.part import Part, load
from brepmatch.matching.closure import edge_closure, vertex_closure
from brepmatch.matching.exact import exact_match
from brepmatch.matching.result import Match, Matches, read_json
from brepmatch.vocabulary import KINDS


def _partners(truth: Matches, kind: str, split: dict) -> dict[int, set[int]]:
    """Original -> the updated entities the truth pairs it with (main and ``also``); a piece of
    a split original counts as its first piece."""
    out: dict[int, set[int]] = defaultdict(set)
    for m in truth.of(kind):
        out[m.original] |= {m.updated, *m.also}
    for piece, first in split.get(kind, ()):
        out[int(piece)] = out[int(first)]
    return out


def edge_rows(orig: Part, upd: Part, truth: Matches, exact: Matches, split: dict, skip: set[int]) -> Counter:
    """Exact edge matches by (faces agree, truth pairs them)."""
    faces = _partners(truth, "faces", split)
    edges = _partners(truth, "edges", split)
    fa, fb = orig.graph.edge_faces(), upd.graph.edge_faces()
    out: Counter = Counter()
    for m in exact.edges:
        if m.updated in skip:
            continue
        mine = {int(g) for g in fb[m.updated] if g >= 0}
        agree = all(faces.get(int(f), set()) & mine for f in fa[m.original] if f >= 0)
        out[("faces agree" if agree else "a face differs", m.updated in edges.get(m.original, set()))] += 1
    return out


def _vertex_faces(part: Part) -> dict[int, frozenset[int]]:
    ef = part.graph.edge_faces()
    out: dict[int, set[int]] = defaultdict(set)
    for v, e in part.graph.vertex_edges().tolist():
        out[v] |= {int(f) for f in ef[e] if f >= 0}
    return {v: frozenset(s) for v, s in out.items()}


def vertex_rows(orig: Part, upd: Part, truth: Matches, skip: set[int]) -> Counter:
    """Updated vertices by what the face-set rule says (one original, several, none) and the truth."""
    partner = {m.original: m.updated for m in truth.faces}
    by_image: dict[frozenset[int], list[int]] = defaultdict(list)
    for v, fs in _vertex_faces(orig).items():
        if all(f in partner for f in fs):
            by_image[frozenset(partner[f] for f in fs)].append(v)
    true = {m.updated: m.original for m in truth.vertices}
    out: Counter = Counter()
    for w, fs in _vertex_faces(upd).items():
        if w in skip:
            continue
        found = by_image.get(fs, [])
        rule = "one" if len(found) == 1 else "several" if found else "none"
        verdict = "-" if rule != "one" else "truth agrees" if true.get(w) == found[0] else "truth differs"
        out[(rule, "paired" if w in true else "new", verdict)] += 1
    return out


def from_below(orig: Part, upd: Part, truth: Matches, exact: Matches) -> Matches:
    """Edges from the truth's faces and vertices from the truth's faces and edges (module)."""
    on_faces = Matches(faces=list(truth.faces), edges=list(exact.edges))
    edges = on_faces.edges + [Match(a, b, s, "closure") for a, b, s in edge_closure(orig, upd, on_faces)]
    on_edges = Matches(faces=list(truth.faces), edges=list(truth.edges), vertices=list(exact.vertices))
    vertices = on_edges.vertices + [Match(a, b, s, "closure") for a, b, s in vertex_closure(orig, upd, on_edges)]
    return Matches(faces=list(truth.faces), edges=edges, vertices=vertices)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("datasets", nargs="+", help="DATASET:SPLIT")
    ap.add_argument("--limit", type=int, default=None)
    args = ap.parse_args()
    for spec in args.datasets:
        ds, _, split = spec.partition(":")
        counts = {k: Counts() for k in KINDS}
        edges: Counter = Counter()
        vertices: Counter = Counter()
        below = {k: Counts() for k in KINDS}
        for d in dataset_pairs(ds, split or "all")[: args.limit]:
            orig, upd = load(d / "original.step", isolate=False), load(d / "updated.step", isolate=False)
            truth, raw = read_json(d / "truth.json", counts=(orig.counts(), upd.counts()))
            exact = exact_match(orig, upd)
            kw = dict(unlabelled=raw.get("unlabelled"), split_original=raw.get("split_original"))
            c = classify(exact, truth, upd.counts(), **kw)
            counts = {k: counts[k] + c[k] for k in KINDS}
            c = classify(from_below(orig, upd, truth, exact), truth, upd.counts(), **kw)
            below = {k: below[k] + c[k] for k in KINDS}
            skip = {k: set((raw.get("unlabelled") or {}).get("updated", {}).get(k, ())) for k in KINDS}
            edges += edge_rows(orig, upd, truth, exact, raw.get("split_original") or {}, skip["edges"])
            vertices += vertex_rows(orig, upd, truth, skip["vertices"])
        print(f"\n{spec}: exact matching, correct / wrong %")
        print("  " + "  ".join(f"{k} {100 * counts[k].correct():.2f} / {100 * counts[k].wrong():.2f}" for k in KINDS))
        print("  from the truth's types below (edges on its faces, vertices on its faces and edges):")
        print("  " + "  ".join(f"{k} {100 * below[k].correct():.2f} / {100 * below[k].wrong():.2f}" for k in KINDS[1:]))
        print("  exact edge matches: faces / truth pairs them: count")
        for (faces, same), n in sorted(edges.items()):
            print(f"    {faces:<15} {'yes' if same else 'no':<4} {n:>6}")
        print("  updated vertices: face-set rule finds / truth has a partner / verdict: count")
        for (rule, paired, verdict), n in sorted(vertices.items()):
            print(f"    {rule:<8} {paired:<7} {verdict:<14} {n:>6}")


if __name__ == "__main__":
    main()
