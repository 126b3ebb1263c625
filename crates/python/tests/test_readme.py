"""The README's Python blocks run as written (and the example script is the README's)."""

import os
import re

import pytest


def python_blocks(repo):
    text = (repo / "README.md").read_text()
    return re.findall(r"```python\n(.*?)```", text, flags=re.S)


def test_the_readme_python_blocks_run(repo, tmp_path, monkeypatch):
    blocks = python_blocks(repo)
    assert len(blocks) >= 2, "the README lost its Python quick start"
    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr("sys.argv", ["readme"])
    for block in blocks:
        if "matplotlib" in block:
            pytest.importorskip("matplotlib")
        exec(compile(block, "README.md", "exec"), {"__name__": "__readme__"})
    assert (tmp_path / "session.mcap").stat().st_size > 0
    assert (tmp_path / "heatmap.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_the_example_script_is_the_readme_block(repo):
    script = (repo / "examples" / "python" / "heatmap.py").read_text()
    body = script.split('"""', 2)[2].lstrip("\n")
    assert body in python_blocks(repo), "examples/python/heatmap.py and the README differ"
