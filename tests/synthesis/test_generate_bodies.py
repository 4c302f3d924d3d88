"""Multi-body pairs composed from a single-body dataset: both encodings, every body traced, the
truth consistent with the files, and the default matcher pairs every body right on them."""

from __future__ import annotations

import json

import numpy as np
import pytest

from brepmatch.cli.main import main
from brepmatch.evaluation.bodies import score_bodies
from brepmatch.features import layout
from brepmatch.loading.part import load
from brepmatch.matching.result import read_for_parts
from brepmatch.methods import match
from brepmatch.vocabulary import KINDS


@pytest.fixture(scope="module")
def composed(tmp_path_factory):
    root = tmp_path_factory.mktemp("bodies")
    single = root / "single"
    args = ["generate", "--procedural", "9", "--out", str(single), "--variations", "1-1", "--seed", "3"]
    assert main([*args, "--workers", "1", "--quiet"]) == 0
    out = root / "multi"
    assert (
        main(
            ["generate-bodies", "--from", str(single), "--split", "train", "--out", str(out), "--pairs", "2", "--quiet"]
        )
        == 0
    )
    return out


@pytest.mark.parametrize("encoding", ["assembly", "multisolid"])
def test_every_body_is_traced_and_paired_right(composed, encoding):
    pairs = sorted((composed / encoding / "pairs").iterdir())
    assert [p.name for p in pairs] == json.loads((composed / encoding / "splits.json").read_text())["train"]
    assert len(pairs) == 2
    for pair in pairs:
        a, b = load(pair / "original.step"), load(pair / "updated.step")
        truth, raw, _ = read_for_parts(pair / "truth.json", a, b)  # indices fit both files
        rows = raw["body_truth"]
        assert {r["role"] for r in rows} >= {"edited", "unchanged", "moved"}
        assert [r["original"] for r in rows if r["original"] is not None] == list(range(len(a.bodies)))
        assert [r["updated"] for r in rows if r["updated"] is not None] == list(range(len(b.bodies)))
        if encoding == "assembly":
            assert all(body.instance for body in a.bodies + b.bodies)
        # an unchanged body's truth is every entity to itself, in the files' indices
        same = next(r for r in rows if r["role"] == "unchanged")
        faces = {m.original: m.updated for m in truth.faces}
        mine, theirs = a.bodies[same["original"]].faces, b.bodies[same["updated"]].faces
        assert [faces[int(i)] for i in mine] == [int(j) for j in theirs]
        found = match(a, b)
        score = score_bodies(found.bodies, rows, pair.name)
        assert score.wrong == [] and score.incorrect == score.fp == score.missed == 0
        for kind in KINDS:  # what the moved body holds is all matched, to the right partners
            moved = next(r for r in rows if r["role"] == "moved")
            want = {m.original: m.updated for m in truth.of(kind)}
            held = set(a.bodies[moved["original"]].of(kind).tolist())
            got = {m.original: m.updated for m in found.of(kind) if m.original in held}
            assert got == {i: want[i] for i in held}


def test_edited_moved_bodies_are_edited_and_moved_and_paired_right(composed):
    """``--edited-moved`` gives every pair a body both edited and moved out of the row, its
    truth traced like an edited body's. The default matcher never pairs it wrongly: with its
    edited self, or (these procedural plates are symmetric, so their own motion is ambiguous)
    not at all."""
    single, out = composed.parent / "single", composed.parent / "multi-em"
    args = ["generate-bodies", "--from", str(single), "--split", "train", "--out", str(out), "--pairs", "2"]
    assert main([*args, "--edited-moved", "--quiet"]) == 0
    pairs = sorted((out / "multisolid" / "pairs").iterdir())
    assert pairs
    for pair in pairs:
        a, b = load(pair / "original.step"), load(pair / "updated.step")
        truth, raw, _ = read_for_parts(pair / "truth.json", a, b)
        rows = raw["body_truth"]
        em = next(r for r in rows if r["role"] == "edited-moved")
        i, j = em["original"], em["updated"]
        centroid = layout.FACE["centroid"]
        here = a.features.face[a.bodies[i].faces][:, centroid].mean(axis=0)
        there = b.features.face[b.bodies[j].faces][:, centroid].mean(axis=0)
        assert np.linalg.norm(there - here) > 0.5 * a.size() / len(a.bodies)  # out of the row
        assert any(m.original in set(a.bodies[i].faces.tolist()) for m in truth.faces)
        found = match(a, b)
        score = score_bodies(found.bodies, rows, pair.name)
        assert score.wrong == [] and score.incorrect == score.fp == 0
        assert next(r for r in found.bodies if r.original == i).updated in (j, None)
