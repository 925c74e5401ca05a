"""SACUpdate: SAC's gradient step as one compiled function, checked against SB3's SAC.train."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from sila_core.errors import ConfigError
from sila_core.learning import TrainConfig
from sila_core.learning.algorithms import build_model, local_vec_env, model_class
from sila_core.learning.sac_update import SACUpdate, compiler_missing, unsupported_reason
from sila_core.motion import load_motion, shipped_motion_path

needs_compiler = pytest.mark.skipif(compiler_missing() is not None, reason=str(compiler_missing()))
SMALL = {"per_joint_actor": (8, 8), "hidden_sizes": (16, 16), "n_envs": 2, "env_workers": 0, "overlap_updates": False}
# The actor waits 4 gradient steps, so the first train call covers the critic burn-in.
PARAMS = {"batch_size": 32, "learning_starts": 64, "actor_delay_updates": 4, "train_freq": 4, "gradient_steps": 4}


def _config(**overrides: object) -> TrainConfig:
    over = {**SMALL, **overrides}
    over["algo_params"] = {**PARAMS, **dict(over.get("algo_params", {}))}  # type: ignore[arg-type]
    return TrainConfig.from_preset("sac", "fast", **over)


def _model(config: TrainConfig, dtype: torch.dtype = torch.float32) -> object:
    """The config's SAC model with a replay buffer of 100 random transitions per env."""
    venv = local_vec_env(config, load_motion(shipped_motion_path("A")), 0)
    model = build_model(config, venv)
    venv.close()
    rng = np.random.default_rng(0)
    obs_dim, n = venv.observation_space.shape[0], config.n_envs
    for _ in range(100):
        obs, next_obs = rng.normal(size=(2, n, obs_dim)).astype(np.float32)
        model.replay_buffer.add(obs, next_obs, rng.uniform(-1, 1, (n, 15)).astype(np.float32),
                                rng.normal(size=n).astype(np.float32), rng.uniform(size=n) < 0.05, [{}] * n)
    model._vec_normalize_env = None  # raw samples: the same in both models
    if dtype != torch.float32:
        model.policy.to(dtype)
        for net in (model.actor, model.critic, model.critic_target):  # SB3's preprocessing casts to float32
            net.extract_features = lambda obs, extractor: extractor(obs)
        model.ent_coef_tensor = model.ent_coef_tensor.to(dtype)
        model.replay_buffer.to_torch = lambda array, copy=True: torch.tensor(array, dtype=dtype)
    return model


def _train(model: object, rounds: int, gradient_steps: int = 4, batch: int = 32) -> None:
    for r in range(rounds):
        np.random.seed(r)
        torch.manual_seed(r)
        model.train(gradient_steps, batch)


def _state(model: object) -> dict[str, torch.Tensor]:
    out = {f"param {n}": p.detach().clone() for n, p in model.policy.named_parameters()}
    for name, opt in (("actor", model.actor.optimizer), ("critic", model.critic.optimizer)):
        for i, state in enumerate(opt.state_dict()["state"].values()):
            for key, val in state.items():
                out[f"{name} adam {i} {key}"] = val.clone()
    return out


@pytest.mark.parametrize("actor", ["per-joint", "mlp"])
def test_the_step_is_sb3s_step_in_float64(actor: str) -> None:
    """Eager, in float64 (where rounding leaves ~1e-15), after the critic burn-in and 8 actor
    steps: the same parameters and Adam state as SB3's SAC.train."""
    config = _config(per_joint_actor=(8, 8) if actor == "per-joint" else None)
    reference, fused = _model(config, torch.float64), _model(config, torch.float64)
    reference.compiled_update = False
    fused._sac_update = SACUpdate(fused, compile=False)
    _train(reference, 3)
    _train(fused, 3)
    assert reference._n_updates == fused._n_updates == 12
    ref, got = _state(reference), _state(fused)
    assert ref.keys() == got.keys()
    for key in ref:
        torch.testing.assert_close(got[key], ref[key], rtol=1e-9, atol=1e-12, msg=key)
    assert not torch.equal(ref["param actor.mu.bias"], _state(_model(config, torch.float64))["param actor.mu.bias"])


@needs_compiler
def test_the_compiled_step_matches_the_eager_one() -> None:
    config = _config()
    compiled, eager = _model(config), _model(config)
    eager._sac_update = SACUpdate(eager, compile=False)
    _train(compiled, 3)
    _train(eager, 3)
    got, ref = _state(compiled), _state(eager)
    for key in ref:
        torch.testing.assert_close(got[key], ref[key], rtol=1e-3, atol=1e-5, msg=key)


@needs_compiler
def test_the_same_seed_trains_the_same_model(tmp_path: object) -> None:
    """Two short trainings from one seed end with the same weights to the last bit, and the
    saved model (no compiled function inside) loads and trains on."""
    config = _config()
    models = []
    for _ in range(2):
        venv = local_vec_env(config, load_motion(shipped_motion_path("A")), 0)
        model = build_model(config, venv)
        model.learn(160)
        models.append(model)
    first, second = (_state(m) for m in models)
    for key in first:
        assert torch.equal(first[key], second[key]), key
    path = tmp_path / "model.zip"  # type: ignore[operator]
    models[0].save(path)
    loaded = model_class(config).load(path, env=models[0].get_env(), device="cpu")
    assert loaded.compiled_update and loaded._sac_update is None
    loaded.learn(32, reset_num_timesteps=False)
    assert loaded._n_updates > models[0]._n_updates
    for model in models:
        model.get_env().close()


@pytest.mark.parametrize("per_joint_actor", [(8, 8), None])
def test_replay_batches_and_exploration_actions_are_sb3s(per_joint_actor: tuple[int, ...] | None) -> None:
    """Eager: one pass over the buffer gives SB3's batches to the bit, and the exploration
    actions (numpy's arithmetic) equal SB3's predict(deterministic=False) from the same generator
    state, for the per-joint and the MLP actor."""
    model = _model(_config(per_joint_actor=per_joint_actor))
    update = SACUpdate(model, compile=False)
    np.random.seed(5)
    ours = update.sample(3, 32)
    np.random.seed(5)
    theirs = [model.replay_buffer.sample(32) for _ in range(3)]
    for a, b in zip(ours, theirs, strict=True):
        for x, y in zip(a, b, strict=True):
            assert x is y is None or torch.equal(x, y)
    obs = np.random.default_rng(1).normal(size=(2, model.observation_space.shape[0])).astype(np.float32)
    torch.manual_seed(3)
    got = update.act(obs)
    torch.manual_seed(3)
    want, _ = model.predict(obs, deterministic=False)
    np.testing.assert_allclose(got, want, rtol=1e-5, atol=1e-7)
    assert not np.allclose(got, update.act(obs))  # the noise moves on


@pytest.mark.parametrize("pooled", [True, False])
def test_replay_batches_are_sb3s_through_the_training_normaliser(pooled: bool) -> None:
    """With the training VecNormalize's moving statistics (pooled joint scales or not) and
    observations beyond its clip, the one-pass gather and normalisation give SB3's batches."""
    config = _config(pool_joint_scales=pooled)
    venv = local_vec_env(config, load_motion(shipped_motion_path("A")), 0)
    try:
        model = build_model(config, venv)
        norm = model._vec_normalize_env
        assert type(norm).__name__ == "TrainingVecNormalize" and norm.norm_obs and norm.pool_joint_scales is pooled
        venv.reset()
        for _ in range(20):
            venv.step(np.zeros((config.n_envs, 15), dtype=np.float32))
        rng = np.random.default_rng(0)
        for _ in range(100):
            obs, next_obs = (rng.normal(size=(2, config.n_envs, venv.observation_space.shape[0])) * 30).astype(np.float32)
            model.replay_buffer.add(obs, next_obs, rng.uniform(-1, 1, (config.n_envs, 15)).astype(np.float32),
                                    rng.normal(size=config.n_envs).astype(np.float32), rng.uniform(size=config.n_envs) < 0.05,
                                    [{}] * config.n_envs)
        np.random.seed(5)
        ours = SACUpdate(model, compile=False).sample(3, 32)
        np.random.seed(5)
        theirs = [model.replay_buffer.sample(32, env=norm) for _ in range(3)]
        for a, b in zip(ours, theirs, strict=True):
            for x, y in zip(a, b, strict=True):
                assert x is y is None or (x.dtype == y.dtype and torch.equal(x, y))
        assert (ours[0].observations.abs() == norm.clip_obs).any()  # the clip was exercised
    finally:
        venv.close()


@needs_compiler
def test_overlapped_updates_run_during_the_env_steps_on_a_fixed_schedule() -> None:
    """With one env worker, each gradient step runs between sending actions and receiving the
    results; learn returns with every update done, and the same seed gives the same weights."""
    from sila_core.learning.algorithms import make_vec_env

    config = _config(env_workers=1, overlap_updates=True)
    sync = _config(env_workers=1, overlap_updates=False)
    finals = []
    for cfg in (config, config, sync):
        venv = make_vec_env(cfg, load_motion(shipped_motion_path("A")))
        try:
            model = build_model(cfg, venv)
            during = []
            model.learn(64)  # the warm-up: no updates yet
            # How many batches wait at each call from the env's step_async (n=1).
            def counted(n: int = 1, model: object = model, run: object = model.run_pending_updates,
                        during: list[int] = during) -> None:
                if n == 1:
                    during.append(len(model._pending_batches))
                run(n)

            model.run_pending_updates = counted
            model.learn(96, reset_num_timesteps=False)
            # 96 steps of 2 envs: 48 env steps, a train call every 4 (12 calls of 4 steps)
            assert model._n_updates == 48 and not model._pending_batches
            if cfg.overlap_updates:
                # None wait in the first collection; 4 steps run in each of the 11 others; the
                # last train call's 4 run when learn returns.
                assert len(during) == 48 and sum(1 for k in during if k > 0) == 44
            finals.append(_state(model))
        finally:
            venv.close()
    for key in finals[0]:
        assert torch.equal(finals[0][key], finals[1][key]), key
    assert not torch.equal(finals[0]["param actor.mu.weight"], finals[2]["param actor.mu.weight"])


def test_what_it_cannot_run_is_named() -> None:
    with pytest.raises(ConfigError, match="compiled_update: not available with algo_params.ent_coef 'auto'"):
        _config(algo_params={"ent_coef": "auto"})
    model = _model(_config(algo_params={"ent_coef": "auto"}, compiled_update=False))
    assert unsupported_reason(model) == "a learned ent_coef ('auto')"
    with pytest.raises(ValueError, match="auto"):
        SACUpdate(model)
    assert unsupported_reason(_model(_config())) is None


def test_without_a_compiler_sac_warns_and_runs_sb3s_step(monkeypatch: pytest.MonkeyPatch) -> None:
    import shutil

    model = _model(_config())
    monkeypatch.setattr(shutil, "which", lambda name: None)
    assert compiler_missing() is not None
    with pytest.warns(UserWarning, match="compiled_update: torch.compile needs a C\\+\\+ compiler"):
        _train(model, 1)
    assert model.compiled_update is False and model._sac_update is None and model._n_updates == 4


def test_the_option_is_sacs_only() -> None:
    assert TrainConfig.from_preset("sac", "fast").compiled_update is True
    assert TrainConfig.from_preset("sac", "paper").compiled_update is False
    with pytest.raises(ConfigError, match="compiled_update: true for ppo"):
        TrainConfig.from_preset("ppo", "fast", compiled_update=True)
    with pytest.raises(ConfigError, match="compiled_update: 'yes', expected true or false"):
        TrainConfig.from_preset("sac", "fast", compiled_update="yes")
    with pytest.raises(ConfigError, match="overlap_updates: true without compiled_update, expected compiled_update true or overlap_updates false"):
        TrainConfig.from_preset("sac", "fast", compiled_update=False)
    assert TrainConfig.from_preset("sac", "fast", compiled_update=False, overlap_updates=False).env_workers == 1
    with pytest.raises(ConfigError, match="overlap_updates: true with env_workers 0, expected env_workers 1 or more"):
        TrainConfig.from_preset("sac", "fast", env_workers=0)
