"""``brepmatch diff``: the change list as text, exit codes for CI, and git's diff driver."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import parts
import pytest
from clirun import run

from brepmatch.kernel.io import write_step
from brepmatch.kernel.xde import write_step_with_attributes
from brepmatch.loading.part import example_pair, from_shape

ROOT = Path(__file__).resolve().parents[2]


def _plate(x: float):
    return parts.hole(parts.hole(parts.box(40.0, 30.0, 8.0), x, 12.0, 3.0), 32.0, 22.0, 2.0)


def _named(tmp_path, x: float, datum_radius: float) -> Path:
    """The plate with the hole of ``datum_radius`` named 'datum A' (every other face unnamed)."""
    shape = _plate(x)
    part = from_shape(shape)
    s = part.features.surfaces
    faces = [{} for _ in range(part.counts()["faces"])]
    (k,) = [i for i in range(len(faces)) if s.code[i] == 1 and abs(s.radii[i, 0] - datum_radius) < 1e-9]
    faces[k] = {"name": "datum A"}
    path = tmp_path / f"named_{x}.step"
    write_step_with_attributes(shape, {"faces": faces}, path)
    return path


def test_diff_lists_the_changes_and_exits_1(capsys):
    old, new = example_pair()
    code, out, err = run(capsys, "diff", str(old), str(new))
    assert code == 1 and err == ""
    lines = out.splitlines()
    assert lines[0].startswith(f"--- {old}") and lines[1].startswith(f"+++ {new}")
    assert "faces 12: 5 unchanged, 5 modified, 1 moved, 1 added, 0 removed" in lines
    assert "face moved o9 → u10 cylinder: moved 6.0 mm along +X" in lines
    assert not any(line.startswith("edge ") for line in lines)  # --kinds faces by default
    assert run(capsys, "diff", str(old), str(new))[1] == out  # stable: the same bytes again


def test_fail_on_counts_only_the_classes_named(capsys):
    old, new = example_pair()
    assert run(capsys, "diff", str(old), str(new), "--fail-on", "removed")[0] == 0
    assert run(capsys, "diff", str(old), str(new), "--fail-on", "none", "-q")[0] == 0
    assert run(capsys, "diff", str(old), str(new), "--kinds", "edges", "--fail-on", "removed", "-q")[0] == 1
    code, out, _ = run(capsys, "diff", str(old), str(new), "--kinds", "faces,edges")
    assert code == 1 and any(line.startswith("edge removed o21 line") for line in out.splitlines())


def test_an_unchanged_part_exits_0(capsys, step_file):
    a = step_file(_plate(10.0), "a.step")
    b = step_file(_plate(10.0), "b.step")
    code, out, _ = run(capsys, "diff", str(a), str(b))
    assert code == 0 and "faces 8: 8 unchanged, 0 modified, 0 moved, 0 added, 0 removed" in out


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["--kinds", "solids"], "bad --kinds"),
        (["--fail-on", "changed"], "bad --fail-on"),
        (["--matches", "/no/such.json"], "no such file"),
    ],
)
def test_bad_arguments_exit_2_with_one_line(capsys, argv, message):
    old, new = example_pair()
    code, out, err = run(capsys, "diff", str(old), str(new), *argv)
    assert code == 2 and out == "" and message in err and err.count("\n") == 1


def test_a_missing_file_exits_2(capsys, tmp_path):
    old, _ = example_pair()
    code, _, err = run(capsys, "diff", str(old), str(tmp_path / "gone.step"))
    assert code == 2 and "gone.step" in err


def test_only_named_gates_on_the_named_face(capsys, tmp_path):
    moved = ("--only-named", "datum A", "--fail-on", "modified,moved,removed")
    # the 3 mm hole is datum A and it moves: the gate fails
    code, out, _ = run(capsys, "diff", str(_named(tmp_path, 10.0, 3.0)), str(tmp_path / "x.step"), *moved)
    assert code == 2  # (the updated file must exist)
    new = tmp_path / "new.step"
    write_step(_plate(15.0), new)
    code, out, _ = run(capsys, "diff", str(_named(tmp_path, 10.0, 3.0)), str(new), *moved)
    assert code == 1 and "face moved o" in out and '"datum A": moved 5.0 mm along +X' in out
    # datum A is the 2 mm hole, which stays: the same edit passes
    code, out, _ = run(capsys, "diff", str(_named(tmp_path, 10.0, 2.0)), str(new), *moved)
    assert code == 0 and '"datum A"' not in out


@pytest.mark.skipif(shutil.which("git") is None, reason="git is not installed")
def test_git_diff_and_log_show_the_change_list(tmp_path):
    repo = tmp_path / "repo"
    repo.mkdir()
    env = {**os.environ, "GIT_CONFIG_NOSYSTEM": "1", "HOME": str(tmp_path), "PYTHONPATH": str(ROOT / "src")}
    git = lambda *a: subprocess.run(["git", *a], cwd=repo, env=env, check=True, capture_output=True, text=True).stdout  # noqa: E731
    git("init", "-q")
    git("config", "user.email", "ci@example.com")
    git("config", "user.name", "CI")
    git("config", "diff.brepmatch.command", f"{sys.executable} -m brepmatch.cli.main diff --git-driver")
    git("config", "diff.brepmatch.textconv", f"{sys.executable} -m brepmatch.cli.main diff --textconv")
    (repo / ".gitattributes").write_text("*.step diff=brepmatch\n")
    write_step(_plate(10.0), repo / "plate.step")
    git("add", ".")
    git("commit", "-q", "-m", "plate")
    write_step(_plate(15.0), repo / "plate.step")
    shown = git("diff")
    assert "--- a/plate.step" in shown and "+++ b/plate.step" in shown
    assert "faces 8: 5 unchanged, 2 modified, 1 moved, 0 added, 0 removed" in shown
    assert "cylinder: moved 5.0 mm along +X" in shown
    git("commit", "-q", "-am", "hole moved 5 mm")
    log = git("log", "-p", "--ext-diff")
    assert "hole moved 5 mm" in log and "cylinder: moved 5.0 mm along +X" in log
    assert "new file plate.step" in log  # the first commit: no original to match against
    # without --ext-diff git shows the line diff of each side's listing (textconv): the hole's
    # cylinder line goes and comes back 5 mm further along X, the faces that did not change stay
    plain = git("log", "-p", "-1")
    assert "-face cylinder area 150.8 mm² at (10.0, 12.0, 4.0) radius 3.0 axis +Z" in plain
    assert "+face cylinder area 150.8 mm² at (15.0, 12.0, 4.0) radius 3.0 axis +Z" in plain
    assert " face cylinder area 100.5 mm² at (32.0, 22.0, 4.0) radius 2.0 axis +Z" in plain
    assert np.all(
        [
            line.startswith(
                (
                    "commit",
                    "Author",
                    "Date",
                    "diff",
                    " ",
                    "---",
                    "+++",
                    "alignment",
                    "faces",
                    "edges",
                    "vertices",
                    "face ",
                    "new file",
                    "",
                )
            )
            for line in log.splitlines()
        ]
    )
