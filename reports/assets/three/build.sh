#!/usr/bin/env bash
# Regenerates three.bundle.min.js from the npm registry's three.js (the view page embeds it;
# three.js no longer ships minified single-file builds, so the parts entry.js names are
# bundled and minified with esbuild). Needs node and npm; run it from anywhere.
set -euo pipefail
THREE_VERSION=0.187.0
ESBUILD_VERSION=0.28.2
here="$(cd "$(dirname "$0")" && pwd)"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
cd "$work"
npm init -y >/dev/null
npm install --no-audit --no-fund "three@$THREE_VERSION" "esbuild@$ESBUILD_VERSION" >/dev/null
cp "$here/entry.js" .
npx esbuild entry.js --bundle --minify --format=iife --global-name=THREE \
  --legal-comments=none --target=es2020 \
  --banner:js="/* three.js $THREE_VERSION (MIT, see LICENSE), bundled by build.sh */" \
  --outfile="$here/three.bundle.min.js"
cp node_modules/three/LICENSE "$here/LICENSE"
