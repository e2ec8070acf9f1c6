"""What sets the arm-and-buttons world's difficulty: how often a policy that does nothing, or a uniformly random
one, toggles buttons and succeeds; and whether the arm can reach every button (scripted by inverse kinematics).
Used by bench/diagnostics/world_difficulty.py and pinned by tests/test_world_pinned.py."""

from __future__ import annotations

import mujoco
import numpy as np
import torch
from tensordict import TensorDict

GAIN = 4.0  # 1/s, joint-space P gain of the scripted motions (x 0.2 s control period < 1: no overshoot)
REACH_SEED = np.radians(
    [0, -20, 0, 110, 0, 90, 0]
)  # elbow bent, hand down: IK starts away from the upright singularity


def episode_statistics(env, policy: str, rounds: int, seed: int = 0) -> dict[str, float]:
    """`policy` is "nothing" (zero velocity commands) or "random" (uniform in [-1, 1] every step).

    Runs `rounds` synchronous episodes of all `env.num_envs` worlds. Success is reported both ways:
    at any observation including the first (thesis code) and at the last step (thesis text).
    """
    generator = torch.Generator().manual_seed(seed)
    toggles, any_toggle, success_any, success_final = [], [], [], []
    for _ in range(rounds):
        td = env.reset()
        reached = td["success"].squeeze(-1).clone()
        count = torch.zeros(env.num_envs)
        for _ in range(env.episode_steps):
            if policy == "nothing":
                action = torch.zeros(env.num_envs, env.action_dim)
            else:
                action = torch.rand(env.num_envs, env.action_dim, generator=generator) * 2 - 1
            nxt = env.step(TensorDict(action=action, batch_size=env.batch_size))["next"]
            count += nxt["toggles"].squeeze(-1)
            reached |= nxt["success"].squeeze(-1)
        toggles.append(count)
        any_toggle.append(count > 0)
        success_any.append(reached)
        success_final.append(nxt["success"].squeeze(-1))
    mean = lambda parts: torch.cat(parts).float().mean().item()  # noqa: E731
    return {
        "toggles_per_episode": mean(toggles),
        "episodes_with_a_toggle": mean(any_toggle),
        "success": mean(success_any),
        "success_final": mean(success_final),
        "episodes": rounds * env.num_envs,
    }


def solve_ik(model, layout, target, seed, iters=200):
    """Damped least squares for the tool tip at `target` with the tool pointing straight down."""
    data = mujoco.MjData(model)
    site = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, "tool_tip")
    jac_pos, jac_rot = np.zeros((3, model.nv)), np.zeros((3, model.nv))
    q = np.array(seed, float)
    for _ in range(iters):
        data.qpos[layout.arm_qpos] = q
        mujoco.mj_kinematics(model, data)
        mujoco.mj_comPos(model, data)
        mujoco.mj_jacSite(model, data, jac_pos, jac_rot, site)
        axis = data.site_xmat[site].reshape(3, 3)[:, 2]
        err = np.concatenate([target - data.site_xpos[site], 0.3 * np.cross(axis, [0, 0, -1])])
        jac = np.vstack([jac_pos[:, layout.arm_dof], 0.3 * jac_rot[:, layout.arm_dof]])
        q = q + jac.T @ np.linalg.solve(jac @ jac.T + 1e-3 * np.eye(6), err)
        q = np.clip(q, -0.98 * layout.joint_range, 0.98 * layout.joint_range)
    if np.linalg.norm(target - data.site_xpos[site]) >= 1e-3:
        raise ValueError(f"IK did not reach {target}")
    return q


def drive(env, target, steps):
    """P-control every world towards joint targets [N, 7]; return toggles [N, K] summed over the steps."""
    lay = env.layout
    toggles = np.zeros(env.latches.state.shape, dtype=int)
    for _ in range(steps):
        action = np.clip(GAIN * (target - env.worlds.qpos[:, lay.arm_qpos]) / lay.velocity_limit, -1, 1)
        toggles += env.latches.update(env.worlds.step(action * lay.velocity_limit)[0])
    return toggles


def reach_seed(x, y):
    """IK seed facing (x, y); behind the base: face away and reach backwards (mirror J2, J4, J6)."""
    seed, heading = REACH_SEED.copy(), np.arctan2(y, x)
    if abs(heading) > np.pi / 2:
        heading -= np.copysign(np.pi, heading)
        seed[[1, 3, 5]] *= -1
    seed[0] = heading
    return seed


def band_poses(env):
    """Per sensor button: joint targets with the tool pointing down, its lowest point 0.15 m over the band's
    top ("over"), and in the middle of the band ("touch")."""
    spec, lay = env.world_spec, env.layout
    lowest = np.mean(spec.sensor_z)
    over, touch = [], []
    for item in spec.actuators:
        x, y, _ = item["position"]
        over.append(
            solve_ik(env.model, lay, np.array([x, y, spec.sensor_z[1] + 0.15 + spec.tool_radius]), reach_seed(x, y))
        )
        touch.append(solve_ik(env.model, lay, np.array([x, y, lowest + spec.tool_radius]), over[-1]))
    return np.array(over), np.array(touch)


def buttons_reached(env) -> list[bool]:
    """Whether the arm, from home, toggles button i exactly once in world i (and no other) when driven into its
    sensing band (sensor buttons) by inverse kinematics; needs env.num_envs == number of buttons."""
    env.reset()
    over, touch = band_poses(env)
    drive(env, over, 20)
    toggles = drive(env, touch, 20)
    return [bool(toggles[i, i] == 1 and toggles[i].sum() == 1) for i in range(len(toggles))]
