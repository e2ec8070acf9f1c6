"""Every bad input, whatever the command, is one line naming the key or file, exit code 2, no traceback, and it
leaves nothing behind: no run directory, no MLflow run and no MLflow store.

Each case runs the real command line in a fresh working directory (where the default store `mlflow.db` and
`runs/` would appear); commands that take run keys also point at a module-wide MLflow store that must stay
without runs. Cases that only compose a config take about a second; those that need torch, a world or a video
(encoders, render, a dm_control task) are marked e2e.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from conftest import ROOT

DAMAGED = {  # a sweep file's text -> what the line says about it
    "not_yaml.yaml": ("rows: [unclosed\n", "not YAML"),
    "wrong_type.yaml": ((ROOT / "sweeps" / "smoke_grid.yaml").read_text().replace("seeds: 2", "seeds: two"), "seeds"),
    "empty.yaml": ("", "expected a mapping of sweep keys"),
    "binary.yaml": (b"\xff\xfe\x00garbage", "not YAML"),
    "unknown_joint.yaml": (
        (ROOT / "sweeps" / "ch5_online_smoke.yaml")
        .read_text()
        .replace("[vergence, cyclovergence]", "[vergence, elbow]"),
        "findings[2].joints: 'elbow' is not one of pan, tilt, vergence, cyclovergence",
    ),
}
SLOW = pytest.mark.e2e

# (arguments, text the line holds, whether the command takes a run's output_dir= and tracking.uri=)
CASES = [
    # wrong types and ranges of every run-level key
    (["seed=abc"], "seed: expected a non-negative int, got 'abc'", True),
    (["seed=1.5"], "seed: expected a non-negative int, got 1.5", True),
    (["seed=-1"], "seed: expected a non-negative int, got -1", True),
    (["threads=two"], "threads: expected a positive int, got 'two'", True),
    (["threads=0"], "threads: expected a positive int, got 0", True),
    (["device=gpu"], "device: expected one of auto, cpu, cuda, got 'gpu'", True),
    (["seeds_per_process=0"], "seeds_per_process: expected a positive int", True),
    (["resume=maybe"], "resume: expected auto, true, false or force", True),
    (["tracking.ui_port=70000"], "tracking.ui_port: expected a port from 1 to 65535", True),
    (["progress=sometimes"], "progress: expected true or false", True),
    (["seed_updates=never"], "seed_updates: expected one of auto, stacked, one_by_one", True),
    (["tracking.video_episodes=-1"], "tracking.video_episodes: expected a non-negative int", True),
    # misspelt groups, choices and keys, with the nearest name
    (["agnet=td3"], "agnet: not a config group or key (did you mean agent?)", True),
    (["+agnet=td3"], "agnet: not a config group or key (did you mean agent?)", True),
    (["agent=td33"], "agent: no 'td33' in conf/agent/ (did you mean td3?", True),
    (["agent.bacth_size=64"], "agent.bacth_size: not a key of agent (did you mean batch_size?)", True),
    (["budget.nope=3"], "budget.nope: not a key of budget (budget has name, episodes, eval_every_rounds", True),
    (["stauts", "sweep=smoke_grid"], "stauts: not a command (did you mean status?", False),
    # command-line forms Hydra would take otherwise
    (["seed=1,2"], "seed: '1,2' is several values", True),
    (["agent=["], "agent=[: not a Hydra override", True),
    (["launcher=slurm"], "launcher: 'launcher=slurm' applies to sweeps only", True),
    (["-m", "seed=abc,1"], "seed: expected a non-negative int, got 'abc'", True),  # before Hydra writes multirun/
    (["--cfg"], "--cfg: expected one of job, hydra, all, got nothing", False),
    # paths
    ([f"output_dir={ROOT / 'README.md'}"], "output_dir: ", False),
    (["tracking.uri=sqlite:///{damaged}/empty.yaml/db/mlflow.db"], "empty.yaml is a file, not a directory", False),
    (["output_dir={damaged}/empty.yaml/runs"], "output_dir: ", False),
    (["extend_from=/nonexistent/run"], "extend_from: no run directory /nonexistent/run", True),
    # sweeps: unknown, misspelt, several, --cfg and -m with a sweep, sweep-level keys
    (["sweep=nope"], "sweep: no sweep named 'nope'", True),
    (["sweep=smoke_gird"], "(did you mean smoke_grid?", True),
    (["sweep=../conf/config"], "sweep: no sweep named '../conf/config'", True),
    (["sweep=smoke_grid", "sweep=htd3_grid"], "sweep: run takes one sweep=NAME", True),
    (["--cfg", "hydra", "sweep=smoke_grid"], "--cfg hydra: a sweep has no Hydra config of its own", True),
    (["--cfg", "sweep=smoke_grid"], "a sweep has no Hydra config of its own", True),
    (["sweep=smoke_grid", "-m"], "-m: not an option of a sweep", True),
    (["sweep=smoke_grid", "seeds=two"], "seeds: expected a positive int, got 'two'", True),
    (["sweep=smoke_grid", "metric=eval/return"], "metric: expected one of eval/success, eval/success_final", True),
    (["sweep=smoke_grid", "allow_long=maybe"], "allow_long: takes true or false", True),
    (["sweep=smoke_grid", "budget=nope"], "budget: no 'nope' in conf/budget/", True),
    *[([f"sweep={{damaged}}/{name}"], text, True) for name, (_, text) in DAMAGED.items()],
    # plan, status, report
    (["plan", "sweep=nope"], "sweep: no sweep named 'nope'", True),
    (["plan"], "sweep: plan takes one sweep=NAME", False),
    (["status"], "sweep: status takes one sweep=NAME", False),
    (["status", "sweep=smoke_grid", "agnet=td3"], "agnet: not a config group or key (did you mean agent?)", True),
    (["report", "sweep=nope"], "sweep: no sweep named 'nope'", True),
    pytest.param(
        ["report", "sweep=smoke_grid"], "tracking.uri: no MLflow store at sqlite:///{cwd}/mlflow.db", False, marks=SLOW
    ),
    (["--cfg", "job", "sweep=nope"], "sweep: no sweep named 'nope'", True),
    # list, help
    (["list", "--bogus"], "list: takes no arguments, got --bogus", False),
    (["help", "nope"], "help: no command 'nope'", False),
    # commands that need torch, a world or a video: seconds each
    pytest.param(["encoders", "encoders_arch=D"], "encoders_arch: no 'D' in conf/encoders_arch/", False, marks=SLOW),
    pytest.param(["encoders", "d_z=abc"], "d_z: expected a list of ints >= 1", False, marks=SLOW),
    pytest.param(["encoders", "repetitions=0"], "repetitions: expected an int >= 1", False, marks=SLOW),
    pytest.param(["curiosity", "learner=ddpg"], "learner: no 'ddpg' in conf/learner/", False, marks=SLOW),
    pytest.param(["curiosity", "episodes=0"], "episodes: expected an int >= 1, got 0", False, marks=SLOW),
    pytest.param(
        ["curiosity", "intrinsic.mode=surprise"], "intrinsic.mode: 'surprise' is not one of", False, marks=SLOW
    ),
    pytest.param(["curiosity", "learner.gamma=1.5"], "learner.gamma: a discount in [0, 1], got 1.5", False, marks=SLOW),
    pytest.param(
        ["curiosity", "env=arm_buttons"], "env: the curiosity family runs in two_arms_cubes", False, marks=SLOW
    ),
    pytest.param(["curiosity", "resume=maybe"], "resume: expected one of auto, false", False, marks=SLOW),
    pytest.param(
        ["binocular", "aec_learner.epsilon=1.5"],
        "aec_learner.epsilon: expected a probability in [0, 1], got 1.5",
        False,
        marks=SLOW,
    ),
    pytest.param(
        ["binocular", "env=two_arms_cubes"], "env: the binocular family runs in the binocular world", False, marks=SLOW
    ),
    pytest.param(
        ["binocular", "aec_encoder@parvo=magno"], "aec_learner: parvo and magno encoders expected", False, marks=SLOW
    ),
    pytest.param(
        ["binocular", "evaluation.stimuli=99"], "evaluation.stimuli: the world has 28 textures", False, marks=SLOW
    ),
    pytest.param(
        ["binocular", "updates_per_episode=0"], "updates_per_episode: expected an int >= 1", False, marks=SLOW
    ),
    pytest.param(
        ["binocular_offline", "joint=nose"],
        "joint: expected one of pan, tilt, vergence, cyclovergence",
        False,
        marks=SLOW,
    ),
    pytest.param(["binocular_offline", "sigma=-1"], "sigma: expected a number >= 0, got -1", False, marks=SLOW),
    pytest.param(["binocular_offline", "batches=0"], "batches: expected an int >= 1, got 0", False, marks=SLOW),
    pytest.param(
        ["binocular_offline", "joint=pan", "aec_encoder=parvo"],
        "aec_encoder.pathway: joint pan is learnt on the magno",
        False,
        marks=SLOW,
    ),
    pytest.param(["render", "run={cwd}"], "run: {cwd} is not a run directory (no config.yaml)", False, marks=SLOW),
    pytest.param(["render"], "run: name a run directory", False, marks=SLOW),
    pytest.param(["render", "run=x", "episodes=zero"], "episodes: expected a positive int", False, marks=SLOW),
    pytest.param(["env=binocular"], "env: binocular is not a world of this training loop", True, marks=SLOW),
    pytest.param(["env=dmc", "env.task=cheetah-rnu"], "env: unknown dm_control task 'cheetah-rnu'", True, marks=SLOW),
    pytest.param(["exploration.p_explore=1.5"], "exploration.p_explore: a probability must be in", True, marks=SLOW),
    pytest.param(
        ["-m", "seed=0,1", "exploration.p_explore=0.5,1.5"], "exploration.p_explore: a probability", True, marks=SLOW
    ),
    pytest.param(["precision=fp8"], "precision: 'fp8' is not one of", True, marks=SLOW),
]


@pytest.fixture(scope="module")
def damaged_sweeps(tmp_path_factory) -> Path:
    folder = tmp_path_factory.mktemp("damaged")
    for name, (text, _) in DAMAGED.items():
        path = folder / name
        path.write_bytes(text) if isinstance(text, bytes) else path.write_text(text)
    return folder


def platform_in(cwd: Path, *args: str) -> subprocess.CompletedProcess:
    """`python -m platform ARGS` as the console command runs it: the repository's platform, from `cwd`."""
    start = f"import sys; sys.path.insert(0, {str(ROOT)!r}); import hrl_platform; hrl_platform.main()"
    return subprocess.run([sys.executable, "-c", start, *args], cwd=cwd, capture_output=True, text=True, timeout=300)


def every_file(folder: Path) -> list[Path]:
    return sorted(folder.rglob("*"))


@pytest.mark.parametrize("args, line, takes_run_keys", CASES, ids=lambda v: " ".join(v) if isinstance(v, list) else "")
def test_bad_input_is_one_line_exit_2_and_leaves_nothing(
    args, line, takes_run_keys, tmp_path, tracking_store, damaged_sweeps
):
    cwd = tmp_path / "cwd"
    cwd.mkdir()
    store = tracking_store.removeprefix("sqlite:///")
    args = [a.replace("{cwd}", str(cwd)).replace("{damaged}", str(damaged_sweeps)) for a in args]
    if takes_run_keys:
        args += [f"output_dir={tmp_path / 'runs'}", f"tracking.uri={tracking_store}"]
    before = Path(store).stat().st_mtime_ns if Path(store).exists() else None
    out = platform_in(cwd, *args)
    lines = (out.stdout + out.stderr).strip().splitlines()
    assert out.returncode == 2, out.stdout[-2000:] + out.stderr[-3000:]
    assert "Traceback" not in out.stderr and len(lines) == 1, out.stderr[-3000:]
    assert lines[0].startswith("config error: ") and line.replace("{cwd}", str(cwd)) in lines[0], lines[0]
    assert every_file(cwd) == [] and not (tmp_path / "runs").exists()  # no run directory, no store here
    after = Path(store).stat().st_mtime_ns if Path(store).exists() else None
    assert after == before  # the given store: not created, not written (no experiment, no run)


def test_the_bad_inputs_cover_every_command():
    commands = {
        "run",
        "sweep",
        "plan",
        "status",
        "report",
        "render",
        "list",
        "encoders",
        "curiosity",
        "binocular",
        "help",
    }

    def command(args: list[str]) -> str:
        first = next((a for a in args if "=" not in a and not a.startswith("-")), None)
        return first if first in commands else ("sweep" if any(a.startswith("sweep=") for a in args) else "run")

    arguments = [case.values[0] if hasattr(case, "values") else case[0] for case in CASES]
    assert {command(args) for args in arguments} == commands and len(arguments) >= 30
