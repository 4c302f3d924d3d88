#!/usr/bin/env bash
# Build the documentation site (MkDocs, Material theme) into site/, offline and strict: a
# broken link or a page missing from the navigation fails the build.
set -euo pipefail
cd "$(dirname "$0")/.."
[ -x .venv/bin/mkdocs ] || bash scripts/setup.sh --test
.venv/bin/mkdocs build --strict --quiet "$@"
echo "docs: built site/ (open site/index.html)"
