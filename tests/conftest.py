import os
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))
# every matches file written during the tests (in this process and in the CLI subprocesses it
# starts) is checked against the JSON Schema
os.environ["BREPMATCH_CHECK_SCHEMA"] = "1"

from brepmatch.kernel.io import write_step  # noqa: E402


@pytest.fixture
def step_file(tmp_path):
    """Write a shape to a STEP file in tmp and return its path."""

    def make(shape, name="part.step"):
        p = tmp_path / name
        write_step(shape, p, fixed_time=True)  # the same bytes every run: mutation tests repeat exactly
        return p

    return make


@pytest.fixture(scope="session")
def example_parts():
    """The bundled example pair, loaded once (original, updated)."""
    from brepmatch.loading.part import example_pair, load

    return tuple(load(p) for p in example_pair())
