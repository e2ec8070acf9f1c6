"""A damaged checkpoint on resume=auto, through the real CLI: fall back to the previous one, or one error line."""

import json
import shutil
import subprocess
import sys
from pathlib import Path
from platform.checkpoint import CHECKPOINT, DAMAGED_DIR, PREVIOUS

import pytest
import torch

ROOT = Path(__file__).resolve().parents[1]
# 4 worlds, 6 rounds, an evaluation and checkpoint every 2 rounds; no video (not what these tests are about).
pytestmark = pytest.mark.e2e  # every test here runs the CLI end to end

SMOKE = ["budget=smoke", "budget.episodes=24", "progress=false", "threads=1"]


def cli(root, *overrides):
    video = [] if any(o.startswith("tracking.video_episodes=") for o in overrides) else ["tracking.video_episodes=0"]
    return [
        sys.executable,
        "-m",
        "platform",
        *SMOKE,
        *video,
        f"output_dir={root}/runs",
        f"tracking.uri=sqlite:///{root}/mlflow.db",
        "tracking.experiment=test",
        *overrides,
    ]


def records_without_timing(run_dir):
    records = [json.loads(line) for line in (run_dir / "metrics.jsonl").read_text().splitlines()]
    return [(r["step"], r["metrics"]) for r in records if not any(k.startswith("speed/") for k in r["metrics"])]


def truncate(path: Path) -> None:
    path.write_bytes(path.read_bytes()[: path.stat().st_size // 2])


@pytest.fixture(scope="module")
def finished(tmp_path_factory):
    """The reference run; it also films every 2nd evaluation (tracking.video_every), so the runs below, resumed
    without videos, check that filming inside a run leaves its random streams alone."""
    root = tmp_path_factory.mktemp("finished")
    done = subprocess.run(
        cli(root, "tracking.video_every=2", "tracking.video_episodes=1"), cwd=ROOT, capture_output=True, text=True
    )
    assert done.returncode == 0, done.stderr[-3000:]
    (run_dir,) = (root / "runs" / "test").iterdir()
    # Evaluations at 0, 8 and 16 episodes are followed by the callback (the last one, at 24, ends the run):
    # the 2nd is filmed.
    assert sorted(p.name for p in (run_dir / "videos").iterdir()) == ["evaluation_0000008.mp4"]
    assert (run_dir / "evaluation.mp4").exists()
    return root, run_dir.name


def interrupted_copy(finished, tmp_path):
    """The finished run as if killed after its last checkpoint: the same files, without finished.json."""
    root, key = finished
    shutil.copytree(root, tmp_path, dirs_exist_ok=True)
    run_dir = tmp_path / "runs" / "test" / key
    (run_dir / "finished.json").unlink()
    return run_dir


def test_the_previous_checkpoint_is_kept_beside_the_latest(finished):
    root, key = finished
    run_dir = root / "runs" / "test" / key
    latest = torch.load(run_dir / CHECKPOINT, weights_only=False)["counters"]
    previous = torch.load(run_dir / PREVIOUS, weights_only=False)["counters"]
    assert (latest["round"], previous["round"]) == (6, 4)  # the last two evaluations
    assert not list(run_dir.glob("*.tmp"))


def test_a_truncated_checkpoint_resumes_from_the_previous_one_to_the_same_result(finished, tmp_path):
    root, key = finished
    run_dir = interrupted_copy(finished, tmp_path)
    truncate(run_dir / CHECKPOINT)
    resumed = subprocess.run(cli(tmp_path), cwd=ROOT, capture_output=True, text=True)
    assert resumed.returncode == 0, resumed.stderr[-3000:]
    warnings = [line for line in resumed.stderr.splitlines() if line.startswith("warning:")]
    assert len(warnings) == 1 and str(run_dir / CHECKPOINT) in warnings[0] and str(run_dir / PREVIOUS) in warnings[0], (
        resumed.stderr
    )
    assert "Traceback" not in resumed.stderr
    assert f"resumed from {run_dir / PREVIOUS} at 16 episodes (round 4)" in resumed.stdout  # the file it loaded
    # Resumed from round 4 (16 episodes): rounds 4-5 are trained again, exactly as the first time.
    assert records_without_timing(run_dir) == records_without_timing(root / "runs" / "test" / key)


def test_when_neither_checkpoint_loads_one_error_line_and_the_files_are_kept(finished, tmp_path):
    root, key = finished
    run_dir = interrupted_copy(finished, tmp_path)
    truncate(run_dir / CHECKPOINT)
    truncate(run_dir / PREVIOUS)
    damaged = (run_dir / CHECKPOINT).read_bytes()
    refused = subprocess.run(cli(tmp_path), cwd=ROOT, capture_output=True, text=True)
    assert refused.returncode == 2, refused.stderr[-3000:]
    (line,) = refused.stderr.strip().splitlines()
    assert line.startswith(f"config error: resume: {run_dir / CHECKPOINT} does not load") and PREVIOUS in line
    assert "resume=false starts the run over" in line
    aside = tmp_path / "runs" / "test" / DAMAGED_DIR / key
    assert str(aside) in line and (aside / CHECKPOINT).read_bytes() == damaged and (aside / PREVIOUS).exists()

    again = subprocess.run(cli(tmp_path, "resume=false"), cwd=ROOT, capture_output=True, text=True)
    assert again.returncode == 0, again.stderr[-3000:]
    assert (aside / CHECKPOINT).read_bytes() == damaged  # starting over does not delete the damaged file
    assert records_without_timing(run_dir) == records_without_timing(root / "runs" / "test" / key)


def test_a_checkpoint_written_on_another_device_type_is_one_error_line(finished, tmp_path):
    root, key = finished
    run_dir = interrupted_copy(finished, tmp_path)
    assert torch.load(run_dir / CHECKPOINT, weights_only=False)["device"] == "cpu"
    state = torch.load(run_dir / CHECKPOINT, weights_only=False)
    state["device"] = "cuda"  # as a GPU node writes it: its generator states are Philox ones
    torch.save(state, run_dir / CHECKPOINT)
    refused = subprocess.run(cli(tmp_path), cwd=ROOT, capture_output=True, text=True)
    assert refused.returncode == 2, refused.stderr[-3000:]
    (line,) = refused.stderr.strip().splitlines()
    assert line.startswith(f"config error: resume: {run_dir / CHECKPOINT} was written by this run on cuda"), line
    assert "device=cuda" in line and "resume=false" in line
