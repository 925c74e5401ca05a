"""Per-joint shared actors (sila_core.learning.policies): structure, config checks, save/load."""

from __future__ import annotations

import numpy as np
import pytest
import torch as th
from train_helpers import tiny

from sila_core.errors import ConfigError
from sila_core.learning import TrainConfig, evaluate_policy, load_policy, train
from sila_core.learning.features import TRACKING_JOINT_CHANNELS, observation_size
from sila_core.learning.policies import PerJointActorCriticPolicy, PerJointSACPolicy
from sila_core.model.hand import NUM_JOINTS
from sila_core.motion import load_motion, shipped_motion_path


@pytest.fixture(scope="module")
def motion():
    return load_motion(shipped_motion_path("A"))


def per_joint(algo: str, **over) -> TrainConfig:
    return tiny(algo, policy_features="tracking", per_joint_actor=(16, 16), **over)


def _actor_mean(model, obs: np.ndarray) -> np.ndarray:
    with th.no_grad():
        return model.policy.predict(obs, deterministic=True)[0]


@pytest.mark.parametrize("algo", ["ppo", "sac"])
def test_each_joint_action_reads_only_that_joints_inputs(motion, algo: str) -> None:
    cfg = per_joint(algo, total_steps=0)
    from sila_core.learning.algorithms import build_model, make_vec_env

    venv = make_vec_env(cfg, motion)
    try:
        model = build_model(cfg, venv)
        # Give the shared net non-trivial output weights (the init keeps actions ~0).
        head = model.policy.action_net if algo == "ppo" else model.policy.actor.mu
        th.nn.init.normal_(head.weight, std=0.1)
        expected = PerJointActorCriticPolicy if algo == "ppo" else PerJointSACPolicy
        assert isinstance(model.policy, expected)
        rng = np.random.default_rng(0)
        obs = rng.normal(size=(4, observation_size("tracking"))).astype(np.float32) * 0.1
        base = _actor_mean(model, obs)
        joint = 7
        moved = obs.copy()
        for channel in TRACKING_JOINT_CHANNELS:
            moved[:, channel.start + joint] += 0.5
        after = _actor_mean(model, moved)
        others = np.arange(NUM_JOINTS) != joint
        np.testing.assert_array_equal(after[:, others], base[:, others])
        assert np.all(np.abs(after[:, joint] - base[:, joint]) > 1e-6)
    finally:
        venv.close()


@pytest.mark.parametrize("algo", ["ppo", "sac"])
def test_per_joint_policy_saves_loads_and_scores_identically(motion, algo: str, tmp_path) -> None:
    # SAC through its preset's compiled gradient step (sila_core.learning.sac_update), end to end.
    cfg = per_joint(algo, total_steps=512, eval_every=256, **({"compiled_update": True} if algo == "sac" else {}))
    result = train(cfg, motion, tmp_path)
    again = train(cfg, motion)
    assert [c.reward for c in again.curve] == [c.reward for c in result.curve]  # same seed, same curve
    assert evaluate_policy(result.model_path, motion, cfg.eval_steps).total == result.final_reward
    assert isinstance(load_policy(result.model_path).model.policy, (PerJointActorCriticPolicy, PerJointSACPolicy))
    assert TrainConfig.from_dict(cfg.to_dict()) == cfg
    assert algo == "ppo" or load_policy(result.model_path).model.compiled_update


def test_untrained_per_joint_policy_is_the_zero_action_up_to_rounding(motion) -> None:
    """Residual mode: the untrained policy acts ~0, i.e. it is the residual's zero point (the
    fast preset's proportional correction of the PD lag, or retargeting with feedback_gain 0)."""
    from sila_core.control.retargeting import ZeroActionController
    from sila_core.evaluation import evaluate

    for feedback_gain in (4.0, 0.0):
        cfg = per_joint("ppo", total_steps=0, env={"feedback_gain": feedback_gain})
        result = train(cfg, motion)
        zero = evaluate(ZeroActionController(), motion, 200, cfg.env).total
        assert result.curve[0].reward == pytest.approx(zero, abs=1.0)


@pytest.mark.parametrize(
    ("over", "message"),
    [
        ({"policy_features": "none", "per_joint_actor": (16,)}, "per_joint_actor: needs policy_features 'tracking'"),
        ({"policy_features": "tracking", "per_joint_actor": ()}, "per_joint_actor: ()"),
        ({"policy_features": "tracking", "per_joint_actor": (16, 0)}, "expected null or a non-empty list"),
        ({"policy_features": "tracking", "per_joint_actor": (16,), "algo_params": {"use_sde": True}},
         "per_joint_actor: not available with algo_params.use_sde"),
    ],
)
def test_bad_per_joint_config_is_a_clear_error(over: dict, message: str) -> None:
    with pytest.raises(ConfigError, match=message.replace("(", r"\(").replace(")", r"\)")):
        TrainConfig.from_preset("ppo", "fast", **over)
