"""SAC options: per-joint critics (joint_policy.PerJointCritic) and a falling entropy coefficient."""

from __future__ import annotations

import numpy as np
import pytest
import torch as th
from test_training import tiny

from sila_core.errors import ConfigError
from sila_core.hand_model import NUM_JOINTS
from sila_core.joint_policy import PerJointCritic
from sila_core.motion import load_motion, shipped_motion_path
from sila_core.policy_features import TRACKING_JOINT_CHANNELS, observation_size
from sila_core.training import TrainConfig, _build_model, _make_vec_env, evaluate_policy, load_policy, train


@pytest.fixture(scope="module")
def motion():
    return load_motion(shipped_motion_path("A"))


def sac(**params) -> TrainConfig:
    return tiny("sac", policy_features="tracking", per_joint_actor=(16, 16), algo_params=params)


@pytest.mark.parametrize("with_mlp", [False, True])
def test_per_joint_critic_is_a_sum_over_joints(motion, with_mlp: bool) -> None:
    cfg = sac(joint_critic_arch=[16, 16], joint_critic_with_mlp=with_mlp, n_critics=2)
    venv = _make_vec_env(cfg, motion)
    try:
        critic = _build_model(cfg, venv).policy.critic
    finally:
        venv.close()
    assert isinstance(critic, PerJointCritic) and len(critic.joint_trunks) == 2
    rng = np.random.default_rng(0)
    obs = th.as_tensor(rng.normal(size=(4, observation_size("tracking"))), dtype=th.float32)
    actions = th.as_tensor(rng.uniform(-1, 1, size=(4, NUM_JOINTS)), dtype=th.float32)
    other = actions.clone()
    other[:, 3] = -other[:, 3]  # change joint 3's action only
    moved = obs.clone()
    for channel in TRACKING_JOINT_CHANNELS:
        moved[:, channel.start + 7] += 0.5  # change joint 7's inputs only
    with th.no_grad():
        gain = critic(obs, actions)[0] - critic(obs, other)[0]
        gain_moved = critic(moved, actions)[0] - critic(moved, other)[0]
        both = critic(obs, actions)
    assert len(both) == 2 and not th.equal(both[0], both[1])  # two independent critics
    assert th.all(gain.abs() > 1e-6)
    if with_mlp:
        # the MLP part couples joints: joint 3's action value may depend on joint 7's inputs
        assert not th.allclose(gain, gain_moved)
    else:
        # additive: joint 3's action value does not depend on joint 7's inputs
        th.testing.assert_close(gain, gain_moved)


def test_per_joint_critic_policy_saves_loads_and_scores_identically(motion, tmp_path) -> None:
    cfg = sac(joint_critic_arch=[16], joint_critic_with_mlp=False)
    cfg = TrainConfig.from_dict({**cfg.to_dict(), "total_steps": 512, "eval_every": 256})
    result = train(cfg, motion, tmp_path)
    assert evaluate_policy(result.model_path, motion, cfg.eval_steps).total == result.final_reward
    assert isinstance(load_policy(result.model_path).model.policy.critic, PerJointCritic)
    assert [c.reward for c in train(cfg, motion).curve] == [c.reward for c in result.curve]
    assert TrainConfig.from_dict(cfg.to_dict()) == cfg


def test_entropy_coefficient_falls_linearly_in_env_steps(motion, tmp_path) -> None:
    cfg = sac(ent_coef=0.01, ent_coef_final=0.002, ent_coef_anneal_steps=800)
    cfg = TrainConfig.from_dict({**cfg.to_dict(), "total_steps": 400})
    result = train(cfg, motion, tmp_path)
    model = load_policy(result.model_path).model
    # the last update ran at some env step <= 400, after the first at learning_starts (100)
    coef = float(model.ent_coef_tensor)
    assert 0.01 - 0.008 * 400 / 800 <= coef < 0.01 - 0.008 * 100 / 800
    longer = train(TrainConfig.from_dict({**cfg.to_dict(), "total_steps": 1200}), motion, tmp_path / "longer")
    assert float(load_policy(longer.model_path).model.ent_coef_tensor) == pytest.approx(0.002)  # then held


@pytest.mark.parametrize(
    ("params", "message"),
    [
        ({"ent_coef_final": 0.001}, "ent_coef_final and ent_coef_anneal_steps go together, got only ent_coef_final"),
        ({"ent_coef": "auto", "ent_coef_final": 0.001, "ent_coef_anneal_steps": 10},
         "needs a fixed ent_coef to fall from, got ent_coef 'auto'"),
        ({"ent_coef_final": -1.0, "ent_coef_anneal_steps": 10}, "ent_coef_final: -1.0, expected a positive number"),
        ({"ent_coef_final": 0.001, "ent_coef_anneal_steps": 0}, "ent_coef_anneal_steps: 0, expected a positive integer"),
        ({"joint_critic_arch": []}, r"joint_critic_arch: \[\], expected a non-empty list"),
        ({"joint_critic_with_mlp": "yes"}, "joint_critic_with_mlp: 'yes', expected true or false"),
    ],
)
def test_bad_sac_option_is_a_clear_error(params: dict, message: str) -> None:
    with pytest.raises(ConfigError, match=message):
        TrainConfig.from_preset("sac", "fast", algo_params=params)


def test_per_joint_critic_needs_the_per_joint_actor() -> None:
    with pytest.raises(ConfigError, match="joint_critic_arch: needs per_joint_actor, got per_joint_actor null"):
        TrainConfig.from_preset("sac", "fast", per_joint_actor=None, algo_params={"joint_critic_arch": [16]})
