#!/usr/bin/env bash
# Set up (with test extras), lint (ruff check + ruff format --check), type-check (mypy on the
# packages [tool.mypy] names; both configured in pyproject.toml) and run the whole test suite.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh --test
. .venv/bin/activate
ruff check src tests benchmarks scripts
ruff format --check --quiet src tests benchmarks scripts
mypy
python -m pytest "$@"
