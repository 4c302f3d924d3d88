"""A part read in the wrong unit (25.4 times too big or too small), moved or not: the mix-up is
said, and ``--scale auto`` matches it in the scaled frame."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from brepmatch.cli.main import main
from brepmatch.errors import BadInputError
from brepmatch.loading.part import load, placed, rescaled
from brepmatch.matching.alignment import rotation_about
from brepmatch.pipeline import MatchOptions, match_pair

CORPUS = Path(__file__).resolve().parents[2].parent / "shared" / "corpus" / "DraftShift+StealthChanger"
pytestmark = pytest.mark.skipif(not CORPUS.is_dir(), reason="../shared/corpus is not here")


@pytest.fixture(scope="module")
def part():
    return load(CORPUS / "09b43eee4d6c_pcb_mount_minimum.step")


def _motion() -> np.ndarray:
    m = np.eye(4)
    m[:3, :3] = rotation_about(np.array([0.0, 0.6, 0.8]), 35.0)
    m[:3, 3] = (12.0, -40.0, 7.0)
    return m


def test_rescaling_keeps_every_entity_in_its_place(part):
    big = rescaled(part, 25.4)
    c = lambda p: p.features.vertex[:, :3]  # noqa: E731
    assert big.counts() == part.counts() and np.allclose(c(big), 25.4 * c(part), atol=1e-6)


@pytest.mark.parametrize("factor", [25.4, 1 / 25.4])
@pytest.mark.parametrize("moved", [False, True])
def test_a_unit_mix_up_is_said_and_matched_with_scale_auto(part, factor, moved):
    updated = rescaled(part, factor)
    if moved:
        updated = placed(updated, _motion())
    plain = match_pair(part, updated)
    assert plain.matches.alignment.how == "scaled" and plain.matches.alignment.scale == pytest.approx(factor)
    assert "unit mix-up" in plain.matches.alignment.describe() and "--scale auto" in plain.matches.alignment.describe()
    auto = match_pair(part, updated, MatchOptions(scale="auto"))
    assert auto.document["scale"] == pytest.approx(factor)
    assert any("scaled by" in w for w in auto.warnings)
    n = {k: part.counts()[k] for k in ("faces", "edges", "vertices")}
    assert {k: len(auto.matches.of(k)) for k in n} == n  # every entity found again
    assert all(m.original == m.updated for m in auto.matches.faces)  # each to itself
    assert (auto.matches.alignment.how == "found") == moved


def test_scale_on_the_command_line(part, tmp_path, capsys):
    old = CORPUS / "09b43eee4d6c_pcb_mount_minimum.step"
    from brepmatch.kernel.io import write_step

    new = tmp_path / "inches.step"
    write_step(rescaled(part, 1 / 25.4).shape, new)
    assert main(["match", str(old), str(new), "--method", "exact"]) == 0
    assert "unit mix-up" in capsys.readouterr().err
    assert (
        main(["match", str(old), str(new), "--method", "exact", "--scale", "auto", "-o", str(tmp_path / "m.json")]) == 0
    )
    out = capsys.readouterr()
    assert (
        "scaled by 0.0393701" in out.err
        and f"faces {part.counts()['faces']}: {part.counts()['faces']} unchanged" in out.out
    )
    assert main(["match", str(old), str(new), "--scale", "inch"]) == 2
    with pytest.raises(BadInputError):
        MatchOptions(scale=-2.0)
