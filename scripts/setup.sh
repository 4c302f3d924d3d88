#!/usr/bin/env bash
# Create .venv and install brepmatch (and, with --test, its test extras). Idempotent.
set -euo pipefail
cd "$(dirname "$0")/.."
PY=${PYTHON:-python3.11}
command -v "$PY" >/dev/null 2>&1 || PY=python3
[ -x .venv/bin/python ] || "$PY" -m venv .venv
. .venv/bin/activate
python -m pip install -q --disable-pip-version-check --upgrade pip >/dev/null 2>&1 || true
if [ "${1:-}" = "--test" ]; then
  python -m pip install -q --disable-pip-version-check -e '.[test]'
  # the viewer's end-to-end tests drive Debian's Chromium through Playwright
  if ! command -v chromium >/dev/null 2>&1 && command -v apt-get >/dev/null 2>&1; then
    SUDO=""; [ "$(id -u)" = 0 ] || SUDO="sudo -n"
    { $SUDO apt-get update -qq && $SUDO apt-get install -y -qq chromium chromium-driver; } >/dev/null 2>&1 \
      || echo "setup: could not install chromium; the browser tests will be skipped" >&2
  fi
  # the FreeCAD integration's test drives Debian's FreeCAD headless (freecadcmd)
  if ! command -v freecadcmd >/dev/null 2>&1 && command -v apt-get >/dev/null 2>&1; then
    SUDO=""; [ "$(id -u)" = 0 ] || SUDO="sudo -n"
    { $SUDO apt-get update -qq && $SUDO apt-get install -y -qq freecad; } >/dev/null 2>&1 \
      || echo "setup: could not install FreeCAD; the FreeCAD integration tests will be skipped" >&2
  fi
else
  python -m pip install -q --disable-pip-version-check -e .
fi
