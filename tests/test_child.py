"""A function run in a forked child: its value, a crash, a time limit, and work done beside it."""

from __future__ import annotations

import multiprocessing as mp
import os
import signal
import time

import pytest

from brepmatch.child import call_in_child


def _pid() -> int:
    return os.getpid()


def _crash() -> None:
    os.kill(os.getpid(), signal.SIGSEGV)


def test_the_value_comes_back_from_another_process():
    res = call_in_child(_pid, timeout=30)
    assert res.done and not res.timed_out and res.value != os.getpid() and res.exitcode == 0


def test_a_crash_is_a_result_not_a_dead_caller():
    res = call_in_child(_crash, timeout=30)
    assert not res.done and not res.timed_out and res.exitcode == -signal.SIGSEGV


def test_work_beside_the_child_comes_back_with_its_value():
    res = call_in_child(time.sleep, 0.2, timeout=30, meanwhile=lambda: os.getpid())
    assert res.done and res.beside == os.getpid()


def test_the_time_limit_counts_the_work_beside_it_too():
    t0 = time.monotonic()
    res = call_in_child(time.sleep, 30, timeout=1.0, meanwhile=lambda: time.sleep(0.8))
    assert res.timed_out and not res.done and time.monotonic() - t0 < 10


def test_work_beside_that_fails_leaves_no_child_behind():
    def fail() -> None:
        raise OSError("gone")

    t0 = time.monotonic()
    with pytest.raises(OSError, match="gone"):
        call_in_child(time.sleep, 30, timeout=60, meanwhile=fail)
    assert not mp.active_children() and time.monotonic() - t0 < 10
