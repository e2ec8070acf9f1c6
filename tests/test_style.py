"""The code is clean under the ruff configuration in pyproject.toml (line length 120, pycodestyle, pyflakes,
import order, bugbear, pyupgrade) and formatted by it."""

import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
RUFF = Path(sys.executable).parent / "ruff"  # the `dev` extra's pinned ruff


@pytest.mark.parametrize("command", [["check", "--output-format", "concise", "."], ["format", "--check", "."]])
def test_ruff_finds_nothing(command):
    out = subprocess.run([str(RUFF), *command], cwd=ROOT, capture_output=True, text=True)
    assert out.returncode == 0, out.stdout[-4000:] + out.stderr[-2000:]
