"""The training vec envs give SB3's DummyVecEnv numbers, in this process and in worker processes."""

from __future__ import annotations

from dataclasses import replace

import gymnasium as gym
import numpy as np
import pytest
import torch
from stable_baselines3.common.monitor import Monitor
from stable_baselines3.common.utils import set_random_seed
from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

from sila_core.learning import TrainConfig
from sila_core.learning.algorithms import EnvFactory, build_model, make_vec_env
from sila_core.learning.normalize import pooled_joint_variance, vec_normalize_class
from sila_core.learning.vec_env import InProcessVecEnv, SharedMemoryVecEnv
from sila_core.motion import random_motion

MOTION = random_motion(2, duration_s=1.0)
# Short episodes, so a rollout crosses several episode ends (terminal observations, Monitor infos).
# SB3's synchronous PPO: these vec envs are what it steps (the rollout worker of async_rollouts
# steps them too, tests/test_async_ppo.py).
CONFIG = TrainConfig.from_preset("ppo", "fast", n_envs=4, env={"episode_steps": 40}, total_steps=1024, seed=5,
                                 algo_params={"n_steps": 64, "batch_size": 64, "n_epochs": 2}, async_rollouts=False)


def factories(step_info: bool) -> list[EnvFactory]:
    c = CONFIG
    env_config = replace(c.env, reward=c.train_reward)
    return [EnvFactory(MOTION, env_config, c.policy_features, c.reward_offset, c.train_velocity_window, step_info)
            for _ in range(c.n_envs)]


class PooledVecNormalize(VecNormalize):
    """SB3's VecNormalize, its running statistics and all, dividing each tracking channel by its
    pooled scale as TrainConfig.pool_joint_scales asks."""

    def _normalize_obs(self, obs: np.ndarray, obs_rms) -> np.ndarray:  # noqa: ANN001
        scale = np.sqrt(pooled_joint_variance(obs_rms.var) + self.epsilon)
        return np.clip((obs - obs_rms.mean) / scale, -self.clip_obs, self.clip_obs)


class NoiseEnv(gym.Env):
    """Observations of many magnitudes (1e-3 to 1e3 per input) around offsets, 7-step episodes."""

    observation_space = gym.spaces.Box(-np.inf, np.inf, (61,), np.float32)
    action_space = gym.spaces.Box(-1.0, 1.0, (1,), np.float32)

    def __init__(self, seed: int) -> None:
        self.rng, self.t = np.random.default_rng(seed), 0
        layout = np.random.default_rng(99)
        self.scales, self.offsets = 10.0 ** layout.uniform(-3, 3, 61), layout.normal(size=61) * 100.0

    def reset(self, *, seed: int | None = None, options: dict | None = None) -> tuple[np.ndarray, dict]:
        self.t = 0
        return self._obs(), {}

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict]:
        self.t += 1
        return self._obs(), 0.0, False, self.t >= 7, {}

    def _obs(self) -> np.ndarray:
        return (self.rng.normal(size=61) * self.scales + self.offsets).astype(np.float32)


@pytest.mark.parametrize("pooled", [False, True])
@pytest.mark.parametrize("n_envs", [1, 3, 5, 8])
def test_training_normalizer_is_sb3s_vec_normalize_to_the_last_bit(n_envs: int, pooled: bool) -> None:
    def envs() -> DummyVecEnv:
        return DummyVecEnv([lambda i=i: NoiseEnv(i) for i in range(n_envs)])

    reference = (PooledVecNormalize if pooled else VecNormalize)(envs(), norm_obs=True, norm_reward=False)
    fused = vec_normalize_class(pooled)(envs(), norm_obs=True, norm_reward=False)
    np.testing.assert_array_equal(fused.reset(), reference.reset())
    action, ended = np.zeros((n_envs, 1), dtype=np.float32), 0
    for _ in range(60):
        (o1, _, d1, i1), (o2, _, d2, i2) = fused.step(action), reference.step(action)
        np.testing.assert_array_equal(o1, o2)
        np.testing.assert_array_equal(d1, d2)
        ended += int(d2.sum())
        for a, b in zip(i1, i2, strict=True):
            if "terminal_observation" in b:
                np.testing.assert_array_equal(a["terminal_observation"], b["terminal_observation"])
        for name in ("mean", "var", "count"):
            np.testing.assert_array_equal(getattr(fused.obs_rms, name), getattr(reference.obs_rms, name))
    assert ended >= n_envs, "the rollout crosses episode ends"


def plain_vec_env() -> DummyVecEnv:
    """What the training envs were before: SB3's DummyVecEnv over envs with the per-step info,
    normalised by SB3's VecNormalize."""
    return PooledVecNormalize(DummyVecEnv(factories(step_info=True)), norm_obs=True, norm_reward=False,
                              gamma=float(CONFIG.algo_params["gamma"]))


def rollout(venv, steps: int = 100) -> list:  # noqa: ANN001
    venv.seed(3)
    out = [venv.reset()]
    rng = np.random.default_rng(0)
    for _ in range(steps):
        obs, rew, done, infos = venv.step(rng.uniform(-1, 1, (CONFIG.n_envs, 15)).astype(np.float32))
        kept = [{k: v for k, v in i.items() if k in ("TimeLimit.truncated", "terminal_observation", "episode")}
                for i in infos]
        for i in kept:  # Monitor's episode info holds a wall time
            if "episode" in i:
                i["episode"] = (i["episode"]["r"], i["episode"]["l"])
        out.append((obs, rew, done, kept))
    rms = venv.obs_rms
    out.append((rms.mean.copy(), rms.var.copy(), rms.count))  # the running statistics, last
    venv.close()
    return out


def assert_same(a: list, b: list) -> None:
    np.testing.assert_array_equal(a[0], b[0])
    for x, y in zip(a[-1], b[-1], strict=True):
        np.testing.assert_array_equal(x, y)
    for (oa, ra, da, ia), (ob, rb, db, ib) in zip(a[1:-1], b[1:-1], strict=True):
        np.testing.assert_array_equal(oa, ob)
        np.testing.assert_array_equal(ra, rb)
        np.testing.assert_array_equal(da, db)
        assert [i.keys() for i in ia] == [i.keys() for i in ib]
        for x, y in zip(ia, ib, strict=True):
            for k in x:
                np.testing.assert_array_equal(x[k], y[k])


@pytest.mark.parametrize("workers", [0, 2])
def test_vec_env_steps_equal_dummy_vec_env(workers: int) -> None:
    expected = rollout(plain_vec_env())
    got = rollout(make_vec_env(CONFIG, MOTION, workers))
    assert any(d.any() for _, _, d, _ in got[1:-1]), "the rollout crosses episode ends"
    assert_same(expected, got)


def _train(venv) -> np.ndarray:  # noqa: ANN001
    torch.set_num_threads(1)
    set_random_seed(CONFIG.seed)
    try:
        model = build_model(CONFIG, venv)
        model.learn(CONFIG.total_steps)
        return torch.cat([p.detach().flatten() for p in model.policy.parameters()]).numpy()
    finally:
        venv.close()


def test_a_fixed_seed_training_is_identical_in_process_and_with_workers() -> None:
    set_random_seed(CONFIG.seed)
    expected = _train(plain_vec_env())
    set_random_seed(CONFIG.seed)
    np.testing.assert_array_equal(_train(make_vec_env(CONFIG, MOTION)), expected)
    set_random_seed(CONFIG.seed)
    np.testing.assert_array_equal(_train(make_vec_env(CONFIG, MOTION, workers=2)), expected)


def test_worker_vec_env_api() -> None:
    venv = SharedMemoryVecEnv(factories(step_info=False), n_workers=2)
    try:
        venv.reset()
        assert venv.env_is_wrapped(Monitor) == [True] * 4
        assert venv.get_attr("step_info", indices=[1, 3]) == [False, False]
        assert venv.env_method("get_episode_rewards", indices=2) == [[]]
        with pytest.raises(ValueError, match="non-finite"):
            venv.step(np.full((4, 15), np.nan, dtype=np.float32))
    finally:
        venv.close()
        venv.close()  # idempotent
    with pytest.raises(ValueError, match="n_workers"):
        SharedMemoryVecEnv(factories(step_info=False), n_workers=5)
    assert isinstance(make_vec_env(CONFIG, MOTION).venv, InProcessVecEnv)


def test_env_workers_config_picks_the_worker_vec_env() -> None:
    from sila_core.errors import ConfigError

    cfg = replace(CONFIG, env_workers=2)
    assert TrainConfig.from_dict(cfg.to_dict()) == cfg
    venv = make_vec_env(cfg, MOTION)
    try:
        assert isinstance(venv.venv, SharedMemoryVecEnv) and len(venv.venv._groups) == 2
    finally:
        venv.close()
    with pytest.raises(ConfigError, match="env_workers"):
        TrainConfig.from_preset("ppo", "fast", n_envs=2, env_workers=3)
    assert TrainConfig.from_preset("ppo", "fast").env_workers == 0
    assert TrainConfig.from_preset("sac", "fast").env_workers == 1  # its gradient steps overlap the worker's env steps
