"""Shared fixtures of the Python test suite (`make test-python`).

Tests that compare the package with the command line run the `clamp` binary that `cargo test`
builds (target/debug/clamp), or the one CLAMP_CLI names. A missing binary fails those tests: it
never skips them.
"""

import json
import os
import subprocess
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
DATA = REPO / "data"
BOX_CLOSING = DATA / "box_closing"


def cli_path() -> Path:
    path = Path(os.environ.get("CLAMP_CLI", REPO / "target" / "debug" / "clamp"))
    if not path.exists():
        pytest.fail(f"the clamp binary {path} is missing: run `cargo build` (or set CLAMP_CLI)")
    return path


@pytest.fixture(scope="session")
def repo() -> Path:
    return REPO


@pytest.fixture(scope="session")
def data() -> Path:
    return DATA


class Cli:
    """Runs `clamp` and returns what it wrote."""

    def __init__(self, path: Path):
        self.path = path

    def run(self, *args, check=True, cwd=None) -> subprocess.CompletedProcess:
        result = subprocess.run(
            [str(self.path), *map(str, args)], capture_output=True, text=True, cwd=cwd
        )
        if check and result.returncode != 0:
            raise AssertionError(
                f"clamp {' '.join(map(str, args))} exited {result.returncode}:\n{result.stderr}"
            )
        return result

    def json(self, *args, **kwargs):
        """Runs with --json and parses stdout."""
        return json.loads(self.run(*args, "--json", **kwargs).stdout)


@pytest.fixture(scope="session")
def cli() -> Cli:
    return Cli(cli_path())


@pytest.fixture(scope="session")
def box_closing_skill(tmp_path_factory):
    """CLAMP's box-closing skill as the README learns it (--align none --dt 0.16), learned once
    per session by the package."""
    import clamp

    return clamp.learn(BOX_CLOSING, align="none", dt=0.16)
