"""platform.render: real MuJoCo rendering (EGL), a real agent, real MP4/GIF files read back."""

import subprocess
import sys
from platform import frames, render
from platform.build import build_agent, build_env

import imageio.v3 as iio
import numpy as np
import pytest
import torch
from omegaconf import OmegaConf

from conftest import ROOT, compose_config, platform_command

SMALL = (96, 72)  # one world's picture, px


def composed(*overrides):
    return compose_config("threads=1", *overrides)


def fresh_agent_state(cfg):
    torch.manual_seed(0)
    env = build_env(cfg, seed=0)
    agent = build_agent(cfg, env.obs_dim, env.goal_dim, env.action_dim)
    env.close()
    return agent.state_dict()


@pytest.fixture(scope="module")
def arm_run(tmp_path_factory):
    """A run directory as a run leaves it (config.yaml, final_agent.pt), with an untrained agent."""
    cfg = composed("env.num_envs=2")
    run_dir = tmp_path_factory.mktemp("run")
    (run_dir / "config.yaml").write_text(OmegaConf.to_yaml(cfg, resolve=True))
    torch.save(fresh_agent_state(cfg), run_dir / render.FINAL_AGENT)
    return run_dir, cfg


def picture(frame, index=0, size=SMALL):
    """World `index`'s picture in a tiled frame (without its caption)."""
    width, height = size
    columns = frame.shape[1] // width
    row, column = divmod(index, columns)
    top = row * (height + frames.CAPTION_HEIGHT)
    return frame[top : top + height, column * width : (column + 1) * width].astype(float)


def test_video_has_a_frame_per_step_the_tiled_size_and_shows_the_arm_move(arm_run, tmp_path):
    run_dir, cfg = arm_run
    filmed = render.film(cfg, torch.load(run_dir / render.FINAL_AGENT), episodes=3, size=SMALL, max_steps=6)
    assert len(filmed.frames) == 7  # before the first action, then after each of 6 control steps
    # 3 worlds tile as 2 x 2, each picture with its caption strip under it
    assert filmed.frames[0].shape == (2 * (SMALL[1] + frames.CAPTION_HEIGHT), 2 * SMALL[0], 3)
    assert filmed.fps == pytest.approx(render.SPEED_UP / 0.2)
    assert not filmed.frames[0][SMALL[1] + frames.CAPTION_HEIGHT :, SMALL[0] :].any()  # the 4th place stays empty

    path = render.write_video(filmed.frames, tmp_path / "v.mp4", fps=filmed.fps)
    assert path.suffix == ".mp4" and path.stat().st_size > 1000
    decoded = iio.imread(path)
    assert decoded.shape == (7, *filmed.frames[0].shape)

    moved = np.abs(filmed.poses[6][0] - filmed.poses[0][0]).max()
    assert moved > 0.05, "the untrained policy should move the arm within 6 steps"
    changed = (np.abs(picture(decoded[6]) - picture(decoded[0])).max(axis=-1) > 40).sum()  # pixels, past H.264's noise
    assert changed > 30, f"the arm moved by {moved:.2f} rad but only {changed} pixels changed"
    assert (
        np.array_equal(
            filmed.frames[1][SMALL[1] : SMALL[1] + frames.CAPTION_HEIGHT],  # step 1's caption is not step 0's
            filmed.frames[0][SMALL[1] : SMALL[1] + frames.CAPTION_HEIGHT],
        )
        is False
    )


def test_the_same_pose_gives_the_same_picture_and_another_pose_another():
    env = build_env(composed("env.num_envs=1"), seed=0)
    env.reset()
    first = env.render(0, *SMALL)
    assert np.array_equal(first, env.render(0, *SMALL))  # a picture depends on the state only
    qpos = env.worlds.qpos.copy()
    qpos[0, env.layout.arm_qpos[0]] += 0.8  # turn the base joint
    env.worlds.set(qpos, np.zeros_like(env.worlds.qvel))
    assert np.abs(env.render(0, *SMALL).astype(float) - first).mean() > 1.0
    env.close()


def test_caption_shows_the_goal_in_the_button_colours():
    from components.envs.arm_buttons.model import OFF_RGBA, ON_RGBA

    frame = frames.annotate(np.zeros((72, 96, 3), np.uint8), ["step 1/150"], goal=np.array([True, False]))
    assert frame.shape == (72 + frames.CAPTION_HEIGHT, 96, 3)
    caption = frame[72:].reshape(-1, 3)
    for rgba in (ON_RGBA, OFF_RGBA):
        assert (caption == frames._rgb(rgba)).all(axis=1).sum() > 100  # a 12 x 12 square of that colour


def test_dm_control_task_is_filmed_with_its_own_camera():
    cfg = composed("env=dmc", "env.task=cartpole-balance", "env.action_repeat=4", "env.num_envs=1")
    filmed = render.film(cfg, fresh_agent_state(cfg), episodes=2, size=SMALL, max_steps=3)
    assert len(filmed.frames) == 4 and filmed.frames[0].shape == (SMALL[1] + frames.CAPTION_HEIGHT, 2 * SMALL[0], 3)
    assert filmed.poses == [None] * 4
    assert picture(filmed.frames[0]).std() > 5  # a scene, not a blank picture


def test_gif_when_ffmpeg_is_not_installed(tmp_path, monkeypatch):
    monkeypatch.setitem(sys.modules, "imageio_ffmpeg", None)  # as if the wheel were absent: import fails
    frames = [np.full((16, 24, 3), value, np.uint8) for value in (0, 128, 255)]
    path = render.write_video(frames, tmp_path / "v.mp4", fps=10)
    assert path.name == "v.gif"
    assert iio.imread(path).shape[:3] == (3, 16, 24)


@pytest.mark.e2e
def test_render_command_writes_the_file_and_refuses_bad_input(arm_run, tmp_path):
    run_dir, _ = arm_run
    out = tmp_path / "clip.mp4"
    done = subprocess.run(
        platform_command("render", f"run={run_dir}", "episodes=2", "steps=3", f"out={out}"),
        cwd=ROOT,
        capture_output=True,
        text=True,
    )
    assert done.returncode == 0, done.stderr[-2000:]
    assert f"video: {out}" in done.stdout
    assert iio.imread(out).shape == (4, 240 + frames.CAPTION_HEIGHT, 640, 3)  # 2 worlds side by side at 320 x 240
    assert (
        "OpenGL_accelerate" not in done.stdout + done.stderr
        and "MuJoCo library version" not in done.stdout + done.stderr
    )
    for args, message in (
        (["checkpoint=best"], "config error: checkpoint: expected one of final, latest"),
        (["checkpoint=latest"], "config error: checkpoint: no "),
        (["episodes=0"], "config error: episodes: expected a positive int"),
        ([], None),
    ):
        command = platform_command("render", *(args if message else []), *([f"run={run_dir}"] if message else []))
        refused = subprocess.run(command, cwd=ROOT, capture_output=True, text=True)
        expected = message or "config error: run: name a run directory"
        assert refused.returncode == 2 and refused.stderr.strip().splitlines() == [refused.stderr.strip()], (
            refused.stderr
        )
        assert refused.stderr.startswith(expected), refused.stderr


def test_a_gpu_runs_agent_films_on_a_machine_without_one(arm_run):
    """A run trained with device=cuda, filmed on a CPU node: its config names cuda and its generator states are
    CUDA's (Philox: 16 bytes), which no CPU generator takes. Filming builds the agent on the CPU and restores
    the networks only, so the film is the same as the CPU agent's."""
    run_dir, cfg = arm_run
    state = torch.load(run_dir / render.FINAL_AGENT)
    on_gpu = {
        key: torch.zeros(16, dtype=torch.uint8) if key.endswith("_generator") else value for key, value in state.items()
    }
    gpu_cfg = OmegaConf.merge(cfg, {"device": "cuda"})
    filmed = render.film(gpu_cfg, on_gpu, episodes=1, size=SMALL, max_steps=2)
    reference = render.film(cfg, state, episodes=1, size=SMALL, max_steps=2)
    assert all(np.array_equal(a, b) for a, b in zip(filmed.frames, reference.frames)) and len(filmed.frames) == 3
