#!/usr/bin/env bash
# Set up and match the bundled example pair (an L-bracket before and after an edit).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
. .venv/bin/activate
brepmatch match src/brepmatch/examples/bracket_v1.step src/brepmatch/examples/bracket_v2.step -o matches.json
