"""Dask: the same files and the same metrics whichever way the work ran."""

from __future__ import annotations

import hashlib
from pathlib import Path

import pytest

from brepmatch.cli.main import main

distributed = pytest.importorskip("distributed")


def _digest(root: Path) -> dict[str, str]:
    """sha256 of every file of a dataset but the run's own bookkeeping."""
    return {
        str(p.relative_to(root)): hashlib.sha256(p.read_bytes()).hexdigest()
        for p in sorted(root.rglob("*"))
        if p.is_file() and ".work" not in p.parts and p.name != "dataset.json"
    }


def _generate(out: Path, *more: str) -> None:
    argv = ["generate", "--procedural", "3", "--out", str(out), "--variations", "2-2", "--seed", "5", "--quiet"]
    assert main([*argv, *more]) == 0
    assert len(list((out / "pairs").glob("*/truth.json"))) >= 3  # every part made its pairs


@pytest.fixture(scope="module")
def scheduler():
    """A local Dask scheduler with two non-daemonic single-threaded workers."""
    import dask

    with dask.config.set({"distributed.worker.daemon": False}):
        with distributed.LocalCluster(
            n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None, silence_logs=40
        ) as cluster:
            yield cluster.scheduler_address


def test_generate_on_a_local_cluster_equals_in_process(tmp_path):
    _generate(tmp_path / "one", "--workers", "1")
    _generate(tmp_path / "two", "--workers", "2")
    one, two = _digest(tmp_path / "one"), _digest(tmp_path / "two")
    assert one and one == two


def test_evaluate_on_a_scheduler_gives_the_same_metrics(tmp_path, scheduler):
    ds = tmp_path / "ds"
    _generate(ds, "--cluster", scheduler)
    argv = ["evaluate", str(ds), "--split", "all", "--methods", "exact,adjacency", "--quiet"]
    assert main([*argv, "--workers", "1", "--out", str(tmp_path / "here")]) == 0
    assert main([*argv, "--cluster", scheduler, "--out", str(tmp_path / "there")]) == 0
    here, there = (tmp_path / d / "metrics.csv" for d in ("here", "there"))
    assert here.read_bytes() == there.read_bytes()


def test_an_unreachable_scheduler_is_one_line(tmp_path, capsys):
    ds = tmp_path / "ds"
    code = main(["generate", "--procedural", "1", "--out", str(ds), "--cluster", "tcp://127.0.0.1:9", "--quiet"])
    assert code == 2 and "no Dask scheduler answers" in capsys.readouterr().err
