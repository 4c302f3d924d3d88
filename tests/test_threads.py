"""Thread counts come from the CPUs this process may use, never more."""

from __future__ import annotations

import os
import subprocess
import sys

import pytest

from brepmatch import threads
from brepmatch.errors import BadInputError
from brepmatch.settings import from_environment


def test_default_is_half_the_allowed_cpus_and_never_more(monkeypatch):
    monkeypatch.setattr(threads, "_configured", None)
    monkeypatch.setenv("BREPMATCH_THREADS", "5")  # the environment is read by the settings, not here
    monkeypatch.setattr(os, "sched_getaffinity", lambda pid: {0, 1, 2, 3, 4, 5})
    assert threads.cpus() == 6 and threads.threads() == 3
    assert threads.threads(64) == 6 and threads.threads(0) == 1
    monkeypatch.setattr(os, "sched_getaffinity", lambda pid: {3})
    assert threads.threads() == 1


def test_a_configured_count_holds_for_the_process(monkeypatch):
    monkeypatch.setattr(threads, "_configured", None)
    monkeypatch.setattr(os, "sched_getaffinity", lambda pid: {0, 1, 2, 3})
    monkeypatch.setitem(sys.modules, "torch", None)  # configuring must not touch PyTorch here
    monkeypatch.delitem(sys.modules, "torch")
    for name in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "GOMP_SPINCOUNT"):
        monkeypatch.delenv(name, raising=False)
    monkeypatch.setattr("threadpoolctl.threadpool_limits", lambda **kw: None, raising=False)
    assert threads.configure(2) == 2
    assert threads.threads() == 2 and threads.configure() == 2  # None keeps the configured count
    assert threads.threads(1) == 1


def test_the_settings_read_the_thread_count_once():
    assert from_environment({"BREPMATCH_THREADS": "3"}).threads == 3
    assert from_environment({"OMP_NUM_THREADS": "2"}).threads == 2
    assert from_environment({"BREPMATCH_THREADS": "3", "OMP_NUM_THREADS": "2"}).threads == 3
    assert from_environment({"OMP_NUM_THREADS": "4,2"}).threads is None  # OpenMP's nested form
    assert from_environment({}).threads is None
    with pytest.raises(BadInputError, match="BREPMATCH_THREADS"):
        from_environment({"BREPMATCH_THREADS": "two"})


@pytest.mark.parametrize("argv, want", [([], None), (["--threads", "1"], 1)])
def test_command_line_sets_blas_and_torch_threads_before_import(argv, want):
    """A match process runs NumPy's BLAS (and PyTorch, imported later) with the configured
    count and a short OpenMP spin; matching never imports PyTorch."""
    code = (
        "import sys\nfrom brepmatch.cli.main import main\n"
        "from brepmatch.loading.part import example_pair\n"
        f"old, new = example_pair()\ncode = main(['match', str(old), str(new), '--quiet', *{argv!r}])\n"
        "assert 'torch' not in sys.modules\n"
        "from threadpoolctl import threadpool_info\n"
        "blas = {i['num_threads'] for i in threadpool_info() if i['user_api'] == 'blas'}\n"
        "assert len(blas) == 1, blas\n"
        "import os, torch\nprint(code, torch.get_num_threads(), os.environ['GOMP_SPINCOUNT'], *blas)"
    )
    env = {k: v for k, v in os.environ.items() if k not in ("OMP_NUM_THREADS", "BREPMATCH_THREADS", "GOMP_SPINCOUNT")}
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, check=True)
    code_, n, spin, blas = out.stdout.split()
    assert code_ == "0" and spin == threads.SPIN_COUNT
    assert int(n) == int(blas) == (want if want is not None else max(1, len(os.sched_getaffinity(0)) // 2))


def test_configure_after_numpy_is_imported_limits_its_blas():
    """In a process that imported NumPy first (the Python API, a service worker), the count
    reaches OpenBLAS through threadpoolctl."""
    code = (
        "import numpy\nfrom threadpoolctl import threadpool_info\nfrom brepmatch import threads\n"
        "threads.configure(1)\nprint({i['num_threads'] for i in threadpool_info() if i['user_api'] == 'blas'})"
    )
    env = {k: v for k, v in os.environ.items() if k not in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS")}
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, check=True)
    assert out.stdout.strip() == "{1}"
