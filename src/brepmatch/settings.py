"""Settings that come from the environment, read once at the edge and validated.

Library functions take their settings as arguments (:class:`ReadLimits`, thread counts, model
paths); only the front ends (the command line, ``serve``) call :func:`from_environment`, once,
and pass what it returns down. :data:`VARIABLES` is the one table of every variable: the
reference page ``docs/reference/environment.md`` is written from it (a test checks they agree).
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Literal

from brepmatch.errors import BadInputError

#: refuse files larger than this (MiB)
DEFAULT_MAX_FILE_MB = 512.0
#: give up reading one file after this many seconds
DEFAULT_READ_TIMEOUT_S = 300.0
#: refuse geometry reaching further than this from the origin or across (mm)
DEFAULT_MAX_EXTENT_MM = 1e6
#: give up on a FreeCAD update after this many seconds
DEFAULT_FREECAD_TIMEOUT_S = 300.0


@dataclass(frozen=True)
class ReadLimits:
    """How untrusted files are read: the largest file (MiB), the longest read (s), the
    farthest geometry (mm), and whether a file the reader reports losses or repairs for is
    refused (``strict``) instead of read with a warning. Every field is positive."""

    max_file_mb: float = DEFAULT_MAX_FILE_MB
    timeout_s: float = DEFAULT_READ_TIMEOUT_S
    max_extent_mm: float = DEFAULT_MAX_EXTENT_MM
    strict: bool = False

    def __post_init__(self) -> None:
        for name in ("max_file_mb", "timeout_s", "max_extent_mm"):
            value = getattr(self, name)
            if not (isinstance(value, int | float) and value > 0 and value == value and value != float("inf")):
                raise BadInputError(f"ReadLimits.{name} must be a positive number, got {value!r}")


@dataclass(frozen=True)
class Environment:
    """Everything the environment can set, validated (see :data:`VARIABLES`)."""

    limits: ReadLimits = ReadLimits()
    threads: int | None = None
    model: str | None = None
    clr_model: str | None = None
    freecadcmd: str | None = None
    freecad_timeout_s: float = DEFAULT_FREECAD_TIMEOUT_S
    debug: bool = False
    check_schema: bool = False


Kind = Literal["positive number", "positive integer", "0 or 1", "path"]


@dataclass(frozen=True)
class Variable:
    """One environment variable: its name, the kind of value it takes, its default as text,
    and what it sets."""

    name: str
    kind: Kind
    default: str
    meaning: str


#: every variable brepmatch reads, in the order the reference page lists them
VARIABLES: tuple[Variable, ...] = (
    Variable(
        "BREPMATCH_MAX_FILE_MB",
        "positive number",
        f"{DEFAULT_MAX_FILE_MB:g}",
        "refuse input files larger than this (MiB)",
    ),
    Variable(
        "BREPMATCH_READ_TIMEOUT",
        "positive number",
        f"{DEFAULT_READ_TIMEOUT_S:g}",
        "give up reading one file after this many seconds",
    ),
    Variable(
        "BREPMATCH_MAX_EXTENT_MM",
        "positive number",
        f"{DEFAULT_MAX_EXTENT_MM:g}",
        "refuse geometry reaching further than this from the origin or across (mm): a garbled coordinate",
    ),
    Variable(
        "BREPMATCH_STRICT", "0 or 1", "0", "1: refuse a file the reader reports losses or repairs for (as `--strict`)"
    ),
    Variable(
        "BREPMATCH_THREADS",
        "positive integer",
        "half the CPUs",
        "threads for the learned matcher and training (as `--threads`; at most the CPUs allowed; "
        "where it is unset, a whole-number `OMP_NUM_THREADS` is taken)",
    ),
    Variable("BREPMATCH_MODEL", "path", "the shipped model", "the learned matcher's weights (a `.safetensors` file)"),
    Variable("BREPMATCH_CLR_MODEL", "path", "the shipped CLR model", "the contrastive baseline's weights"),
    Variable("BREPMATCH_FREECADCMD", "path", "`freecadcmd` on the PATH", "the FreeCAD command `freecad-update` runs"),
    Variable(
        "BREPMATCH_FREECAD_TIMEOUT",
        "positive number",
        f"{DEFAULT_FREECAD_TIMEOUT_S:g}",
        "give up on one FreeCAD update after this many seconds",
    ),
    Variable("BREPMATCH_DEBUG", "0 or 1", "0", "1: an internal error prints its traceback"),
    Variable(
        "BREPMATCH_CHECK_SCHEMA",
        "0 or 1",
        "0",
        "1: check every matches file against its JSON Schema before writing it (needs `jsonschema`)",
    ),
)


def _number(name: str, text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        value = float("nan")
    if not (value > 0 and value != float("inf")):
        raise BadInputError(f"environment variable {name}={text!r} is not a positive number")
    return value


def _integer(name: str, text: str) -> int:
    if not text.strip().isdigit() or int(text) < 1:
        raise BadInputError(f"environment variable {name}={text!r} is not a positive integer")
    return int(text)


def _threads(env: Mapping[str, str]) -> int | None:
    """``BREPMATCH_THREADS`` (refused unless a positive integer), else OpenMP's own
    ``OMP_NUM_THREADS`` where it is a positive integer (other values are OpenMP's business)."""
    if "BREPMATCH_THREADS" in env:
        return _integer("BREPMATCH_THREADS", env["BREPMATCH_THREADS"])
    omp = env.get("OMP_NUM_THREADS", "").strip()
    return int(omp) if omp.isdigit() and int(omp) >= 1 else None


def _flag(name: str, text: str) -> bool:
    if text.strip() not in ("0", "1", ""):
        raise BadInputError(f"environment variable {name}={text!r} must be 0 or 1")
    return text.strip() == "1"


def _path(name: str, text: str) -> str:
    if not text.strip():
        raise BadInputError(f"environment variable {name} is set but empty")
    return text


def from_environment(environ: Mapping[str, str] | None = None) -> Environment:
    """The settings of :data:`VARIABLES` from ``environ`` (default: ``os.environ``); a value
    that does not parse is refused with :class:`BadInputError` naming the variable, never
    silently ignored."""
    env = os.environ if environ is None else environ

    def number(name: str, default: float) -> float:
        return _number(name, env[name]) if name in env else default

    def flag(name: str) -> bool:
        return _flag(name, env[name]) if name in env else False

    def path(name: str) -> str | None:
        return _path(name, env[name]) if name in env else None

    limits = ReadLimits(
        max_file_mb=number("BREPMATCH_MAX_FILE_MB", DEFAULT_MAX_FILE_MB),
        timeout_s=number("BREPMATCH_READ_TIMEOUT", DEFAULT_READ_TIMEOUT_S),
        max_extent_mm=number("BREPMATCH_MAX_EXTENT_MM", DEFAULT_MAX_EXTENT_MM),
        strict=flag("BREPMATCH_STRICT"),
    )
    return Environment(
        limits=limits,
        threads=_threads(env),
        model=path("BREPMATCH_MODEL"),
        clr_model=path("BREPMATCH_CLR_MODEL"),
        freecadcmd=path("BREPMATCH_FREECADCMD"),
        freecad_timeout_s=number("BREPMATCH_FREECAD_TIMEOUT", DEFAULT_FREECAD_TIMEOUT_S),
        debug=flag("BREPMATCH_DEBUG"),
        check_schema=flag("BREPMATCH_CHECK_SCHEMA"),
    )


def reference_table() -> str:
    """The Markdown table of :data:`VARIABLES` (the reference page's body)."""
    rows = ["| variable | value | default | sets |", "| --- | --- | --- | --- |"]
    rows += [f"| `{v.name}` | {v.kind} | {v.default} | {v.meaning} |" for v in VARIABLES]
    return "\n".join(rows) + "\n"
