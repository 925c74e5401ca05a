"""Policy input feature sets (sila_core.learning.features): shapes, contents and the env contract."""

from __future__ import annotations

import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

from sila_core.env import OBS_SIZE, EnvConfig, ImitationEnv
from sila_core.learning.features import FEATURE_SETS, FeatureWrapper, observation_layout, observation_size
from sila_core.model.hand import NUM_JOINTS
from sila_core.motion import load_motion, shipped_motion_path


@pytest.fixture(scope="module")
def motion():
    return load_motion(shipped_motion_path("A"))


@pytest.mark.parametrize("features", [f for f in FEATURE_SETS if f != "none"])
def test_wrapped_env_passes_gymnasium_checks(motion, features: str) -> None:
    env = FeatureWrapper(ImitationEnv(motion, EnvConfig(episode_steps=50)), features)
    check_env(env, skip_render_check=True)
    obs, _ = env.reset(seed=0)
    assert obs.shape == env.observation_space.shape == (observation_size(features),)


def test_tracking_holds_phase_velocities_and_the_reference_vectors(motion) -> None:
    raw = ImitationEnv(motion, EnvConfig(episode_steps=50))
    env = FeatureWrapper(raw, "tracking")
    env.reset(seed=3)
    for _ in range(5):
        obs, *_ = env.step(env.action_space.sample())
    q, qd = raw.sim.joint_state()
    ref_pose, ref_vel = motion.sample(raw.time + raw.dt)
    assert obs.shape == (1 + 3 * NUM_JOINTS,)
    assert obs[0] == pytest.approx(motion.phase(raw.time), abs=1e-6)
    np.testing.assert_allclose(obs[1:16], qd, atol=1e-5)
    np.testing.assert_allclose(obs[16:31], ref_pose - q, atol=1e-5)
    np.testing.assert_allclose(obs[31:46], ref_vel, atol=1e-5)


def test_layouts_name_each_feature_set_apart() -> None:
    layouts = {observation_layout(f) for f in FEATURE_SETS}
    assert len(layouts) == len(FEATURE_SETS)
    assert observation_size("none") == OBS_SIZE and observation_size("tracking") == 1 + 3 * NUM_JOINTS


def test_phase_fourier_is_the_observation_then_the_phase_on_a_fourier_basis(motion) -> None:
    from sila_core.learning.features import PHASE_FREQUENCIES

    raw = ImitationEnv(motion, EnvConfig(episode_steps=50))
    env = FeatureWrapper(ImitationEnv(motion, EnvConfig(episode_steps=50)), "phase_fourier")
    raw_obs, _ = raw.reset(seed=5)
    obs, _ = env.reset(seed=5)
    rng = np.random.default_rng(0)
    for _ in range(7):
        action = rng.uniform(-1, 1, NUM_JOINTS).astype(np.float32)
        raw_obs, *_ = raw.step(action)
        obs, *_ = env.step(action)
    assert obs.shape == (OBS_SIZE + 2 * PHASE_FREQUENCIES,)
    np.testing.assert_array_equal(obs[:OBS_SIZE], raw_obs)
    angles = 2 * np.pi * np.arange(1, PHASE_FREQUENCIES + 1) * float(raw_obs[0])
    np.testing.assert_allclose(obs[OBS_SIZE:OBS_SIZE + PHASE_FREQUENCIES], np.sin(angles), atol=1e-6)
    np.testing.assert_allclose(obs[OBS_SIZE + PHASE_FREQUENCIES:], np.cos(angles), atol=1e-6)


def test_a_phase_fourier_policy_saves_loads_and_scores_the_same(motion, tmp_path) -> None:
    from train_helpers import tiny

    from sila_core.learning import train
    from sila_core.learning.checkpoints import evaluate_policy, load_policy

    cfg = tiny(total_steps=512, eval_every=10_000, policy_features="phase_fourier", per_joint_actor=None,
               pool_joint_scales=False, env={"action_mode": "absolute", "feedback_gain": 0.0, "episode_steps": 200})
    result = train(cfg, motion, tmp_path)
    assert load_policy(result.model_path).features == "phase_fourier"
    assert evaluate_policy(result.model_path, motion, cfg.eval_steps).total == result.final_reward
