"""Released XT pairs as a dataset: every two variations of a model paired (--all-pairs)."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

from brepmatch.cli.main import main
from brepmatch.loading.part import load
from brepmatch.matching.exact import exact_match
from brepmatch.synthesis.xt_import import composed

ONSHAPE = Path(__file__).resolve().parents[3] / "shared" / "xt" / "onshape-variations"
MODEL = "0317c4905f4dd5b1937f09e6_ae2c07088e0bbdeab9a790d2_2f937c31b6f9a321a9dcb689_default_jjfui"


def test_composed_pairs_go_through_the_shared_ancestor():
    to_1 = [{"val1": "a", "val2": "a"}, {"val1": "b", "val2": "B1"}, {"val1": "c", "val2": "c"}]
    to_2 = [{"val1": "a", "val2": "A2"}, {"val1": "b", "val2": "b"}, {"val1": "d", "val2": "d"}]
    # a and b are in both (renamed on one side); c was lost in V2, d in V1
    assert composed(to_1, to_2) == [{"val1": "a", "val2": "A2"}, {"val1": "B1", "val2": "b"}]


@pytest.mark.skipif(not ONSHAPE.is_dir(), reason="../shared/xt not present")
def test_all_pairs_adds_every_two_variations_of_a_model(tmp_path):
    src = tmp_path / "one"
    (src / "BrepsWithReference").mkdir(parents=True)
    (src / "Matches").mkdir()
    for f in (ONSHAPE / "BrepsWithReference").glob(f"{MODEL}V*.x_t"):
        shutil.copy(f, src / "BrepsWithReference")
    for f in (ONSHAPE / "Matches").glob(f"{MODEL}V0*.json"):
        shutil.copy(f, src / "Matches")
    assert main(["import-xt-pairs", str(src), "--out", str(tmp_path / "ds"), "--all-pairs", "--quiet"]) == 0
    card = json.loads((tmp_path / "ds" / "dataset.json").read_text())
    names = sorted(p[-3:] for p in card["models"])
    assert names == ["V01", "V02", "V03", "V12", "V13", "V23"] and set(card["models"].values()) == {MODEL}
    for pid in card["models"]:
        d = tmp_path / "ds" / "pairs" / pid
        truth = json.loads((d / "truth.json").read_text())
        o, u = load(d / "original.step", isolate=False), load(d / "updated.step", isolate=False)
        t = {r["original"]: r["updated"] for r in truth["faces"]}
        assert len(t) >= 0.5 * u.counts()["faces"]
        # every face carries an id, so a face exact matching finds unchanged has that partner
        for m in exact_match(o, u).faces:
            assert t.get(m.original) == m.updated, (pid, m)
