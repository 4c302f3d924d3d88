#!/usr/bin/env bash
# Rebuild the viewer's vendored three.js bundle from the npm registry (pinned in web/package.json
# and web/package-lock.json). Only needed to change the three.js version: the bundle is shipped
# in the package so the viewer works offline.
set -euo pipefail
cd "$(dirname "$0")/../web"
npm ci --no-audit --no-fund
out=../src/brepmatch/viewing/static/vendor
mkdir -p "$out"
./node_modules/.bin/esbuild vendor-entry.js --bundle --format=esm --minify --legal-comments=none \
  --outfile="$out/three.bundle.min.js"
cp node_modules/three/LICENSE "$out/THREE_LICENSE"
echo "wrote $out/three.bundle.min.js ($(wc -c < "$out/three.bundle.min.js") bytes)"
