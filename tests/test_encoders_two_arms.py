"""The two-arm data of section 3.3.6 (real MuJoCo, EGL frames) and options 1 and 2's architectures A and C on it."""

import dataclasses
from platform.build import ConfigError
from platform.families.encoders import components, compose_job, job_identity, run_job

import numpy as np
import pytest
import torch
from mlflow import MlflowClient

from components.encoders import realistic_training
from components.encoders.architectures import cross_modality, joint_encoding, pretrained_vision, source_decoding
from components.encoders.realistic import FIRST_CAMERA, two_arms_data
from components.encoders.realistic_training import CODE_V, VisionAutoencoder, train_and_read_out
from components.encoders.training import adam


@pytest.fixture(scope="module")
def spec(tmp_path_factory):
    return two_arms_data(size=24, test_size=8, seed=3, cache_dir=str(tmp_path_factory.mktemp("cache")))


def test_frames_proprioception_and_targets(spec):
    data = spec.load()
    assert data.frames.shape == (32, 3, 32, 64)
    assert data.frames.min() >= -1 and data.frames.max() <= 1 and data.frames.std() > 0.05  # something is drawn
    # proprioception is the right arm's positions and velocities, z-scored like the targets' pos_r, vel_r
    torch.testing.assert_close(data.proprio, data.targets[:, 17:31])
    assert data.targets.shape == (32, 34)
    train = data.targets[:-8]
    torch.testing.assert_close(train.mean(0), torch.zeros(34), atol=1e-5, rtol=0)
    # the two arms differ (independent poses), and both appear: the frame's halves change between samples
    assert not torch.allclose(data.targets[:, 0:7], data.targets[:, 17:24])
    left, right = data.frames[..., :32], data.frames[..., 32:]
    assert left.std(dim=0).mean() > 0.01 and right.std(dim=0).mean() > 0.01
    assert data.seconds_per_frame > 0


def test_dataset_is_cached_under_its_parameters(spec):
    path = next(iter(__import__("pathlib").Path(spec.cache_dir).glob("*.npz")))
    assert path.name == "two_arms_n24_test8_seed3_sep1.2_pose0.5_cam1.7_0.95_fovy45_32x64.npz"
    first, again = spec.load(), spec.load()
    torch.testing.assert_close(first.frames, again.frames)
    far = dataclasses.replace(spec, camera=FIRST_CAMERA)  # the first datasets' files keep their names
    assert far.name == "two_arms_n24_test8_seed3_sep1.2_pose0.5_32x64"


def test_standardized_frames_have_unit_pixel_variance_and_errors_in_pixel_units(spec):
    """Not the thesis's option: the frames minus the training mean frame, over one pixel std; frame errors are still
    reported in [-1, 1] pixel units, so a z-scored run's figures read as a raw one's."""
    raw = spec.load()
    z = dataclasses.replace(spec, standardize_frames=True).load()
    assert raw.frame_scale == 1.0 and z.frame_scale > 0
    train = slice(0, -spec.test_size)
    torch.testing.assert_close(z.frames[train].mean(dim=0), torch.zeros(3, 32, 64), atol=1e-5, rtol=0)
    assert z.frames[train].var(dim=0).mean().item() == pytest.approx(1.0, rel=1e-4)
    torch.testing.assert_close(z.frames * z.frame_scale + raw.frames[train].mean(dim=0), raw.frames, atol=1e-5, rtol=0)
    torch.testing.assert_close(z.proprio, raw.proprio)  # only the frames change
    # the same reconstruction error in both units: the mean frame's, hand-computed on the raw pixels
    mean_frame = raw.frames[train].mean(dim=0)
    by_hand = ((raw.frames - mean_frame) ** 2).mean(dim=1).mean(dim=0)
    in_pixels = realistic_training.half_frame_errors(torch.zeros_like(z.frames), z.frames, z.frame_scale)
    assert in_pixels["frame_left"] == pytest.approx(float(by_hand[:, :32].mean()), rel=1e-4)
    assert in_pixels["frame_right"] == pytest.approx(float(by_hand[:, 32:].mean()), rel=1e-4)


def test_the_nearer_camera_sees_the_same_poses_larger(spec):
    """The same arm poses through the first camera (3.4 m, 40 deg) and the default one (1.7 m, 45 deg): the image
    scale grows by 3.4 / 1.7 * tan 20 / tan 22.5 = 1.76, so the pixels the arms cross grow by about 1.76^2 = 3.1."""
    near = spec.load()
    far = dataclasses.replace(spec, camera=FIRST_CAMERA).load()
    torch.testing.assert_close(near.targets, far.targets)  # same seed, same poses: only the camera differs

    def varying_pixels(frames):  # pixels that an arm crosses in some frame
        return (frames.std(dim=0).amax(dim=0) > 0.1).float().mean()

    ratio = varying_pixels(near.frames) / varying_pixels(far.frames)
    assert 2.5 < ratio < 3.7, ratio


def test_option_1_runs_for_a_and_c_and_refuses_b(spec):
    for architecture in (joint_encoding(), cross_modality()):
        result = train_and_read_out(spec, architecture, [0], [3], adam(batches=2, batch_size=8))[(0, 3)]
        assert {"r_pos_l", "r_vel_l", "r_ee_l", "r_pos_r", "r_vel_r", "r_ee_r", "frame_left", "frame_right"} <= set(
            result
        )
        assert np.array(result["error_map"]).shape == (32, 64)
    with pytest.raises(ValueError, match="^encoders_arch.name: .*architecture B"):
        train_and_read_out(spec, source_decoding(), [0], [3], adam(batches=2, batch_size=8))


def test_option_2_encodes_the_frozen_pretrained_code(spec, monkeypatch):
    """Option 2: the joint encoder's visual input is exactly the pretrained autoencoder's code of the frames,
    and joint training (and C's predictors, and the readout) leaves that autoencoder bit for bit unchanged."""
    option_2 = dataclasses.replace(spec, vision=pretrained_vision())
    frames = option_2.load().split("train")[0]
    pretrained, seen = [], []

    def pretrain(*args):
        autoencoder = real_pretrain(*args)
        pretrained.append((autoencoder, {k: v.clone() for k, v in autoencoder.state_dict().items()}))
        return autoencoder

    def encode(self, v, p):
        seen.append(v.clone())
        return real_encode(self, v, p)

    real_pretrain, real_encode = realistic_training.pretrain_vision, realistic_training.JointAutoencoder.encode
    monkeypatch.setattr(realistic_training, "pretrain_vision", pretrain)
    monkeypatch.setattr(realistic_training.JointAutoencoder, "encode", encode)
    result = train_and_read_out(option_2, joint_encoding(), [0], [3, 5], adam(batches=4, batch_size=8))
    ((autoencoder, before),) = pretrained
    after = autoencoder.state_dict()
    assert all(torch.equal(after[k], before[k]) for k in before)
    assert not any(p.requires_grad for p in autoencoder.parameters())
    torch.manual_seed(0)
    untrained = VisionAutoencoder().state_dict()
    assert not all(torch.equal(untrained[k], before[k]) for k in before)  # it was pretrained before it was frozen
    with torch.no_grad():
        code = autoencoder.encoder(frames)
    assert code.shape == (24, CODE_V) and all(v.shape[1] == CODE_V for v in seen)
    assert any(v.shape == code.shape and torch.equal(v, code) for v in seen)  # the whole training set's codes
    assert {"pretrained_frame_left", "pretrained_frame_right", "frame_left"} <= set(result[(0, 5)])
    c = train_and_read_out(option_2, cross_modality(), [0], [3], adam(batches=2, batch_size=8))[(0, 3)]
    assert np.array(c["error_map"]).shape == (32, 64)


def test_a_job_killed_after_a_seed_resumes_at_the_next_and_gives_the_uninterrupted_results(
    spec, tmp_path, monkeypatch, tracking_store
):
    """A two-arm job trains seed by seed and keeps each seed's results as it finishes: a job that dies in its
    second seed trains only that seed when run again, and ends with the results of a job that never died."""

    def job(folder: str):
        data = [f"encoders_data.{k}={getattr(spec, k)}" for k in ("size", "test_size", "seed", "cache_dir")]
        budget = ["encoders_training=smoke", "encoders_training.batch_size=8", "d_z=[2,3]", "repetitions=2"]
        where = [f"output_dir={tmp_path / folder}", f"tracking.uri={tracking_store}", f"tracking.experiment={folder}"]
        return compose_job(["encoders_data=two_arms", *data, "encoders_arch=A", *budget, *where])

    real, trained = realistic_training.train_and_read_out, []

    def dies_in_seed_1(spec, architecture, seeds, d_zs, schedule):
        trained.append(list(seeds))
        if 1 in seeds:
            raise KeyboardInterrupt  # as a kill would stop it: nothing after this point runs
        return real(spec, architecture, seeds, d_zs, schedule)

    monkeypatch.setattr(realistic_training, "train_and_read_out", dies_in_seed_1)
    with pytest.raises(KeyboardInterrupt):
        run_job(job("killed"))
    assert trained == [[0], [1]]
    monkeypatch.setattr(realistic_training, "train_and_read_out", lambda *a: trained.append(list(a[2])) or real(*a))
    resumed = run_job(job("killed"))
    assert trained[2:] == [[1]]  # seed 0 was kept, not trained again
    whole = run_job(job("whole"))
    assert resumed["results"] == whole["results"] and set(whole["results"]) == {"0,2", "0,3", "1,2", "1,3"}
    damaged = job("damaged")
    run_dir = job_identity(damaged)[1]
    run_dir.mkdir(parents=True)
    (run_dir / "partial.json").write_text('{"seconds": 1.0, "resu')
    with pytest.raises(ConfigError, match=r"partial\.json: damaged \(JSONDecodeError: .*\); delete it to start"):
        run_job(damaged)
    assert not (run_dir / "config.yaml").exists()  # refused before its tracker (and its MLflow run) started


def test_bad_two_arms_config_is_one_line():
    with pytest.raises(ConfigError, match=r"^encoders_data\.pose_fraction: expected a float in \(0, 1\]"):
        components(compose_job(["encoders_data=two_arms", "encoders_data.pose_fraction=2.0"]))
    with pytest.raises(ConfigError, match=r"^encoders_data\.vision: unknown 'dense' \(choices: conv, pretrained\)$"):
        components(compose_job(["encoders_data=two_arms", "encoders_data.vision=dense"]))
    with pytest.raises(ConfigError, match=r"^encoders_data\.fovy: expected an angle in \(0, 180\) deg, got 180$"):
        components(compose_job(["encoders_data=two_arms", "encoders_data.fovy=180"]))
    with pytest.raises(ConfigError, match=r"^encoders_data\.standardize_frames: expected bool, got str 'yes'$"):
        components(compose_job(["encoders_data=two_arms", "encoders_data.standardize_frames=yes"]))


@pytest.mark.slow
@pytest.mark.e2e
def test_two_arms_smoke_sweep_through_the_cli(tmp_path, run_cli):
    done = run_cli("sweep=ch3_two_arms_smoke", f"encoders_data.cache_dir={tmp_path}/cache")
    assert "2 runs, 0 finished, 2 to run" in done.stdout
    report = tmp_path / "runs" / "ch3_two_arms_smoke" / "_report"
    assert all((report / name).stat().st_size > 5000 for name in ("fig_3_6.png", "fig_3_8.png", "fig_3_10.png"))
    control = [line for line in (report / "findings.md").read_text().splitlines() if line.startswith("| control")]
    assert len(control) == 1 and control[0].split("|")[3].strip() in ("holds", "contradicted")


def test_option_2_smoke_sweep_through_the_cli_and_mlflow(spec, tmp_path, run_cli, tracking_uri):
    data = [f"encoders_data.{k}={getattr(spec, k)}" for k in ("size", "test_size", "seed", "cache_dir")]
    done = run_cli("sweep=ch3_two_arms_option2_smoke", *data)  # the frames the module has rendered already
    assert "2 runs, 0 finished, 2 to run" in done.stdout
    client = MlflowClient(tracking_uri)
    runs = client.search_runs([client.get_experiment_by_name("ch3_two_arms_option2_smoke").experiment_id])
    children = [r for r in runs if r.data.tags.get("kind") != "sweep"]
    assert len(children) == 2 and all(r.info.status == "FINISHED" for r in children)
    assert {r.data.params["encoders_data.vision"] for r in children} == {"pretrained"}
    history = client.get_metric_history(children[0].info.run_id, "pretrained_frame_left")
    assert sorted(m.step for m in history) == [2, 8]  # step = d_z
    report = tmp_path / "runs" / "ch3_two_arms_option2_smoke" / "_report"
    assert all((report / name).stat().st_size > 5000 for name in ("fig_3_7.png", "fig_3_9.png", "fig_3_11.png"))
