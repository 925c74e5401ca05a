"""The compiled per-step kernel does exactly what the numpy kinematics and reward do."""

from __future__ import annotations

import numpy as np
import pytest

from sila_core.env import MAX_OBS_VELOCITY, EnvConfig, ImitationEnv
from sila_core.env.reward import FIXED_ROOT_ERROR, TERMS, RewardConfig, imitation_reward
from sila_core.env.step_kernel import StepKernel
from sila_core.model.kinematics import FingerChains, HandKinematics
from sila_core.motion import random_motion


def test_kernel_matches_numpy_kinematics_and_reward() -> None:
    rng = np.random.default_rng(0)
    fk, cfg = HandKinematics(), RewardConfig()
    kernel = StepKernel(FingerChains(), cfg.scales, cfg.weights, FIXED_ROOT_ERROR, MAX_OBS_VELOCITY)
    for _ in range(50):
        q, ref = rng.uniform(0, 2, 15), rng.uniform(0, 2, 15)
        qd, ref_v = rng.normal(0, 3, 15), rng.normal(0, 3, 15)
        total, errors, values, pos, quats, ref_pos, obs = kernel(q, qd, ref, ref_v, 0.25)
        poses = fk.forward(q)
        np_pos, np_quats = poses.positions, poses.quaternions[:15]
        np.testing.assert_allclose(pos, np_pos, atol=1e-12)
        np.testing.assert_allclose(quats[:15], np_quats, atol=1e-12)
        np.testing.assert_allclose(quats[15:], np_quats[2::3], atol=1e-12)
        np.testing.assert_allclose(quats[15:], poses.quaternions[15:], atol=1e-12)
        np.testing.assert_allclose(ref_pos[15:], fk.fingertips(ref), atol=1e-12)
        terms = imitation_reward(q, qd, pos[15:], ref, ref_v, fk.fingertips(ref), cfg)
        assert total == pytest.approx(terms.total, rel=1e-12)
        for k, name in enumerate(TERMS):
            assert errors[k] == pytest.approx(terms.errors[name], rel=1e-9, abs=1e-15)
            assert values[k] == pytest.approx(terms.values[name], rel=1e-9)
        expected_obs = np.concatenate([[0.25], q, np.clip(qd, -MAX_OBS_VELOCITY, MAX_OBS_VELOCITY),
                                       np_pos.ravel(), np_quats.ravel()]).astype(np.float32)
        np.testing.assert_array_equal(obs, expected_obs)


def test_env_reward_equals_the_reward_module_on_a_rollout() -> None:
    motion = random_motion(4)
    env = ImitationEnv(motion, EnvConfig())
    env.reset(seed=1)
    fk = HandKinematics()
    rng = np.random.default_rng(2)
    for _ in range(30):
        _, reward, _, _, info = env.step(rng.uniform(-1, 1, 15).astype(np.float32))
        state = env.sim.state()  # PyBullet's own link states, not the kernel's
        ref_pose, ref_vel = motion.sample(env.time)
        terms = imitation_reward(state.angles, state.velocities, state.fingertips, ref_pose, ref_vel,
                                 fk.fingertips(ref_pose), env.config.reward)
        assert reward == pytest.approx(terms.total, rel=1e-6)
        assert info["error_end_effector"] == pytest.approx(terms.errors["end_effector"], rel=1e-4, abs=1e-10)
    env.close()
