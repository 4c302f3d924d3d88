"""Settings from the environment: parsed once, refused in one line when they do not parse,
and listed in one table that the reference page reproduces."""

from __future__ import annotations

from pathlib import Path

import pytest

from brepmatch.cli.main import main
from brepmatch.errors import BadInputError
from brepmatch.settings import VARIABLES, Environment, ReadLimits, from_environment, reference_table

DOCS = Path(__file__).resolve().parents[1] / "docs" / "reference" / "environment.md"


def test_nothing_set_gives_the_defaults():
    assert from_environment({}) == Environment()


def test_values_are_parsed():
    env = from_environment(
        {
            "BREPMATCH_MAX_FILE_MB": "2.5",
            "BREPMATCH_READ_TIMEOUT": "7",
            "BREPMATCH_MAX_EXTENT_MM": "1e4",
            "BREPMATCH_STRICT": "1",
            "BREPMATCH_THREADS": "3",
            "BREPMATCH_MODEL": "m.safetensors",
            "BREPMATCH_FREECAD_TIMEOUT": "60",
            "BREPMATCH_DEBUG": "0",
        }
    )
    assert env.limits == ReadLimits(max_file_mb=2.5, timeout_s=7.0, max_extent_mm=1e4, strict=True)
    assert env.threads == 3 and env.model == "m.safetensors" and env.freecad_timeout_s == 60.0 and not env.debug


@pytest.mark.parametrize("var", [v for v in VARIABLES])
def test_every_variable_refuses_a_value_that_does_not_parse(var):
    bad = "" if var.kind == "path" else "abc"
    with pytest.raises(BadInputError, match=var.name):
        from_environment({var.name: bad})


@pytest.mark.parametrize("value", ["0", "-1", "inf", "nan"])
def test_a_limit_must_be_positive_and_finite(value):
    with pytest.raises(BadInputError, match="BREPMATCH_READ_TIMEOUT"):
        from_environment({"BREPMATCH_READ_TIMEOUT": value})


def test_the_command_line_refuses_a_bad_value_in_one_line(capsys):
    old = Path(__file__)  # never read: the environment is checked first
    code = main(["inspect", str(old)], environ={"BREPMATCH_READ_TIMEOUT": "abc"})
    err = capsys.readouterr().err
    assert (
        code == 2
        and err == "brepmatch: error: environment variable BREPMATCH_READ_TIMEOUT='abc' is not a positive number\n"
    )


def test_the_reference_page_lists_every_variable():
    assert reference_table() in DOCS.read_text()
