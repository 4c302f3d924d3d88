"""Help texts a user can act on: every option explained, defaults and exit codes given, no
internal words, and no option offered where it does nothing."""

from __future__ import annotations

import argparse

import pytest

from brepmatch.cli.main import RUN_A_MODEL, build_parser


def _commands() -> dict[str, argparse.ArgumentParser]:
    parser = build_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return dict(sub.choices)


@pytest.mark.parametrize("name", sorted(_commands()))
def test_every_option_is_explained_in_the_users_words(name):
    command = _commands()[name]
    silent = [a.dest for a in command._actions if not a.help and a.dest != "help"]
    assert silent == [], name
    text = command.format_help()
    assert "SPEC" not in text and "issue" not in text.lower(), name


def test_match_help_gives_the_default_threshold_and_the_exit_codes():
    text = " ".join(_commands()["match"].format_help().split())
    assert "default 0.7 for model, 0.9 for clr" in text
    assert "Exit codes: 0" in text and "2 bad input" in text


def test_threads_only_where_a_model_runs_and_q_everywhere():
    modelled = {m.__name__.rsplit(".", 1)[-1].removesuffix("_cmd").replace("_", "-") for m in RUN_A_MODEL}
    for name, command in _commands().items():
        options = {s for a in command._actions for s in a.option_strings}
        assert ("--threads" in options) == (name in modelled), name
        assert {"-q", "--quiet"} <= options, name
