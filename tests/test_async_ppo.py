"""PPO with rollouts collected in a worker process during the update before (TrainConfig.async_rollouts)."""

from __future__ import annotations

import copy
from pathlib import Path

import numpy as np
import pytest
import torch
from stable_baselines3 import PPO
from train_helpers import tiny

from sila_core.errors import ConfigError
from sila_core.learning import TrainConfig, train
from sila_core.learning.algorithms import build_model, local_vec_env, make_vec_env
from sila_core.learning.async_ppo import AsyncPPO, AsyncRolloutEnv
from sila_core.learning.rollout_policy import NumpyActor
from sila_core.motion import load_motion, shipped_motion_path


def _config(**kw) -> TrainConfig:
    # The fast preset's residual env, features, pooled normalisation and per-joint actor; small.
    values = {"n_envs": 2, "total_steps": 1024, "eval_every": 512, "eval_steps": 100,
              "algo_params": {"n_steps": 128, "batch_size": 64, "n_epochs": 2}, "async_rollouts": True,
              "env": {"episode_steps": 100}, **kw}
    return TrainConfig.from_preset("ppo", "fast", **values)


@pytest.fixture(scope="module")
def motion():
    return load_motion(shipped_motion_path("B"))


def _perturbed(policy) -> None:
    gen = torch.Generator().manual_seed(1)
    with torch.no_grad():
        for p in policy.parameters():
            p.add_(0.2 * torch.randn(p.shape, generator=gen))


@pytest.mark.parametrize("preset", ["fast", "paper-tuned"])
def test_numpy_actor_is_the_policys_gaussian(motion, preset: str) -> None:
    config = TrainConfig.from_preset("ppo", preset, n_envs=3)
    venv = local_vec_env(config, motion)
    try:
        model = build_model(config, venv)
        _perturbed(model.policy)
        obs = venv.reset()
        for _ in range(5):
            obs, *_ = venv.step(np.random.default_rng(0).uniform(-1, 1, (3, 15)))
    finally:
        venv.close()
    actor = NumpyActor(model.policy, seed=0)
    actions, logp = actor.sample(obs)
    with torch.no_grad():
        dist = model.policy.get_distribution(torch.as_tensor(obs))
        np.testing.assert_allclose(actor.mean(obs), dist.distribution.mean.numpy(), atol=1e-5)
        np.testing.assert_allclose(logp, dist.log_prob(torch.as_tensor(actions)).numpy(), atol=1e-4)
    again, _ = NumpyActor(model.policy, seed=0).sample(obs)
    np.testing.assert_array_equal(actions, again)


def test_update_without_staleness_is_sb3_ppo_train(motion) -> None:
    config = _config(async_rollouts=False)
    sb3 = build_model(config, local_vec_env(config, motion))
    ours = build_model(_config(), local_vec_env(config, motion))  # AsyncPPO's update on a plain vec env
    assert type(sb3) is PPO and type(ours) is AsyncPPO
    sb3.learn(config.algo_params["n_steps"] * config.n_envs)  # one rollout and its update: a full buffer
    for name in ("observations", "actions", "rewards", "returns", "episode_starts", "values", "log_probs", "advantages"):
        setattr(ours.rollout_buffer, name, getattr(sb3.rollout_buffer, name).copy())  # as the update left them
    ours.rollout_buffer.weights = np.ones_like(sb3.rollout_buffer.log_probs)
    ours.rollout_buffer.generator_ready = ours.rollout_buffer.full = True
    ours.policy.load_state_dict(sb3.policy.state_dict())
    ours.policy.optimizer.load_state_dict(copy.deepcopy(sb3.policy.optimizer.state_dict()))  # not sharing Adam's moments
    ours._current_progress_remaining = sb3._current_progress_remaining
    for model in (sb3, ours):
        np.random.seed(3)  # the minibatch permutation
        model.train()
    for (name, a), b in zip(sb3.policy.state_dict().items(), ours.policy.state_dict().values(), strict=True):
        assert torch.equal(a, b), name
    # The same diagnostics as SB3 logs, with the same values for the same update.
    logged, theirs = ours.logger.name_to_value, sb3.logger.name_to_value
    for key in ("entropy_loss", "policy_gradient_loss", "value_loss", "approx_kl", "clip_fraction", "loss",
                "explained_variance", "std"):
        assert logged[f"train/{key}"] == pytest.approx(theirs[f"train/{key}"], rel=1e-6, abs=1e-9), key
    assert logged["train/behaviour_weight_std"] == 0.0  # no staleness
    assert not torch.equal(sb3.policy.action_net.weight, build_model(config, sb3.env).policy.action_net.weight)
    sb3.env.close()
    ours.env.close()


def test_worker_rollout_replays_in_this_process(motion) -> None:
    """The worker's recorded observations, rewards and episode starts are what the same envs give
    here for its actions, and its log-probabilities are the policy's."""
    config = _config()
    venv = make_vec_env(config, motion)
    assert isinstance(venv, AsyncRolloutEnv)
    model = build_model(config, venv)
    _perturbed(model.policy)
    try:
        venv.start_worker(model.policy)
        venv.seed(7)
        first = venv.reset()
        rollouts = []
        for _ in range(2):  # across a rollout boundary and an episode's end (100 steps)
            venv.begin_collect(model.policy)
            r = venv.end_collect()
            rollouts.append({k: np.array(v) if isinstance(v, np.ndarray) else v for k, v in r._asdict().items()})
    finally:
        venv.close()
    local = local_vec_env(config, motion)
    try:
        local.seed(7)
        obs = local.reset()
        np.testing.assert_array_equal(obs.astype(np.float32), first.astype(np.float32))
        starts = np.ones(config.n_envs, dtype=np.float32)
        truncations = 0
        for r in rollouts:
            for t in range(len(r["rewards"])):
                np.testing.assert_array_equal(r["observations"][t], obs.astype(np.float32))
                np.testing.assert_array_equal(r["episode_starts"][t], starts)
                obs, rew, dones, infos = local.step(np.clip(r["actions"][t], -1, 1))
                np.testing.assert_array_equal(r["rewards"][t], rew)
                starts = dones.astype(np.float32)
                truncations += int(dones.sum())
            with torch.no_grad():
                logp = model.policy.get_distribution(torch.as_tensor(r["observations"].reshape(-1, obs.shape[1])))
                logp = logp.log_prob(torch.as_tensor(r["actions"].reshape(-1, 15))).numpy()
            np.testing.assert_allclose(r["behaviour_log_probs"].reshape(-1), logp, atol=1e-3)
            np.testing.assert_array_equal(r["last_obs"], obs.astype(np.float32))
        assert truncations == sum(len(r["truncations"]) for r in rollouts) == 2 * config.n_envs
        np.testing.assert_array_equal(venv.obs_rms.mean, local.obs_rms.mean)
    finally:
        local.close()


def test_same_seed_same_run(motion, tmp_path: Path) -> None:
    config = _config()
    a = train(config, motion, tmp_path / "a")
    b = train(config, motion, tmp_path / "b")
    assert [c.reward for c in a.curve] == [c.reward for c in b.curve]
    assert [c.steps for c in a.curve] == [0, 512, 1024]
    assert len({c.reward for c in a.curve}) == 3  # it learned something: the three evaluations differ
    # The rollout worker stepping its envs in env workers of its own: the same run.
    workers = train(TrainConfig.from_dict({**config.to_dict(), "env_workers": 2}), motion)
    assert [c.reward for c in workers.curve] == [c.reward for c in a.curve]
    loaded = PPO.load(tmp_path / "a" / "model.zip", device="cpu")  # a plain SB3 PPO zip
    assert loaded.num_timesteps == 1024


def test_a_diverged_policy_stops_training_with_the_workers_error(motion) -> None:
    config = _config()
    venv = make_vec_env(config, motion)
    model = build_model(config, venv)
    with torch.no_grad():
        model.policy.action_net.bias.fill_(float("nan"))
    try:
        with pytest.raises(ValueError, match="non-finite actions"):
            model.learn(512)
    finally:
        venv.close()


def test_a_zip_of_sb3s_ppo_goes_on_training_asynchronously(motion, tmp_path: Path) -> None:
    sync = _config(async_rollouts=False)
    venv = local_vec_env(sync, motion)
    build_model(sync, venv).save(tmp_path / "sb3.zip")
    venv.close()
    handle = make_vec_env(_config(), motion)
    try:
        model = AsyncPPO.load(tmp_path / "sb3.zip", env=handle, device="cpu")
        model.learn(512)
        assert model.num_timesteps == 512 and isinstance(model.rollout_buffer.weights, np.ndarray)
    finally:
        handle.close()


def test_async_rollouts_config() -> None:
    assert TrainConfig().async_rollouts is True and TrainConfig.from_preset("ppo", "paper").async_rollouts is False
    for config in (TrainConfig(), TrainConfig.from_preset("sac")):  # config.json files written before the key
        before = {k: v for k, v in config.to_dict().items() if k != "async_rollouts"}
        assert TrainConfig.from_dict(before).async_rollouts is False
    with pytest.raises(ConfigError, match="async_rollouts: true for sac, expected it only with algo ppo"):
        tiny("sac", async_rollouts=True)
    with pytest.raises(ConfigError, match="async_rollouts: 'yes', expected true or false"):
        tiny(async_rollouts="yes")
    with pytest.raises(ConfigError, match="async_rollouts: not available with algo_params.use_sde"):
        tiny(async_rollouts=True, per_joint_actor=None, algo_params={"use_sde": True})
    assert TrainConfig.from_dict(tiny(async_rollouts=True).to_dict()).async_rollouts is True
