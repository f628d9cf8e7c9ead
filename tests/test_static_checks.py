"""Static checks, run by the suite (and so by CI): mypy --strict on the packages pyproject.toml
names (spacecraft_sim/bag: the bag format others build on; the topic contract; the typed scenario:
its schema, units, timescales and sections), so the shipped py.typed is a kept promise there; and
ruff with the rule set of pyproject.toml ([tool.ruff]) on the whole tree."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _require(module: str) -> None:
    """The checker is part of the test extra (README's install): missing, the check fails, never skips."""
    import importlib.util

    assert importlib.util.find_spec(module) is not None, (
        f"{module} is not installed: pip install -e '.[test]' (the static checks are part of the suite)")


def test_mypy_strict_is_clean(tmp_path):
    _require("mypy")
    res = subprocess.run([sys.executable, "-m", "mypy", "--cache-dir", str(tmp_path / "cache")],
                         cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert res.returncode == 0, res.stdout + res.stderr
    assert "Success: no issues found" in res.stdout


def test_ruff_is_clean():
    """``ruff check .`` from the repository root finds nothing (the rules and the line length are
    pyproject.toml's); on a failure the message is ruff's own list of findings."""
    _require("ruff")
    res = subprocess.run([sys.executable, "-m", "ruff", "check", "--no-cache", "--output-format", "concise", "."],
                         cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert res.returncode == 0, res.stdout + res.stderr
