"""Correlated (AR(1)) exploration noise: algo_params.noise_correlation for PPO and SAC."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from sila_core.errors import ConfigError
from sila_core.motion import load_motion, shipped_motion_path
from sila_core.training import CorrelatedNoise, TrainConfig, _build_model, _make_vec_env, train


@pytest.fixture(scope="module")
def motion():
    return load_motion(shipped_motion_path("A"))


def tiny(algo: str, **params) -> TrainConfig:
    base = {"n_steps": 256, "batch_size": 64, "n_epochs": 2} if algo == "ppo" else {
        "learning_starts": 100, "batch_size": 64, "train_freq": 16, "gradient_steps": 2, "buffer_size": 10_000,
        "actor_delay_updates": 0}
    return TrainConfig.from_preset(algo, "fast", total_steps=512, n_envs=1, eval_every=256, eval_steps=100,
                                   hidden_sizes=(32, 32), env={"episode_steps": 200}, algo_params={**base, **params})


def lag1(x: np.ndarray) -> float:
    return float(np.corrcoef(x[:-1].ravel(), x[1:].ravel())[0, 1])


@pytest.mark.parametrize("rho", [0.0, 0.9, 0.98])
def test_noise_has_unit_variance_and_the_asked_correlation(rho: float) -> None:
    noise = CorrelatedNoise(rho, seed=0)
    z = np.array([noise.sample((4, 15)) for _ in range(20_000)])
    assert z.std() == pytest.approx(1.0, abs=0.05)
    assert lag1(z) == pytest.approx(rho, abs=0.02)


def test_same_seed_same_noise_and_a_new_shape_starts_afresh() -> None:
    a, b = CorrelatedNoise(0.9, seed=3), CorrelatedNoise(0.9, seed=3)
    for _ in range(5):
        np.testing.assert_array_equal(a.sample((2, 15)), b.sample((2, 15)))
    assert a.sample((1, 15)).shape == (1, 15)


class _Constant:
    def __init__(self, value: float) -> None:
        self.value = value

    def sample(self, shape: tuple[int, ...]) -> np.ndarray:
        return np.full(shape, self.value)


def test_ppo_rollout_actions_are_mean_plus_std_times_the_noise(motion) -> None:
    cfg = tiny("ppo", noise_correlation=0.9)
    venv = _make_vec_env(cfg, motion)
    try:
        policy = _build_model(cfg, venv).policy
        assert isinstance(policy.exploration_noise, CorrelatedNoise)
        obs = torch.as_tensor(np.random.default_rng(0).normal(size=(3, venv.observation_space.shape[0])),
                              dtype=torch.float32)
        with torch.no_grad():
            gaussian = policy.get_distribution(obs).distribution
            policy.exploration_noise = _Constant(1.5)
            actions, _, log_prob = policy(obs)
        torch.testing.assert_close(actions, gaussian.mean + 1.5 * gaussian.stddev)
        torch.testing.assert_close(log_prob, gaussian.log_prob(actions).sum(dim=1))
    finally:
        venv.close()


@pytest.mark.parametrize(("rho", "lag1_range"), [(0.0, (-0.3, 0.3)), (0.999, (0.95, 1.0))])
def test_sac_exploration_actions_follow_the_correlation(motion, rho: float, lag1_range) -> None:
    cfg = tiny("sac", noise_correlation=rho, learning_starts=0)
    venv = _make_vec_env(cfg, motion)
    try:
        model = _build_model(cfg, venv)
        model._last_obs = venv.reset()  # one fixed observation: what varies is the noise
        actions = np.array([model._sample_action(0)[1] for _ in range(400)])
        assert lag1_range[0] < lag1(actions - actions.mean(axis=0)) < lag1_range[1]
    finally:
        venv.close()


@pytest.mark.parametrize("algo", ["ppo", "sac"])
def test_same_seed_gives_identical_curves_with_correlated_noise(motion, algo: str) -> None:
    cfg = tiny(algo, noise_correlation=0.9)
    a, b = train(cfg, motion), train(cfg, motion)
    assert [(c.steps, c.reward) for c in a.curve] == [(c.steps, c.reward) for c in b.curve]
    assert len({c.reward for c in a.curve}) > 1  # the policy changed: the noise was used


@pytest.mark.parametrize(
    ("call", "words"),
    [
        (lambda: TrainConfig.from_preset("sac", algo_params={"noise_correlation": 1.0}),
         ["noise_correlation", "[0, 1)"]),
        (lambda: TrainConfig.from_preset("ppo", per_joint_actor=None, algo_params={"noise_correlation": 0.9}),
         ["noise_correlation", "per_joint_actor"]),
    ],
)
def test_bad_noise_settings_are_refused(call, words) -> None:
    with pytest.raises(ConfigError) as info:
        call()
    assert all(w in str(info.value) for w in words), str(info.value)
