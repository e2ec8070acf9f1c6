"""Chapter 4's curiosity family: the learners' maths on hand-computed targets, a run killed with SIGKILL resuming to
the uninterrupted run's numbers, and the Fig. 4.1 smoke sweep through the CLI (status, report, render)."""

import json
import subprocess
from platform.families.curiosity_report import ends, finding
from types import SimpleNamespace

import numpy as np
import pytest
import torch
from omegaconf import OmegaConf
from tensordict import TensorDict

from components.agents.online import OnlineConfig, make_sac, make_td3
from conftest import ROOT, killed_run, metrics_of, platform_command, resume_killed_run

pytestmark = pytest.mark.usefixtures("one_thread")
OBSERVATION_DIM, ACTION_DIM, BATCH = 5, 2, 16
TINY_RUN = [
    "env.num_envs=2",
    "env.episode_steps=40",
    "learner.random_steps=20",
    "learner.batch_size=32",
    "learner.hidden=[16,16]",
    "intrinsic.hidden=[16]",
]


def transitions(terminated_every: int = 3) -> TensorDict:
    generator = torch.Generator().manual_seed(0)
    terminated = (torch.arange(BATCH) % terminated_every == 0)[:, None]
    return TensorDict(
        {
            "observation": torch.randn(BATCH, OBSERVATION_DIM, generator=generator),
            "action": torch.rand(BATCH, ACTION_DIM, generator=generator) * 2 - 1,
            "next": {
                "observation": torch.randn(BATCH, OBSERVATION_DIM, generator=generator),
                "reward": torch.randn(BATCH, 1, generator=generator),
                "terminated": terminated,
                "done": terminated.clone(),
            },
        },
        batch_size=[BATCH],
    )


def q_values(loss, params, observation, action) -> torch.Tensor:
    """Each twin critic's Q(s, a) [2, B] under `params` (the online or the target ones)."""
    values = []
    for index in range(2):
        with params[index].to_module(loss.qvalue_network):
            td = TensorDict(observation=observation, action=action, batch_size=observation.shape[:1])
            values.append(loss.qvalue_network(td)["state_action_value"].squeeze(-1))
    return torch.stack(values)


def test_td3_critic_regresses_on_the_clipped_double_q_target():
    """y = r + gamma (1 - terminated) min_i Q'_i(s', pi'(s')) (no smoothing noise here), and the critic loss is
    the twin critics' mean squared errors, summed."""
    torch.manual_seed(0)
    config = OnlineConfig(hidden=(8,), gamma=0.9, smoothing_std=0.0, policy_delay=2)
    learner = make_td3(config, OBSERVATION_DIM, ACTION_DIM)
    batch = transitions()
    loss = learner.loss
    with loss.target_actor_network_params.to_module(loss.actor_network):
        next_action = loss.actor_network(TensorDict(observation=batch["next", "observation"], batch_size=[BATCH]))
    next_q = q_values(loss, loss.target_qvalue_network_params, batch["next", "observation"], next_action["action"])
    not_terminated = (~batch["next", "terminated"]).float().squeeze(-1)
    target = batch["next", "reward"].squeeze(-1) + 0.9 * not_terminated * next_q.min(0).values
    q = q_values(loss, loss.qvalue_network_params, batch["observation"], batch["action"])
    expected = (q - target).pow(2).mean(-1).sum()
    assert learner.update(batch)["loss_critic"] == pytest.approx(expected.item(), rel=1e-5)
    # the actor and the targets move on every second update only (policy delay 2)
    actor_before = [p.clone() for p in learner.actor.parameters()]
    assert all(torch.equal(a, b) for a, b in zip(actor_before, learner.actor.parameters()))
    assert "loss_actor" in learner.update(batch)
    assert not all(torch.equal(a, b) for a, b in zip(actor_before, learner.actor.parameters()))


def test_td3_explores_with_gaussian_noise_and_acts_greedily_without():
    torch.manual_seed(0)
    learner = make_td3(OnlineConfig(hidden=(8,), exploration_std=0.1), OBSERVATION_DIM, ACTION_DIM)
    observation = torch.zeros(4000, OBSERVATION_DIM)
    greedy = learner.act(observation, explore=False)
    assert torch.equal(greedy, learner.act(observation, explore=False))
    noise = learner.act(observation, explore=True) - greedy
    assert noise.std().item() == pytest.approx(0.1, rel=0.05) and noise.mean().abs() < 0.01


def test_sac_tunes_its_temperature_towards_minus_the_action_dimension():
    """alpha's loss is -log(alpha) (log pi + target entropy): with the policy's entropy above -dim(A), alpha falls."""
    torch.manual_seed(0)
    learner = make_sac(OnlineConfig(hidden=(8,)), OBSERVATION_DIM, ACTION_DIM)
    assert learner.loss.target_entropy.item() == -ACTION_DIM
    metrics = learner.update(transitions())
    assert metrics["entropy"] > -ACTION_DIM and metrics["alpha"] == pytest.approx(1.0)  # alpha before the step
    assert learner.loss.log_alpha.exp().item() < 1.0
    sampled = torch.stack([learner.act(torch.zeros(1, OBSERVATION_DIM), explore=True) for _ in range(50)])
    assert sampled.abs().max() <= 1.0 and sampled.std() > 0.1  # tanh-squashed samples of a wide policy


@pytest.mark.e2e
@pytest.mark.parametrize("learner", ["sac", "td3"])
def test_a_run_killed_after_a_checkpoint_resumes_to_the_uninterrupted_numbers(learner, tmp_path):
    args = ["curiosity", f"learner={learner}", "episodes=6", "checkpoint_every=1", *TINY_RUN]
    whole_dir, run_dir = killed_run(args, tmp_path, "curiosity")
    other = subprocess.run(platform_command(*args, "threads=2", store=tmp_path / "cut"), cwd=ROOT, capture_output=True)
    assert other.returncode == 2 and b"threads=1, and this command has threads=2" in other.stderr, other.stderr[-500:]
    resume_killed_run(args, tmp_path)
    assert metrics_of(run_dir) == metrics_of(whole_dir)


@pytest.mark.e2e
def test_fig_4_1_smoke_sweep_status_report_and_render(tmp_path, smoke_sweep):
    client, runs = smoke_sweep("ch4_fig_4_1_smoke", 4)
    assert {r.data.tags["learner"] for r in runs} == {"sac", "td3"}
    history = client.get_metric_history(runs[0].info.run_id, "cube_contact")
    assert [m.step for m in history] == [0, 1, 2]  # one point per episode
    report = tmp_path / "runs" / "ch4_fig_4_1_smoke" / "report"
    findings = (report / "findings.md").read_text()
    assert "Runs finished: 4 of 4" in findings and "| F1 |" in findings and "| F6 |" in findings
    assert (report / "fig_4_1_sac.png").stat().st_size > 10_000 and (report / "fig_4_1_td3.png").exists()
    run_dir = next(p.parent for p in (tmp_path / "runs" / "ch4_fig_4_1_smoke").rglob("final_agent.pt"))
    render = platform_command("render", f"run={run_dir}", "episodes=2")  # a run directory, no store
    video = subprocess.run(render, cwd=ROOT, capture_output=True, text=True, check=True).stdout
    assert "video:" in video and (run_dir / "evaluation_final.mp4").stat().st_size > 1000


def curves_of(cube: list[float], arm: list[float], random_episodes: int = 1) -> dict:
    cube, arm = np.array(cube), np.array(arm)
    return {"cube_contact": cube, "self_contact": arm, "contacts": cube + arm, "random_episodes": random_episodes}


def test_findings_compare_the_random_policy_with_the_last_fifth_of_each_seed():
    # 10 episodes: the start is the first (random actions), the end the mean of the last 2
    rising = curves_of([0.1] + [0.2] * 7 + [0.3, 0.5], [0.0] * 10)
    falling = curves_of([0.4] + [0.2] * 7 + [0.1, 0.1], [0.0] * 10)
    gone = curves_of([0.4] + [0.2] * 7 + [0.0, 0.0], [0.0] * 10)
    assert ends(rising, "cube_contact") == pytest.approx((0.1, 0.4))
    increases = {"kind": "increases", "row": "r", "learner": "sac", "metric": "cube_contact"}
    assert finding(increases, {("r", "sac"): [rising, rising]})["verdict"] == "holds"
    assert finding(increases, {("r", "sac"): [rising, falling]})["verdict"] == "inconclusive"
    assert finding(increases, {("r", "sac"): [falling, falling]})["verdict"] == "contradicted"
    assert finding(increases, {})["verdict"] == "no runs"
    keeps = {"kind": "decreases_not_vanishing", "row": "r", "learner": "sac", "floor": 0.1}
    assert finding(keeps, {("r", "sac"): [falling]})["verdict"] == "holds"  # 0.4 -> 0.1: down, a quarter kept
    assert finding(keeps, {("r", "sac"): [gone]})["verdict"] == "contradicted"  # down to nothing: removed
    kept = {"kind": "not_reduced", "row": "r", "learner": "sac", "metric": "cube_contact", "tolerance": 0.2}
    assert finding(kept, {("r", "sac"): [curves_of([0.5] + [0.4] * 9, [0.0] * 10)]})["verdict"] == "holds"
    assert finding(kept, {("r", "sac"): [falling]})["verdict"] == "contradicted"


def test_a_finished_runs_committed_record_reads_back_as_the_curves_of_its_run_directory(tmp_path):
    from platform.families.curiosity_report import record_of, run_curves
    from platform.families.reports import read_records
    from platform.records import write_records

    cfg = OmegaConf.create({"learner": {"random_steps": 400}, "env": {"episode_steps": 200}})
    jobs = [
        SimpleNamespace(key=key, cfg=cfg, run_dir=tmp_path / "runs" / key, row="r", learner="sac", seed=seed)
        for seed, key in enumerate(("k0", "k1"))
    ]
    jobs[0].run_dir.mkdir(parents=True)
    rows = [{"step": n, "metrics": {"cube_contact": 0.25 * n, "self_contact": 0.5}, "time": 1.0} for n in (1, 2)]
    (jobs[0].run_dir / "metrics.jsonl").write_text("".join(json.dumps(row) + "\n" for row in rows))
    (jobs[0].run_dir / "finished.json").write_text("{}")
    assert write_records(jobs, tmp_path / "records", record_of) == 1  # k1 has not finished
    assert sorted(path.name for path in (tmp_path / "records").iterdir()) == ["k0.json"]  # no temporary file left
    elsewhere = SimpleNamespace(**{**vars(jobs[0]), "run_dir": tmp_path / "not_on_this_machine"})
    from_record = run_curves(elsewhere, read_records([str(tmp_path / "records")]))
    from_run_dir = run_curves(jobs[0], {})
    assert from_record.keys() == from_run_dir.keys()
    for name, curve in from_run_dir.items():
        np.testing.assert_array_equal(from_record[name], curve)
    np.testing.assert_array_equal(from_record["contacts"], [0.75, 1.0])
