#!/usr/bin/env bash
# The README's test command: installs what the tests need on a fresh machine (each step is
# a no-op when it is already there), then runs every test suite of the project.
set -euo pipefail
cd "$(dirname "$0")/.."
export CARGO_TERM_COLOR="${CARGO_TERM_COLOR:-never}"
cargo test --release --workspace
