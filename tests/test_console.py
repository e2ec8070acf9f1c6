"""The installed `hrl-platform` command from a directory outside the repository: the platform, not Python's
`platform`."""

import subprocess
import sys
from pathlib import Path

import pytest

from conftest import ROOT

pytestmark = pytest.mark.e2e  # the installed console command, run in subprocesses
SCRIPT = Path(sys.executable).parent / "hrl-platform"


def installed_from_here() -> bool:
    if not SCRIPT.exists():
        return False
    where = subprocess.run(
        [sys.executable, "-c", "import hrl_platform; print(hrl_platform.REPOSITORY)"],
        cwd="/",
        capture_output=True,
        text=True,
    )
    return where.returncode == 0 and Path(where.stdout.strip()) == ROOT


@pytest.mark.skipif(
    not installed_from_here(), reason="hrl-platform is not installed from this checkout (pip install -e .)"
)
def test_console_command_works_from_another_directory(tmp_path):
    listed = subprocess.run([str(SCRIPT), "list"], cwd=tmp_path, capture_output=True, text=True)
    assert listed.returncode == 0, listed.stderr[-2000:]
    assert "arm_buttons" in listed.stdout and "htd3" in listed.stdout
    composed = subprocess.run([str(SCRIPT), "--cfg", "job", "agent=as"], cwd=tmp_path, capture_output=True, text=True)
    assert composed.returncode == 0 and "p_explore" in composed.stdout, composed.stderr[-2000:]  # conf/ found
    refused = subprocess.run([str(SCRIPT), "sweep=nope"], cwd=tmp_path, capture_output=True, text=True)
    assert (
        refused.returncode == 2
        and f"in {ROOT / 'sweeps'} (available: " in refused.stderr
        and "smoke_grid" in refused.stderr
    )
    stdlib = subprocess.run(
        [sys.executable, "-c", "import platform; print(platform.system())"],
        cwd=tmp_path,
        capture_output=True,
        text=True,
    )
    assert stdlib.stdout.strip() == "Linux"  # outside the repository, `platform` stays the standard library's
