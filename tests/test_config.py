"""Config composition and validation: bad input is one line naming the key, before anything runs."""

import subprocess
from platform.build import ConfigError, validate
from platform.tracking import run_key

import pytest
from omegaconf import OmegaConf

from conftest import ROOT, platform_command


def test_default_composition_is_the_thesis_preset(composed):
    cfg = composed()
    validate(cfg)
    assert cfg.preset == "thesis" and cfg.buffer.name == "cycling"
    assert (cfg.target.timing, cfg.target.flag, cfg.target.alpha) == ("insertion", "current", "soft")
    assert cfg.agent.actor_schedule == "every_other_round"


def test_thesis_preset_has_the_original_codes_agent_and_schedule(composed):
    """Facts file, "Agent and schedule": the actor from round 1, the summed actor loss, Keras's Adam, an unclipped
    smoothed target action, ada-step's noise norm after clipping, no warm-up; for every agent."""
    for agent in ("td3", "as", "bn", "htd3"):
        cfg = composed(f"agent={agent}")
        validate(cfg)
        a, e = cfg.agent, cfg.exploration
        assert (a.actor_first_round, a.actor_loss_reduction, a.optimizer, a.clip_smoothed_action) == (
            1,
            "sum",
            "keras_adam",
            False,
        ), agent
        assert (a.schedule, a.random_warmup_steps, a.target_update, a.critic_loss, a.actor_critics) == (
            "rounds",
            0,
            "every_step",
            "huber",
            "mean",
        ), agent
        assert (a.target_smoothing_noise, e.noise, e.noise_norm) == (
            "truncated_normal",
            "truncated_normal",
            "after_clip",
        ), agent


def test_previous_defaults_hold_every_learner_key_added_later_at_its_previous_value(composed):
    from platform.tracking import KEYS_ADDED_LATER

    cfg = composed("experiment=previous_defaults", "preset=reference")  # even over the preset that changes them most
    for (group, key), previous in KEYS_ADDED_LATER.items():
        if group in ("agent", "exploration"):
            assert cfg[group][key] == previous, (group, key)
    assert (
        composed("experiment=previous_defaults").network.init == "glorot_uniform"
    )  # network.init is not a learner key here


def test_standard_preset_selects_standard_td3_options(composed):
    cfg = composed("preset=standard", "target=one_step")
    validate(cfg)
    assert cfg.buffer.name == "uniform"
    assert (cfg.target.timing, cfg.target.flag) == ("sample", "next")


@pytest.mark.parametrize(
    "overrides, key",
    [
        # measured before network.init existed, with PyTorch's initialisation (bench/results/local_budget_*)
        (("network.init=torch_default",), "704b97fd66f5e7d0"),
        (("network.init=torch_default", "agent=as"), "a407c3990c2f505a"),
        (("network.init=torch_default", "agent=bn"), "ca720959355c85ea"),
        (("network.init=torch_default", "agent=htd3"), "962fb3e98e98f5d2"),
        (
            ("network.init=torch_default", "budget.episodes=20000", "preset=standard"),
            "94ccf71c584a8d2d",
        ),  # bench/results/curve20k_standard
        # the thesis's initialisation, the default since
        ((), "e7e2a0d9816a983a"),
        (("agent=as",), "d26f84482b52ea69"),
    ],
)
def test_run_keys_of_measured_runs_are_stable(overrides, key, composed):
    """A config edit that changes these keys (a new key in a group's YAML, a renamed value) orphans every
    finished run: sweeps would rerun them and reports would not find them. Such an edit needs a migration.
    They were measured before the Chapter 6 code's world and learner details existed: experiment=previous_defaults."""
    cfg = composed("budget=local", "env.num_threads=1", "experiment=previous_defaults", *overrides)
    assert run_key(OmegaConf.to_container(cfg, resolve=True), cfg.seed) == key


def test_the_chapter6_world_has_new_run_keys(composed):
    """Without experiment=previous_defaults the world is the Chapter 6 code's: its runs must not share keys with
    the runs of the previous world; each world key alone changes the key."""
    previous = ("budget=local", "env.num_threads=1", "experiment=previous_defaults")
    key = lambda *o: run_key(OmegaConf.to_container(composed(*o), resolve=True), 0)  # noqa: E731
    assert key(*previous) == "e7e2a0d9816a983a"
    assert key("budget=local", "env.num_threads=1") != "e7e2a0d9816a983a"
    assert key(*previous, "env.buttons=sensor") != "e7e2a0d9816a983a"
    assert key(*previous, "env.buttons=mechanical") == "e7e2a0d9816a983a"


def test_demo_experiment_is_reference_td3_on_cartpole(composed):
    """experiment=demo is the run measured over seeds in bench/results/demo_reference: preset=reference (TD3 as in
    Fujimoto et al. 2018 and SB3) on dm_control cartpole-balance, both networks at 3e-4, 800 episodes."""
    cfg = composed("experiment=demo")
    assert (cfg.preset, cfg.env.name, cfg.env.task, cfg.network.name, cfg.agent.schedule) == (
        "reference",
        "dmc",
        "cartpole-balance",
        "plain",
        "interleaved",
    )
    assert (cfg.budget.episodes, cfg.network.policy_lr, cfg.network.critic_lr) == (800, 3e-4, 3e-4)
    assert cfg.tracking.experiment == "demo"
    assert run_key(OmegaConf.to_container(cfg, resolve=True), cfg.seed) == "60b6d09859f6caee"  # its seed 0, measured


def test_the_first_demo_is_the_measured_thesis_agent_run(composed):
    """experiment=demo_thesis_low_lr composes to the run measured in bench/results/demo_calibration (eval return
    320 -> 747): the thesis's default agent, low-LR policy, with the learner of that time."""
    cfg = composed("experiment=demo_thesis_low_lr")
    assert (cfg.env.name, cfg.env.task, cfg.network.policy_lr, cfg.tracking.experiment) == (
        "dmc",
        "cartpole-balance",
        1e-4,
        "demo",
    )
    assert run_key(OmegaConf.to_container(cfg, resolve=True), cfg.seed) == "a52a86b955518504"


def test_command_line_beats_preset(composed):
    cfg = composed("preset=standard", "buffer=cycling", "target.timing=insertion")
    assert cfg.buffer.name == "cycling" and cfg.target.timing == "insertion"


@pytest.mark.parametrize(
    "override,key",
    [
        ("buffer.name=nonexistent", "buffer.name"),
        ("agent.name=sac", "agent.name"),
        ("exploration.p_explore=1.5", "exploration.p_explore"),
        ("exploration.p_explore=-0.2", "exploration.p_explore"),
        ("agent.batch_size=many", "agent.batch_size"),
        ("exploration.p_explore=often", "exploration.p_explore"),
        ("target.flag=sometimes", "target.flag"),
        ("+network.dropout=0.1", "network.dropout"),
        ("network.init=xavier", "network.init"),
        ("agent.critic_loss=l1", "agent.critic_loss"),
        ("agent.optimizer=sgd", "agent.optimizer"),
        ("agent.schedule=sometimes", "agent.schedule"),
        ("agent.update_every_steps=0", "agent.update_every_steps"),
        ("agent.random_warmup_steps=-1", "agent.random_warmup_steps"),
        ("agent.actor_first_round=-1", "agent.actor_first_round"),
        ("agent.clip_smoothed_action=maybe", "agent.clip_smoothed_action"),
        ("exploration.noise=uniform", "exploration.noise"),
        ("exploration.noise_norm=never", "exploration.noise_norm"),
        ("network=plain agent=bn", "agent.bottleneck"),
        ("network=plain agent=htd3", "agent.bottleneck"),
        ("budget.episodes=0", "budget.episodes"),
        ("+env.button_radius_typo=0.1", "env.button_radius_typo"),
        ("+env.rearm_threshold=0.9", "env.rearm_threshold"),
    ],
)
def test_bad_values_are_one_line_naming_the_key(override, key, composed):
    with pytest.raises(ConfigError) as error:
        validate(composed(*override.split()))
    message = str(error.value)
    assert message.startswith(key) and "\n" not in message


@pytest.mark.e2e
def test_cli_reports_config_error_before_anything_runs(tmp_path, cli):
    out = subprocess.run(cli("exploration.p_explore=1.5"), cwd=ROOT, capture_output=True, text=True)
    assert out.returncode == 2
    assert out.stderr.strip().splitlines() == [
        "config error: exploration.p_explore: a probability must be in [0, 1], got 1.5"
    ]
    assert not (tmp_path / "runs").exists() and not (tmp_path / "mlflow.db").exists()


@pytest.mark.e2e
@pytest.mark.parametrize(
    "override, line",
    [
        (
            "launcher=nope",
            "config error: launcher: no 'nope' in conf/launcher/ (available: local, slurm, submitit_local)",
        ),
        ("budget.nope=3", "config error: budget.nope: not a key of the config (+budget.nope=... would add it)"),
    ],
)
def test_cli_reports_a_composition_error_of_a_single_run_in_one_line(tmp_path, override, line, cli):
    out = subprocess.run(cli(override), cwd=ROOT, capture_output=True, text=True)
    assert out.returncode == 2
    assert out.stderr.strip().splitlines() == [line]
    assert not (tmp_path / "runs").exists()


@pytest.mark.e2e
def test_cli_list_names_every_kind():
    out = subprocess.run(platform_command("list"), cwd=ROOT, capture_output=True, text=True, check=True)
    kinds = {line.split()[0] for line in out.stdout.splitlines()}
    assert kinds == {
        "env",
        "agent",
        "network",
        "buffer",
        "exploration",
        "target",
        "intrinsic",
        "encoder_data",
        "encoder_arch",
        "encoder_training",
    }
    assert any(line.split()[:2] == ["target", "ada_step"] for line in out.stdout.splitlines())
    buffers = [line for line in out.stdout.splitlines() if line.split()[0] == "buffer"]
    assert len(buffers) == 2 and all(line.endswith("[SeededReplayBuffer: torchrl ReplayBuffer]") for line in buffers)


def test_registry_names_the_torchrl_class_of_what_a_factory_builds():
    from torchrl.data import ReplayBuffer
    from torchrl.envs import EnvBase

    from components import registry

    for kind, base in (("buffer", ReplayBuffer), ("env", EnvBase)):
        for name, entry in registry.entries(kind).items():
            assert issubclass(entry.builds, base) and entry.torchrl_base is base, (kind, name)
    with pytest.raises(KeyError) as error:
        registry.get("buffer", "fifo")
    assert error.value.args[0] == "unknown buffer 'fifo'; registered: cycling, uniform"


@pytest.mark.e2e
def test_cfg_job_prints_the_composition():
    out = subprocess.run(
        platform_command("agent=td3", "target=one_step", "seed=3", "--cfg", "job"),
        cwd=ROOT,
        capture_output=True,
        text=True,
        check=True,
    )
    assert "seed: 3" in out.stdout and "name: one_step" in out.stdout
