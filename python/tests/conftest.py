"""Shared fixtures: the workspace's `anteumbler` binary (built by `cargo test --release`
before pytest runs in tests/run.sh) and scratch folders."""
import os
import pathlib
import subprocess

import pytest

REPO = pathlib.Path(__file__).resolve().parents[2]


def binary() -> pathlib.Path:
    """The CLI to compare with: $ANTEUMBLER_BIN, else target/release/anteumbler."""
    env = os.environ.get("ANTEUMBLER_BIN")
    if env:
        return pathlib.Path(env)
    target = pathlib.Path(os.environ.get("CARGO_TARGET_DIR", REPO / "target"))
    return target / "release" / "anteumbler"


@pytest.fixture(scope="session")
def cli():
    """Runs the CLI; returns the CompletedProcess (text mode)."""
    exe = binary()
    if not exe.exists():
        pytest.fail(f"{exe} not built (run cargo build --release first)")

    def run(*args, check=True):
        p = subprocess.run([str(exe), *map(str, args)], capture_output=True, text=True)
        if check and p.returncode != 0:
            raise AssertionError(f"anteumbler {args} failed: {p.stderr}")
        return p

    return run
