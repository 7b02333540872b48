"""The code base is ruff-clean (lint rules in pyproject.toml)."""

from __future__ import annotations

import shutil
import subprocess
import sys

import pytest


def test_ruff_check_is_clean(root):
    cmd = [sys.executable, "-m", "ruff", "check", "--no-cache", "sbwopt", "tests", "benchmarks"]
    if shutil.which("ruff") is None:
        import importlib.util

        assert importlib.util.find_spec("ruff") is not None, "ruff is in the test extra"
    proc = subprocess.run(cmd, cwd=root, capture_output=True, text=True)
    assert proc.returncode == 0, proc.stdout + proc.stderr


def test_ruff_format_is_clean(root):
    """The code is formatted by ``ruff format`` (settings in pyproject.toml)."""
    cmd = [
        sys.executable,
        "-m",
        "ruff",
        "format",
        "--check",
        "--no-cache",
        "sbwopt",
        "tests",
        "benchmarks",
    ]
    proc = subprocess.run(cmd, cwd=root, capture_output=True, text=True)
    assert proc.returncode == 0, proc.stdout + proc.stderr


@pytest.mark.slow
def test_mypy_is_clean(root):
    """The package type-checks (configuration under [tool.mypy] in pyproject.toml)."""
    import importlib.util

    assert importlib.util.find_spec("mypy") is not None, "mypy is in the test extra"
    proc = subprocess.run(
        [sys.executable, "-m", "mypy", "sbwopt"], cwd=root, capture_output=True, text=True
    )
    assert proc.returncode == 0, proc.stdout[-5000:] + proc.stderr[-2000:]
