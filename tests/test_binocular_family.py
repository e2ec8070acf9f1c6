"""Chapter 5's online family: the loop's bookkeeping (the buffer's frames, the magnocellular pathway's frame before),
the behaviour set's starts, the findings' rules on hand-made numbers, a run killed with SIGKILL resuming to the
uninterrupted run's numbers, the anaglyph of the render, and the smoke sweep through the CLI (sweep, status, plan,
report, render)."""

import json
import subprocess
from platform.config import compose_run
from platform.families.binocular_render import ZOOM, anaglyph
from platform.families.binocular_report import finding, v_depth
from platform.families.binocular_train import build_run, run_episode

import numpy as np
import pytest
import torch

from components.agents.aec import JOINTS
from components.envs.binocular import BinocularEnv
from components.envs.binocular.controlled import controlled_start
from conftest import ROOT, killed_run, metrics_of, platform_command, resume_killed_run

pytestmark = pytest.mark.usefixtures("one_thread")
TINY_RUN = [
    "env.num_envs=2",
    "env.episode_steps=3",
    "aec_learner.batch_size=4",
    "aec_learner.buffer_size=12",
    "evaluation.stimuli=2",
    "evaluation.starts=3",
    "evaluation.points=3",
    "evaluation.iterations=4",
]


def test_an_episode_stores_each_iteration_with_the_frame_before_and_after():
    """N worlds x episode_steps transitions; the first of each world's episode has the reset frame as its frame
    before; each later one the previous transition's frame; each transition's next frame is the next one's frame."""
    env, agent, buffer, _ = build_run(compose_run(TINY_RUN, "binocular"))
    statistics = run_episode(env, agent.learner, buffer, updates=2)
    assert len(buffer) == 2 * 3
    stored = buffer.storage[:6]  # the writer's order: iteration-major, 2 worlds each
    images, previous, following = stored["images"], stored["previous_images"], stored["next", "images"]
    assert torch.equal(previous[:2], images[:2])  # at the reset: the reset frame itself
    assert torch.equal(previous[2:], images[:4]) and torch.equal(following[:4], images[2:])
    assert not torch.equal(images[:2], images[2:4])  # the frames move on (the screen moves, the eyes act)
    assert stored["action"].shape == (6, 4)
    assert {"loss_parvo", "loss_magno", *(f"loss_{j}" for j in JOINTS)} <= set(statistics)
    assert all(f"train_{joint}_abs_error" in statistics for joint in JOINTS)


@pytest.mark.parametrize("joint", JOINTS)
def test_a_behaviour_start_has_the_asked_error_on_its_joint_only(joint):
    env = BinocularEnv(num_envs=3, seed=0)
    errors = torch.tensor([-4.0, 0.0, 2.5])
    previous, start = controlled_start(env, joint, errors, 2.0, torch.tensor([0, 1, 2]))
    j = JOINTS.index(joint)
    expected = torch.zeros(3, 4)
    expected[:, j] = errors
    assert torch.allclose(start["joint_errors"], expected, atol=1e-5)
    if joint in ("pan", "tilt"):  # the frame before shows the screen one iteration back; the eyes start off-centre
        assert torch.equal(previous[1], start["images"][1]) and not torch.equal(previous[0], start["images"][0])
        assert env.joints[:, j].tolist() == pytest.approx([-9.0, 0.0, 9.0])
        # eyes still: the screen moves by -e px, so the error stays e
        after = env.step(start.set("action", torch.full((3, 4), 4).long().index_fill_(1, torch.tensor([3]), 2)))
        assert torch.allclose(after["next", "joint_errors"][:, j], errors, atol=1e-5)
    else:
        assert torch.equal(previous, start["images"])
    with pytest.raises(ValueError, match="joint: 'elbow' is not one of"):
        controlled_start(env, "elbow", errors, 2.0, torch.tensor([0, 1, 2]))


def test_v_depth_and_the_findings_on_hand_made_runs():
    assert v_depth([-2.0, 0.0, 2.0], np.array([0.3, 0.1, 0.5])) == pytest.approx((0.4 - 0.1) / 0.1)
    assert v_depth([-2.0, 0.0, 2.0], np.array([0.2, 0.2, 0.2])) == 0.0

    def run(end: float, after_two: float, untrained: list[float]) -> dict:
        metrics = [{"step": 5, "metrics": {f"{j}_abs_error_q50": end for j in JOINTS}}]
        behaviour = [[4.0, 2.0, after_two]] * 3
        initial = {j: {"errors": [-4.0, 0.0, 4.0], "loss": [[u] * 2 for u in untrained]} for j in JOINTS}
        return {"metrics": metrics, "final": {j: {"behaviour": behaviour} for j in JOINTS}, "initial": initial}

    good, bad = run(0.5, 0.5, [0.27, 0.27, 0.27]), run(2.0, 3.0, [0.4, 0.2, 0.4])
    spec = {"measure": "m", "threshold": 1.0}
    assert finding({**spec, "kind": "sub_pixel_end"}, [good, good])["verdict"] == "holds"
    assert finding({**spec, "kind": "sub_pixel_end"}, [good, bad])["verdict"] == "inconclusive"
    assert finding({**spec, "kind": "sub_pixel_end"}, [bad])["verdict"] == "contradicted"
    assert finding({**spec, "kind": "sub_pixel_end"}, [])["verdict"] == "no runs"
    assert finding({**spec, "kind": "within_iterations", "iterations": 2}, [good])["verdict"] == "holds"
    assert finding({**spec, "kind": "within_iterations", "iterations": 1}, [good])["verdict"] == "contradicted"
    flat = {"measure": "m", "threshold": 0.05, "kind": "flat_untrained"}
    assert finding(flat, [good])["verdict"] == "holds" and finding(flat, [bad])["verdict"] == "contradicted"


def test_the_anaglyph_puts_the_left_eye_in_red_and_the_right_in_cyan_fine_beside_coarse():
    images = torch.zeros(2, 2, 3, 32, 32)
    images[0, 0] = 1.0  # the left eye's fine image white, all else black
    picture = anaglyph(images)
    assert picture.shape == (32 * ZOOM, 64 * ZOOM, 3)
    fine, coarse = picture[:, : 32 * ZOOM], picture[:, 32 * ZOOM :]
    assert (fine[..., 0] == 255).all() and (fine[..., 1:] == 0).all() and (coarse == 0).all()


def records_of(run_dir) -> tuple[list[dict], dict]:
    return metrics_of(run_dir), json.loads((run_dir / "test_sets_final.json").read_text())


@pytest.mark.e2e
def test_a_run_killed_after_a_checkpoint_resumes_to_the_uninterrupted_numbers(tmp_path):
    args = ["binocular", "episodes=5", "eval_every=2", "checkpoint_every=1", *TINY_RUN]
    whole_dir, run_dir = killed_run(args, tmp_path, "binocular")
    resume_killed_run(args, tmp_path)
    assert records_of(run_dir) == records_of(whole_dir)


@pytest.mark.e2e
def test_online_smoke_sweep_status_and_report(tmp_path, run_cli, smoke_sweep):
    client, runs = smoke_sweep("ch5_online_smoke", 2)
    assert "finished: 2 of 2 runs" in run_cli("plan", "sweep=ch5_online_smoke").stdout  # not the sweep's parent run
    history = client.get_metric_history(runs[0].info.run_id, "vergence_abs_error_q50")
    assert [m.step for m in history] == [0, 2, 3]  # before training, every 2 episodes and at the end
    report = tmp_path / "runs" / "ch5_online_smoke" / "report"
    findings = (report / "findings.md").read_text()
    assert "Runs finished: 2 of 2" in findings and all(f"| {f} |" in findings for f in ("F4", "F5", "F6"))
    for figure in ("fig_5_5", "fig_5_5_random_weights", "fig_5_6", "fig_5_7", "fig_5_8"):
        assert (report / f"{figure}.png").stat().st_size > 10_000, figure
    run_dir = next(p.parent for p in (tmp_path / "runs" / "ch5_online_smoke").rglob("final_agent.pt"))
    render = platform_command("render", f"run={run_dir}", "episodes=2")  # a run directory, no store
    video = subprocess.run(render, cwd=ROOT, capture_output=True, text=True, check=True).stdout
    assert "video:" in video and (run_dir / "evaluation_final.mp4").stat().st_size > 1000
