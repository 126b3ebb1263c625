"""Shared fixtures: the rehab-layout CLI of the same checkout, to compare against."""

import json
import os
import pathlib
import subprocess

import pytest

REPO = pathlib.Path(__file__).resolve().parents[3]


def cli_path() -> pathlib.Path:
    """The CLI binary: $REHAB_LAYOUT_BIN, else the workspace's release build."""
    env = os.environ.get("REHAB_LAYOUT_BIN")
    path = pathlib.Path(env) if env else REPO / "target" / "release" / "rehab-layout"
    if not path.is_file():
        raise RuntimeError(
            f"{path}: no rehab-layout binary; run `cargo build --release` or set REHAB_LAYOUT_BIN"
        )
    return path


@pytest.fixture(scope="session")
def cli():
    """Runs `rehab-layout ARGS --json` and returns the parsed JSON."""
    binary = cli_path()

    def run(*args: str, json_out: bool = True, cwd=None):
        cmd = [str(binary), *args] + (["--json"] if json_out else [])
        done = subprocess.run(cmd, capture_output=True, text=True, cwd=cwd, check=False)
        if done.returncode != 0:
            raise AssertionError(f"{cmd} failed ({done.returncode}): {done.stderr}")
        return json.loads(done.stdout) if json_out else done.stdout

    return run


@pytest.fixture(scope="session")
def repo() -> pathlib.Path:
    return REPO
