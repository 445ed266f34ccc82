#!/usr/bin/env bash
# The README's test command: installs what the tests need on a fresh machine (each step is
# a no-op when it is already there), then runs every test suite of the project.
set -euo pipefail
cd "$(dirname "$0")/.."
export CARGO_TERM_COLOR="${CARGO_TERM_COLOR:-never}"
# The 3-D view's browser tests (tests/view_browser.rs) drive Debian's headless Chromium.
if ! command -v chromium >/dev/null 2>&1 && [ -z "${ANTEUMBLER_CHROMIUM:-}" ]; then
  sudo=""
  if [ "$(id -u)" -ne 0 ]; then sudo="sudo"; fi
  $sudo apt-get update
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y chromium
fi
cargo test --release --workspace
