"""Commands that only read (status, report, plan, list, --cfg, help) create nothing: in a directory without an MLflow
store they say "no MLflow store at <uri>" where they would read one, and the directory is unchanged after each."""

from __future__ import annotations

import pytest
from test_bad_input import every_file, platform_in

pytestmark = pytest.mark.e2e  # each case is the real command line in a subprocess (seconds: torch, validation)

NO_STORE = "no MLflow store at sqlite:///{cwd}/mlflow.db"

# (arguments, exit code, text the output holds)
CASES = [
    (["status", "sweep=smoke_grid"], 0, NO_STORE),
    (["status", "sweep=ch3_fig_3_4_smoke"], 0, NO_STORE),
    (
        ["status", "sweep=smoke_optuna"],
        0,
        "no trial yet (no Optuna study at {cwd}/runs/smoke_optuna/_optuna/optuna.db)",
    ),
    (["report", "sweep=smoke_grid"], 2, NO_STORE),
    (["plan", "sweep=smoke_grid"], 0, NO_STORE),
    (["plan", "sweep=studies/failure_rate"], 0, NO_STORE),
    (["--cfg", "job", "sweep=smoke_grid"], 0, NO_STORE),
    (["list"], 0, "network            shallow_bottleneck"),
    (["--cfg", "job", "seed=3"], 0, "\nseed: 3\n"),
    (["help"], 0, "plan sweep=NAME"),
    (["--help"], 0, "encoders groups"),
]


@pytest.mark.parametrize("args, code, text", CASES, ids=lambda v: " ".join(v) if isinstance(v, list) else "")
def test_a_read_only_command_creates_nothing(args, code, text, tmp_path):
    out = platform_in(tmp_path, *args)
    assert out.returncode == code, out.stderr[-3000:]
    assert "Traceback" not in out.stderr
    assert text.replace("{cwd}", str(tmp_path)) in out.stdout + out.stderr
    assert every_file(tmp_path) == []


def test_a_study_reports_from_its_committed_records_and_makes_no_store(tmp_path):
    """A study whose finished runs are committed as records (`records:`) reports from them on a clone without
    MLflow history: its report is written, and no store is created to read from."""
    out = platform_in(tmp_path, "report", "sweep=studies/failure_rate")
    assert out.returncode == 0, out.stderr[-3000:]
    assert f"from the committed records ({NO_STORE.format(cwd=tmp_path)})" in out.stdout
    assert "| default (ada-step TD) |" in (tmp_path / "runs" / "failure-rate" / "_report" / "tables.md").read_text()
    assert not (tmp_path / "mlflow.db").exists()
