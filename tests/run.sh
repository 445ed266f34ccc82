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

# The Python package (python/, PyO3 + maturin) in a virtual environment of its own under
# target/; its build shares the workspace's target folder, so the compiled dependencies are
# reused. The pytest suite compares it with the binary cargo test built above.
export CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-$PWD/target}"
venv="$CARGO_TARGET_DIR/venv"
if [[ ! -x "$venv/bin/python" ]]; then
    python3 -m venv "$venv"
fi
"$venv/bin/python" -m pip install --quiet --disable-pip-version-check \
    "maturin>=1.5,<2" pytest numpy "dask[distributed]"
"$venv/bin/python" -m pip install --quiet --disable-pip-version-check ./python
ANTEUMBLER_BIN="$CARGO_TARGET_DIR/release/anteumbler" "$venv/bin/python" -m pytest -q python/tests
