"""Shared fixtures: the release CLI binary the numbers are checked against, and runners."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
CLI = Path(os.environ.get("TRAJSWARM_CLI", ROOT / "target" / "release" / "trajswarm"))


@pytest.fixture(scope="session")
def cli() -> Path:
    """The `trajswarm` release binary (python/run_tests.sh builds it)."""
    if not CLI.exists():
        pytest.fail(f"{CLI} is missing: run `cargo build --release --bin trajswarm` first")
    return CLI


def run_cli(cli: Path, *args: str, stdin: str | None = None) -> str:
    """Runs the CLI and returns its stdout (a failure shows its stderr)."""
    done = subprocess.run(
        [str(cli), *args], input=stdin, capture_output=True, text=True, timeout=600
    )
    assert done.returncode == 0, f"trajswarm {' '.join(args)}: {done.stderr}"
    return done.stdout


def json_lines(text: str) -> list[dict]:
    return [json.loads(line) for line in text.splitlines() if line.strip()]


def run_python(
    code: str, timeout: float = 120, env: dict[str, str] | None = None
) -> subprocess.CompletedProcess:
    """Runs `code` in a fresh interpreter (so that a crash fails a test, not the test run),
    with `env` added to the environment."""
    return subprocess.run(
        [sys.executable, "-c", textwrap.dedent(code)],
        capture_output=True,
        text=True,
        timeout=timeout,
        env={**os.environ, **(env or {})},
    )
