"""Learning: train PPO or SAC (Stable-Baselines3) to imitate a reference motion.

`train(config, motion, out_dir)` trains one policy and evaluates it periodically with the
fixed protocol of `sila_core.evaluation` (2000 steps from phase 0, no early termination), so
every point of the learning curve compares with retargeting and with the paper's Table II.

What a run writes into `out_dir` (each file atomically: temp file + os.replace, so a crash
leaves the previous version readable):
    model.zip       the latest checkpoint, an SB3 zip (PPO.load / SAC.load work on it); it also
                    holds `sila_policy.json`: the observation-normaliser statistics, the env
                    config and the observation layout, so the zip alone is a usable policy
    best_model.zip  the checkpoint with the best evaluation so far
    curve.parquet   one row per evaluation: steps, wall seconds, reward, per-term sums
    config.json     the resolved TrainConfig
    run.json        seed, git commit, motion, versions, status (running/finished/pruned/failed)

The presets and the reasons for their values are in `sila_core.training_presets`.
"""

from __future__ import annotations

import functools
import json
import os
import subprocess
import tempfile
import time
import zipfile
from collections.abc import Callable, Mapping
from dataclasses import asdict, dataclass, field, fields, replace
from pathlib import Path
from types import MappingProxyType
from typing import Any

import gymnasium as gym
import numpy as np

from sila_core.env import EnvConfig, ImitationEnv
from sila_core.errors import ConfigError, PolicyError, reject_unknown_keys
from sila_core.evaluation import EvaluationResult, evaluate
from sila_core.hand_model import NUM_JOINTS
from sila_core.motion import ReferenceMotion
from sila_core.policy_features import (
    FEATURE_SETS,
    TRACKING_JOINT_CHANNELS,
    ActionRepeat,
    FeatureWrapper,
    observation_layout,
    observation_size,
    policy_observation,
)
from sila_core.reward import TERMS, RewardConfig
from sila_core.train_reward import WindowedVelocityReward
from sila_core.training_presets import ALGOS, PRESETS, SB3_KWARGS, SPECIAL_KEYS, preset_values

# Names the observation layout documented in sila_core.env; a policy saved for another layout
# (another size or meaning of the observation vector) is refused at load time. Policies with
# extra reference features name them after a "+"; the tracking inputs have a layout of their own
# (sila_core.policy_features.observation_layout).
OBS_LAYOUT = observation_layout("none")
POLICY_META = "sila_policy.json"
MODEL_FILE = "model.zip"
BEST_MODEL_FILE = "best_model.zip"
CURVE_FILE = "curve.parquet"


# ---- config ------------------------------------------------------------------------------
def _freeze(d: Mapping[str, Any]) -> Mapping[str, Any]:
    return MappingProxyType(dict(d))


@dataclass(frozen=True)
class TrainConfig:
    """One training run. Build it with `TrainConfig.from_preset(algo, preset, **overrides)`."""

    algo: str = "ppo"
    preset: str = "fast"
    total_steps: int = 200_000
    seed: int = 0
    n_envs: int = 2
    hidden_sizes: tuple[int, ...] = (256, 256)
    # None: the actor is an MLP over all inputs (hidden_sizes). A tuple: the actor is one MLP of
    # these sizes shared by the joints, each reading its own inputs (sila_core.joint_policy;
    # needs policy_features "tracking"); the critic keeps hidden_sizes.
    per_joint_actor: tuple[int, ...] | None = None
    # SB3 constructor kwargs (learning_rate, n_steps, batch_size, gamma, ...), plus the keys of
    # training_presets.SPECIAL_KEYS that SiLa routes itself (log_std_init, weight_decay, ...).
    algo_params: Mapping[str, Any] = field(default_factory=dict)
    env: EnvConfig = field(default_factory=EnvConfig)
    normalize_observations: bool = True
    # One scale per "tracking" channel (velocity, pose error, reference velocity), pooled over
    # its 15 joints, instead of one per input. A per-joint actor shares its weights across
    # joints, so per-input scales turn one learned gain into gains that differ 20-fold between
    # joints (letter E: the pose-error std ran 0.008-0.16 rad and the learned gains 1.6-22 action
    # units per rad, where a linear ref + 3(ref - q) controller uses 10 for every joint).
    pool_joint_scales: bool = False
    policy_features: str = "none"  # extra policy inputs, see sila_core.policy_features
    # Training reward = env reward - reward_offset (scores always use the env reward). Per-step
    # rewards sit near 0.95, so values are ~19 and action effects are ~0.01 of them; centring
    # lets SAC's critic spend its capacity on the differences (a constant shift changes no
    # optimal policy here: episodes end only by time limit, which SB3 bootstraps).
    reward_offset: float = 0.0
    # The reward the training envs use (None: env.reward; scores always use env.reward).
    # Exploration noise on 240 Hz PD targets makes the joint velocities jitter, and at the
    # paper's k_velocity the velocity term is then ~0 for every action: the policy never learns
    # about velocity. A smaller k_velocity keeps it informative under noise (training_presets).
    train_reward: RewardConfig | None = None
    # Control steps each policy action is held (1: the authors' 240 Hz policy; DeepMimic
    # queries its policy at 30 Hz, i.e. 8 here). Steps, budgets and curves count env
    # (control) steps whatever this is.
    action_repeat: int = 1
    # Training only: the reward's velocity term from the mean velocities over this many control
    # steps instead of the instantaneous ones (sila_core.train_reward; 1: instantaneous).
    train_velocity_window: int = 1
    eval_every: int = 20_000  # env steps (all envs together) between evaluations
    eval_steps: int = 2000
    checkpoint_best: bool = True  # also keep best_model.zip

    def __post_init__(self) -> None:
        if self.algo not in ALGOS:
            raise ConfigError(f"algo: {self.algo!r}, expected one of {', '.join(ALGOS)}")
        if self.preset not in PRESETS:
            raise ConfigError(f"preset: {self.preset!r}, expected one of {', '.join(PRESETS)}")
        for name, low in (("total_steps", 0), ("seed", 0), ("n_envs", 1), ("eval_every", 1), ("eval_steps", 1),
                          ("action_repeat", 1), ("train_velocity_window", 1)):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int) or v < low:
                raise ConfigError(f"{name}: {v!r}, expected an integer >= {low}")
        if self.eval_steps > 2000:
            raise ConfigError(f"eval_steps: {self.eval_steps}, expected at most 2000 (the paper's protocol)")
        object.__setattr__(self, "hidden_sizes", _layer_sizes("hidden_sizes", self.hidden_sizes, "expected"))
        if self.per_joint_actor is not None:
            sizes = _layer_sizes("per_joint_actor", self.per_joint_actor, "expected null or")
            object.__setattr__(self, "per_joint_actor", sizes)
        if not isinstance(self.env, EnvConfig):
            raise ConfigError(f"env: {type(self.env).__name__}, expected an EnvConfig")
        if self.policy_features not in FEATURE_SETS:
            raise ConfigError(f"policy_features: {self.policy_features!r}, expected one of {', '.join(FEATURE_SETS)}")
        if isinstance(self.reward_offset, bool) or not isinstance(self.reward_offset, (int, float)) or not np.isfinite(self.reward_offset):
            raise ConfigError(f"reward_offset: {self.reward_offset!r}, expected a finite number")
        if self.train_reward is not None and not isinstance(self.train_reward, RewardConfig):
            raise ConfigError(f"train_reward: {type(self.train_reward).__name__}, expected a RewardConfig or null")
        if not isinstance(self.normalize_observations, bool):
            raise ConfigError(f"normalize_observations: {self.normalize_observations!r}, expected true or false")
        if not isinstance(self.pool_joint_scales, bool):
            raise ConfigError(f"pool_joint_scales: {self.pool_joint_scales!r}, expected true or false")
        if not isinstance(self.algo_params, Mapping):
            raise ConfigError(f"algo_params: {type(self.algo_params).__name__}, expected a mapping")
        allowed = SB3_KWARGS[self.algo] | SPECIAL_KEYS[self.algo]
        unknown = sorted(set(self.algo_params) - allowed)
        if unknown:
            raise ConfigError(
                f"algo_params: unknown key(s) {', '.join(unknown)} for {self.algo}, expected some of {', '.join(sorted(allowed))}"
            )
        anneal = [k for k in ("log_std_init", "log_std_final", "log_std_anneal_steps") if k in self.algo_params]
        if ("log_std_final" in anneal or "log_std_anneal_steps" in anneal) and len(anneal) < 3:
            raise ConfigError(
                "algo_params: log_std_final and log_std_anneal_steps go together with log_std_init, "
                f"got only {', '.join(anneal)}"
            )
        lr_anneal = [k for k in ("learning_rate_final", "learning_rate_anneal_steps") if k in self.algo_params]
        if len(lr_anneal) == 1:
            raise ConfigError(
                f"algo_params: learning_rate_final and learning_rate_anneal_steps go together, got only {lr_anneal[0]}"
            )
        ent_anneal = [k for k in ("ent_coef_final", "ent_coef_anneal_steps") if k in self.algo_params]
        if len(ent_anneal) == 1:
            raise ConfigError(f"algo_params: ent_coef_final and ent_coef_anneal_steps go together, got only {ent_anneal[0]}")
        if ent_anneal and not isinstance(self.algo_params.get("ent_coef"), (int, float)):
            raise ConfigError(
                f"algo_params.ent_coef_final: needs a fixed ent_coef to fall from, got ent_coef {self.algo_params.get('ent_coef')!r}"
            )
        if "joint_critic_arch" in self.algo_params:
            _layer_sizes("algo_params.joint_critic_arch", self.algo_params["joint_critic_arch"], "expected")
            if self.per_joint_actor is None:
                raise ConfigError("algo_params.joint_critic_arch: needs per_joint_actor, got per_joint_actor null")
        if not isinstance(self.algo_params.get("joint_critic_with_mlp", True), bool):
            raise ConfigError(
                f"algo_params.joint_critic_with_mlp: {self.algo_params['joint_critic_with_mlp']!r}, expected true or false"
            )
        rho = self.algo_params.get("noise_correlation")
        if rho is not None and (isinstance(rho, bool) or not isinstance(rho, (int, float)) or not 0 <= rho < 1):
            raise ConfigError(f"algo_params.noise_correlation: {rho!r}, expected a number in [0, 1)")
        for key in ("learning_rate", "gamma", "learning_rate_final", "ent_coef_final"):
            v = self.algo_params.get(key)
            if v is not None and not (isinstance(v, (int, float)) and v > 0):
                raise ConfigError(f"algo_params.{key}: {v!r}, expected a positive number")
        for key in ("n_steps", "batch_size", "n_epochs", "gradient_steps", "buffer_size", "learning_starts",
                    "log_std_anneal_steps", "learning_rate_anneal_steps", "ent_coef_anneal_steps"):
            v = self.algo_params.get(key)
            if v is not None and (isinstance(v, bool) or not isinstance(v, int) or v < (0 if key == "learning_starts" else 1)):
                raise ConfigError(f"algo_params.{key}: {v!r}, expected a positive integer")
        object.__setattr__(self, "algo_params", _freeze(self.algo_params))
        if self.per_joint_actor is not None:
            if self.policy_features != "tracking":
                raise ConfigError(
                    f"per_joint_actor: needs policy_features 'tracking' (per-joint inputs), got {self.policy_features!r}"
                )
            if self.algo_params.get("use_sde"):
                raise ConfigError("per_joint_actor: not available with algo_params.use_sde, expected use_sde false")
        elif self.algo == "ppo" and self.algo_params.get("noise_correlation"):
            raise ConfigError("algo_params.noise_correlation: for PPO it needs per_joint_actor, got per_joint_actor null")
        if self.pool_joint_scales and not (self.normalize_observations and self.policy_features == "tracking"):
            raise ConfigError(
                "pool_joint_scales: true, expected it only with normalize_observations: true and policy_features: tracking"
            )

    # ---- construction ------------------------------------------------------------------
    @classmethod
    def from_preset(cls, algo: str, preset: str = "fast", **overrides: Any) -> TrainConfig:
        """The preset's values, then `overrides` (algo_params and env merge key by key)."""
        if algo not in ALGOS:
            raise ConfigError(f"algo: {algo!r}, expected one of {', '.join(ALGOS)}")
        if preset not in PRESETS:
            raise ConfigError(f"preset: {preset!r}, expected one of {', '.join(PRESETS)}")
        base = preset_values(algo, preset)
        known = {f.name for f in fields(cls)}
        unknown = sorted(set(overrides) - known)
        if unknown:
            raise ConfigError(f"unknown TrainConfig key(s) {', '.join(unknown)}, expected some of {', '.join(sorted(known))}")
        data = dict(base)
        for key, val in overrides.items():
            if key == "algo_params" and isinstance(val, Mapping):
                data["algo_params"] = {**base["algo_params"], **val}
            elif key == "env" and isinstance(val, Mapping):
                data["env"] = _merge(base["env"], val)
            elif key == "train_reward" and isinstance(val, Mapping) and base.get("train_reward"):
                data["train_reward"] = {**base["train_reward"], **val}
            else:
                data[key] = val
        return cls.from_dict(data)

    def to_dict(self) -> dict[str, Any]:
        return {
            "algo": self.algo,
            "preset": self.preset,
            "total_steps": self.total_steps,
            "seed": self.seed,
            "n_envs": self.n_envs,
            "hidden_sizes": list(self.hidden_sizes),
            "per_joint_actor": None if self.per_joint_actor is None else list(self.per_joint_actor),
            "algo_params": dict(self.algo_params),
            "env": self.env.to_dict(),
            "normalize_observations": self.normalize_observations,
            "pool_joint_scales": self.pool_joint_scales,
            "policy_features": self.policy_features,
            "reward_offset": self.reward_offset,
            "train_reward": None if self.train_reward is None else asdict(self.train_reward),
            "action_repeat": self.action_repeat,
            "train_velocity_window": self.train_velocity_window,
            "eval_every": self.eval_every,
            "eval_steps": self.eval_steps,
            "checkpoint_best": self.checkpoint_best,
        }

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> TrainConfig:
        if not isinstance(data, Mapping):
            raise ConfigError(f"train config: {type(data).__name__}, expected a mapping")
        data = dict(data)
        known = {f.name for f in fields(cls)}
        unknown = sorted(set(data) - known)
        if unknown:
            raise ConfigError(f"unknown TrainConfig key(s) {', '.join(unknown)}, expected some of {', '.join(sorted(known))}")
        env = data.get("env")
        if isinstance(env, Mapping):
            data["env"] = EnvConfig.from_dict(dict(env))
        if isinstance(data.get("train_reward"), Mapping):
            reject_unknown_keys("train_reward", data["train_reward"], RewardConfig)
            data["train_reward"] = RewardConfig(**data["train_reward"])
        for key in ("hidden_sizes", "per_joint_actor"):
            if isinstance(data.get(key), list):
                data[key] = tuple(data[key])
        try:
            return cls(**data)
        except TypeError as exc:  # e.g. a value of the wrong kind deep inside EnvConfig
            raise ConfigError(f"train config: {exc}") from None


def _layer_sizes(name: str, value: Any, expected: str) -> tuple[int, ...]:
    sizes = tuple(value) if isinstance(value, (list, tuple)) else None
    if not sizes or any(isinstance(h, bool) or not isinstance(h, int) or h < 1 for h in sizes):
        raise ConfigError(f"{name}: {value!r}, {expected} a non-empty list of positive integers")
    return sizes


def _merge(base: Mapping[str, Any], over: Mapping[str, Any]) -> dict[str, Any]:
    out = dict(base)
    for k, v in over.items():
        out[k] = _merge(out[k], v) if isinstance(v, Mapping) and isinstance(out.get(k), Mapping) else v
    return out


# ---- results -----------------------------------------------------------------------------
@dataclass(frozen=True)
class CurvePoint:
    steps: int  # env steps, all envs together
    wall_seconds: float  # since training started, evaluations included
    reward: float  # 2000-step deterministic score
    term_sums: dict[str, float]
    eval_seconds: float = 0.0  # of wall_seconds, the part spent in evaluations


@dataclass(frozen=True)
class TrainResult:
    final_reward: float
    final_term_sums: dict[str, float]
    curve: list[CurvePoint]
    model_path: Path | None
    out_dir: Path | None
    pruned: bool
    steps: int
    wall_seconds: float
    best_reward: float = float("nan")
    best_model_path: Path | None = None


# ---- observation normaliser and policy controller ---------------------------------------
@dataclass(frozen=True)
class ObsNormalizer:
    """VecNormalize's observation transform with frozen statistics."""

    mean: np.ndarray
    var: np.ndarray
    epsilon: float = 1e-8
    clip: float = 10.0

    def __call__(self, obs: np.ndarray) -> np.ndarray:
        z = (np.asarray(obs, dtype=np.float64) - self.mean) / np.sqrt(self.var + self.epsilon)
        return np.clip(z, -self.clip, self.clip).astype(np.float32)

    def to_dict(self) -> dict[str, Any]:
        return {"mean": self.mean.tolist(), "var": self.var.tolist(), "epsilon": self.epsilon, "clip": self.clip}

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> ObsNormalizer:
        return cls(np.asarray(d["mean"], dtype=np.float64), np.asarray(d["var"], dtype=np.float64), float(d["epsilon"]), float(d["clip"]))

    @classmethod
    def from_vecnormalize(cls, venv: Any) -> ObsNormalizer:
        rms = venv.obs_rms
        var = np.array(rms.var, dtype=np.float64)
        if getattr(venv, "pool_joint_scales", False):
            var = pooled_joint_variance(var)
        return cls(np.array(rms.mean, dtype=np.float64), var, float(venv.epsilon), float(venv.clip_obs))


def pooled_joint_variance(var: np.ndarray) -> np.ndarray:
    """Each tracking channel's variances replaced by their mean over the 15 joints."""
    pooled = np.array(var, dtype=np.float64)
    for channel in TRACKING_JOINT_CHANNELS:
        pooled[channel] = pooled[channel].mean()
    return pooled


@functools.cache
def _pooled_vec_normalize_class() -> Any:
    from stable_baselines3.common.vec_env import VecNormalize

    class PooledVecNormalize(VecNormalize):
        """VecNormalize whose running statistics are per input, as SB3's, but which divides each
        tracking channel by one pooled scale (TrainConfig.pool_joint_scales)."""

        pool_joint_scales = True

        def _normalize_obs(self, obs: np.ndarray, obs_rms: Any) -> np.ndarray:
            scale = np.sqrt(pooled_joint_variance(obs_rms.var) + self.epsilon)
            return np.clip((obs - obs_rms.mean) / scale, -self.clip_obs, self.clip_obs)

        def _unnormalize_obs(self, obs: np.ndarray, obs_rms: Any) -> np.ndarray:
            return obs * np.sqrt(pooled_joint_variance(obs_rms.var) + self.epsilon) + obs_rms.mean

    return PooledVecNormalize


class PolicyController:
    """A trained policy as a `sila_core.env.Controller`: targets = env.action_to_targets(action).

    Deterministic (the mean action). Unpacks as `model, normalizer = load_policy(path)`.
    """

    def __init__(
        self, model: Any, normalizer: ObsNormalizer | None, env_config: EnvConfig, name: str = "policy",
        features: str = "none",
        action_repeat: int = 1,
    ) -> None:
        self.model = model
        self.normalizer = normalizer
        self.env_config = env_config
        self.name = name
        self.features = features
        self.action_repeat = action_repeat
        self._env: ImitationEnv | None = None
        self._count = 0
        self._held = np.zeros(NUM_JOINTS)

    def action(self, policy_obs: np.ndarray) -> np.ndarray:
        """The deterministic action for a policy observation (env observation + features).

        The same numbers as `model.predict(obs, deterministic=True)` (tested), without its
        per-call overhead: predict switches every module's training mode and builds a
        distribution object each call, 1.7 ms of a 2.3 ms evaluation step for PPO.
        """
        import torch

        obs = self.normalizer(policy_obs) if self.normalizer is not None else np.asarray(policy_obs, dtype=np.float32)
        policy = self.model.policy
        with torch.no_grad():
            obs_t = torch.as_tensor(obs, dtype=torch.float32, device=policy.device).reshape(1, -1)
            action = _deterministic_action(policy, obs_t).cpu().numpy().reshape(policy.action_space.shape)
        if policy.squash_output:
            action = policy.unscale_action(action)
        else:
            action = np.clip(action, policy.action_space.low, policy.action_space.high)
        return np.asarray(action, dtype=np.float64)

    def targets(self, env: ImitationEnv, observation: np.ndarray) -> np.ndarray:
        if env is not self._env:  # a new episode (evaluate() makes a fresh env each time)
            self._env, self._count = env, 0
            self.model.policy.set_training_mode(False)  # as predict() does; learn() may have changed it
        if self._count % self.action_repeat == 0:
            self._held = self.action(policy_observation(env, observation, self.features))
        self._count += 1
        return env.action_to_targets(self._held)

    def __iter__(self):  # noqa: ANN204 - tuple-style unpacking (model, normalizer)
        return iter((self.model, self.normalizer))


def _deterministic_action(policy: Any, obs: Any) -> Any:
    """The policy's deterministic action before clipping/unscaling: SB3's `_predict`, with the
    mean taken straight from the network where SB3 would build a distribution for it."""
    import torch
    from stable_baselines3.common.distributions import DiagGaussianDistribution
    from stable_baselines3.common.policies import ActorCriticPolicy
    from stable_baselines3.sac.policies import SACPolicy

    if isinstance(policy, ActorCriticPolicy) and isinstance(policy.action_dist, DiagGaussianDistribution):
        features = policy.extract_features(obs, policy.pi_features_extractor)
        return policy.action_net(policy.mlp_extractor.forward_actor(features))
    if isinstance(policy, SACPolicy) and not policy.actor.use_sde:
        mean, _, _ = policy.actor.get_action_dist_params(obs)
        return torch.tanh(mean)  # the squashed Gaussian's mode
    return policy._predict(obs, deterministic=True)


def _algo_class(algo: str) -> Any:
    from stable_baselines3 import PPO, SAC

    return {"ppo": PPO, "sac": SAC}[algo]


class CorrelatedNoise:
    """Unit-variance Gaussian noise, correlated in time: z_t = rho z_(t-1) + sqrt(1 - rho^2) e_t.

    White noise on 240 Hz PD targets makes the joint velocities jitter, and the policy that
    scores best under that jitter is not the one that scores best without it: feedback on the
    pose error then amplifies the noise into velocity error. Letter B, a linear controller
    ref + k (ref - q), target noise of std 0.03 rad, 1000 steps (mean of 2 noise seeds): under
    white noise k barely matters on the paper's reward (942.5 at k = 0, 944.2 at 2, 943.6 at 4)
    and k = 0 is best on PPO's softer-velocity train_reward (894.7 against 879.0 at 4); under
    AR(1) noise with rho 0.98, k = 4 is clearly best on both (987.7 against 960.3 at k = 0 on the
    paper's reward). Without noise k = 4 is best too (1992.2 per 2000 steps; retargeting 1974.7).
    Pink noise (Eberhard et al., ICLR 2023) makes the same case for correlated exploration.
    """

    def __init__(self, correlation: float, seed: int | None) -> None:
        self.correlation = float(correlation)
        self._rng = np.random.default_rng(seed)
        self._state: np.ndarray | None = None

    def sample(self, shape: tuple[int, ...]) -> np.ndarray:
        white = self._rng.standard_normal(shape)
        if self._state is None or self._state.shape != shape:
            self._state = white
        else:
            rho = self.correlation
            self._state = rho * self._state + np.sqrt(1.0 - rho * rho) * white
        return self._state


@functools.cache
def _residual_sac_class() -> Any:
    from stable_baselines3 import SAC

    class ResidualSAC(SAC):
        """SAC whose actor waits `actor_delay_updates` gradient steps (critic burn-in) and
        learns at `actor_lr_scale` times the critic's rate.

        Residual SAC starts at retargeting; an actor that follows a critic fitted on a few
        thousand samples walks away from it (the NOTES prototype fell from 1893 to ~1840).
        Zero learning rate leaves Adam's step exactly zero. Saved zips load with SAC.load.
        """

        actor_delay_updates: int = 0
        actor_lr_scale: float = 1.0
        noise_correlation: float = 0.0
        ent_coef_schedule: tuple[float, float, int] | None = None  # (start, final, env steps)
        _noise: CorrelatedNoise | None = None

        def _update_learning_rate(self, optimizers: Any) -> None:
            super()._update_learning_rate(optimizers)
            if self.ent_coef_schedule is not None:
                start, final, steps = self.ent_coef_schedule
                frac = min(1.0, self.num_timesteps / steps)
                self.ent_coef_tensor.fill_(start + frac * (final - start))
            scale = 0.0 if self._n_updates < self.actor_delay_updates else self.actor_lr_scale
            for group in self.actor.optimizer.param_groups:
                group["lr"] = group["lr"] * scale

        def _sample_action(self, learning_starts: int, action_noise: Any = None, n_envs: int = 1) -> tuple[Any, Any]:
            """SB3's sampling, except that after the warm-up the Gaussian noise of the squashed
            policy is an AR(1) process per env and joint (see CorrelatedNoise) when
            noise_correlation > 0. Off-policy SAC may explore with any noise."""
            if self.noise_correlation <= 0 or self.num_timesteps < learning_starts or action_noise is not None:
                return super()._sample_action(learning_starts, action_noise, n_envs)
            import torch

            if self._noise is None:
                self._noise = CorrelatedNoise(self.noise_correlation, self.seed)
            obs, _ = self.policy.obs_to_tensor(self._last_obs)
            with torch.no_grad():
                mean, log_std, _ = self.actor.get_action_dist_params(obs)
            noise = self._noise.sample(tuple(mean.shape))
            scaled = np.tanh(mean.numpy() + np.exp(log_std.numpy()) * noise)
            return self.policy.unscale_action(scaled), scaled

        def _excluded_save_params(self) -> list[str]:
            return [*super()._excluded_save_params(), "_noise"]

    return ResidualSAC


def load_policy(path: str | Path) -> PolicyController:
    """Load a SiLa policy zip (or any SB3 PPO/SAC zip with a matching observation space)."""
    path = Path(path)
    if not path.is_file():
        raise PolicyError(f"{path}: no such file, expected an SB3 policy .zip written by `sila-orchestrate train`")
    if not zipfile.is_zipfile(path):
        raise PolicyError(f"{path}: not a zip archive, expected an SB3 policy .zip")
    with zipfile.ZipFile(path) as zf:
        names = set(zf.namelist())
        if "data" not in names or "policy.pth" not in names:
            raise PolicyError(f"{path}: a zip without SB3's data and policy.pth, expected an SB3 policy .zip")
        meta = json.loads(zf.read(POLICY_META)) if POLICY_META in names else {}
        try:
            data = json.loads(zf.read("data"))
        except (json.JSONDecodeError, UnicodeDecodeError):
            raise PolicyError(f"{path}: SB3 data is not readable JSON, expected an SB3 policy .zip") from None
    layout = meta.get("obs_layout", OBS_LAYOUT)
    features = meta.get("policy_features", "none")
    if features not in FEATURE_SETS or layout != observation_layout(features):
        expected = " or ".join(observation_layout(f) for f in FEATURE_SETS)
        raise PolicyError(f"{path}: trained for observation layout {layout}, expected {expected}")
    algo = meta.get("algo") or _guess_algo(data)
    if algo not in ALGOS:
        raise PolicyError(f"{path}: policy class {algo!r}, expected a PPO or SAC policy")
    import torch

    torch.set_num_threads(1)
    try:
        model = _algo_class(algo).load(path, device="cpu")
    except Exception as exc:  # SB3 raises many kinds on a damaged or foreign zip
        raise PolicyError(f"{path}: SB3 could not load it ({type(exc).__name__}), expected an SB3 {algo.upper()} zip") from None
    obs_shape = tuple(model.observation_space.shape or ())
    if obs_shape != (observation_size(features),):
        raise PolicyError(
            f"{path}: trained for observations of shape {obs_shape}, expected ({observation_size(features)},) ({layout})"
        )
    act_shape = tuple(model.action_space.shape or ())
    if act_shape != (NUM_JOINTS,):
        raise PolicyError(f"{path}: actions of shape {act_shape}, expected ({NUM_JOINTS},)")
    normalizer = ObsNormalizer.from_dict(meta["normalizer"]) if meta.get("normalizer") else None
    env_config = EnvConfig.from_dict(meta["env"]) if meta.get("env") else EnvConfig()
    return PolicyController(
        model, normalizer, env_config, name=f"{algo}:{path.parent.name or path.stem}", features=features,
        action_repeat=int(meta.get("action_repeat", 1)),
    )


def _guess_algo(data: Mapping[str, Any]) -> str | None:
    text = json.dumps(data.get("policy_class", ""))
    if "ActorCritic" in text:
        return "ppo"
    if "SACPolicy" in text or "sac.policies" in text:
        return "sac"
    return None


def evaluate_policy(path: str | Path, motion: ReferenceMotion, steps: int = 2000) -> EvaluationResult:
    """Score a saved policy with the same fixed protocol as retargeting."""
    ctrl = load_policy(path)
    return evaluate(ctrl, motion, steps, ctrl.env_config, name=ctrl.name)


# ---- environment construction -------------------------------------------------------------
class _EnvFactory:
    """Builds one training env (its wrappers in order)."""

    def __init__(
        self, motion: ReferenceMotion, config: EnvConfig, features: str, reward_offset: float = 0.0, repeat: int = 1,
        velocity_window: int = 1,
    ) -> None:
        self.motion = motion
        self.config = config
        self.features = features
        self.reward_offset = reward_offset
        self.repeat = repeat
        self.velocity_window = velocity_window

    def __call__(self) -> Any:
        import torch
        from stable_baselines3.common.monitor import Monitor

        torch.set_num_threads(1)  # workers only step physics; never let torch spawn threads there
        env: Any = ImitationEnv(self.motion, self.config)
        if self.velocity_window > 1:
            env = WindowedVelocityReward(env, self.velocity_window)
        if self.repeat > 1:
            env = ActionRepeat(env, self.repeat)
        if self.features != "none":
            env = FeatureWrapper(env, self.features)
        env = Monitor(env)  # records the true episode rewards
        if self.reward_offset:
            env = gym.wrappers.TransformReward(env, lambda r, b=self.reward_offset: r - b)
        return env


def _make_vec_env(config: TrainConfig, motion: ReferenceMotion) -> Any:
    from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

    env_config = config.env if config.train_reward is None else replace(config.env, reward=config.train_reward)
    fns = [
        _EnvFactory(motion, env_config, config.policy_features, config.reward_offset, config.action_repeat,
                    config.train_velocity_window)
        for _ in range(config.n_envs)
    ]
    # All envs step in this process. An env step takes ~0.2 ms and a SubprocVecEnv pipe round
    # trip ~0.6 ms, so worker processes cost more than they save at this env's speed: PPO fast
    # on letter A ran 854 env steps/s with 2 SubprocVecEnv workers, 1,395 with the same 2 envs
    # in process and 2,236 with 8 (one policy forward serves all 8).
    venv = DummyVecEnv(fns)
    if config.normalize_observations:
        # Rewards are already in [0, 1] per step; normalising them would only add noise.
        klass = _pooled_vec_normalize_class() if config.pool_joint_scales else VecNormalize
        venv = klass(venv, norm_obs=True, norm_reward=False, gamma=float(config.algo_params.get("gamma", 0.99)))
    return venv


def _build_model(config: TrainConfig, venv: Any) -> Any:
    import torch

    params = dict(config.algo_params)
    policy_kwargs: dict[str, Any] = {}
    hs = list(config.hidden_sizes)
    policy_kwargs["net_arch"] = {"pi": hs, "vf": hs} if config.algo == "ppo" else {"pi": hs, "qf": hs}
    log_std_init = params.pop("log_std_init", None)
    params.pop("log_std_final", None), params.pop("log_std_anneal_steps", None)  # train() applies them
    lr_final, lr_anneal_steps = params.pop("learning_rate_final", None), params.pop("learning_rate_anneal_steps", None)
    if lr_final is not None:
        from stable_baselines3.common.utils import LinearSchedule

        # SB3 schedules run on the fraction of learn()'s total_timesteps; convert env steps to it
        # (above 1 when the anneal outlasts the run: the rate then ends part-way down).
        lr0 = float(params.get("learning_rate", 3e-4))
        end_fraction = lr_anneal_steps / max(config.total_steps, 1)
        params["learning_rate"] = LinearSchedule(lr0, float(lr_final), end_fraction)
    action_init_gain = params.pop("action_init_gain", None)
    weight_decay = params.pop("weight_decay", None)
    if "ortho_init" in params:
        policy_kwargs["ortho_init"] = params.pop("ortho_init")
    if "n_critics" in params:
        policy_kwargs["n_critics"] = params.pop("n_critics")
    if config.algo == "ppo" and log_std_init is not None:
        policy_kwargs["log_std_init"] = float(log_std_init)
    if weight_decay:
        policy_kwargs["optimizer_kwargs"] = {"weight_decay": float(weight_decay)}
    if config.algo == "sac" and isinstance(params.get("train_freq"), list):
        params["train_freq"] = tuple(params["train_freq"])
    actor_delay = int(params.pop("actor_delay_updates", 0))
    actor_lr_scale = float(params.pop("actor_lr_scale", 1.0))
    noise_correlation = float(params.pop("noise_correlation", 0.0))
    klass = _residual_sac_class() if config.algo == "sac" else _algo_class(config.algo)
    policy: Any = "MlpPolicy"
    joint_critic_arch = params.pop("joint_critic_arch", None)
    joint_critic_with_mlp = params.pop("joint_critic_with_mlp", True)
    ent_coef_final = params.pop("ent_coef_final", None)
    ent_coef_anneal_steps = params.pop("ent_coef_anneal_steps", None)
    if config.per_joint_actor is not None:
        from sila_core import joint_policy

        policy = joint_policy.PerJointSACPolicy if config.algo == "sac" else joint_policy.PerJointActorCriticPolicy
        policy_kwargs["joint_net_arch"] = list(config.per_joint_actor)
        if joint_critic_arch is not None:
            policy_kwargs["joint_critic_arch"] = list(joint_critic_arch)
            policy_kwargs["joint_critic_with_mlp"] = bool(joint_critic_with_mlp)
    model = klass(policy, venv, seed=config.seed, device="cpu", verbose=0, policy_kwargs=policy_kwargs, **params)
    # A logger with no outputs: SB3's default creates an empty SB3-<date> folder in /tmp per learn().
    from stable_baselines3.common.logger import Logger

    model.set_logger(Logger(folder=None, output_formats=[]))
    if config.algo == "sac":
        model.actor_delay_updates, model.actor_lr_scale = actor_delay, actor_lr_scale
        model.noise_correlation = noise_correlation
        if ent_coef_final is not None:
            model.ent_coef_schedule = (float(params["ent_coef"]), float(ent_coef_final), int(ent_coef_anneal_steps))
    elif noise_correlation > 0:
        model.policy.exploration_noise = CorrelatedNoise(noise_correlation, config.seed)
    with torch.no_grad():
        if config.algo == "sac":
            actor = model.policy.actor
            if action_init_gain is not None:
                # Residual SAC should start at retargeting: a near-zero mean layer makes the
                # initial deterministic action ~0 (PPO gets this from SB3's gain-0.01 init).
                torch.nn.init.orthogonal_(actor.mu.weight, gain=float(action_init_gain))
                actor.mu.bias.zero_()
            if log_std_init is not None:
                # SB3's SAC ignores log_std_init without gSDE; start the exploration noise small
                # by setting the bias of the state-dependent log-std head instead.
                actor.log_std.weight.mul_(0.01)
                actor.log_std.bias.fill_(float(log_std_init))
        elif action_init_gain is not None:
            torch.nn.init.orthogonal_(model.policy.action_net.weight, gain=float(action_init_gain))
            model.policy.action_net.bias.zero_()
    return model


# ---- atomic writes ------------------------------------------------------------------------
def _atomic_write(path: Path, write: Callable[[str], None]) -> None:
    # Keep the real suffix on the temp name: SB3's save appends ".zip" to names without it.
    fd, tmp = tempfile.mkstemp(prefix=f".{path.stem}.", suffix=path.suffix or ".tmp", dir=path.parent)
    os.close(fd)
    try:
        write(tmp)
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)  # mkstemp makes 0600; give the usual permissions
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def _write_json(path: Path, obj: Any) -> None:
    _atomic_write(path, lambda tmp: Path(tmp).write_text(json.dumps(obj, indent=2, default=str) + "\n"))


def curve_table(curve: list[CurvePoint]) -> Any:
    import pyarrow as pa

    cols: dict[str, Any] = {
        "steps": pa.array([c.steps for c in curve], pa.int64()),
        "wall_seconds": pa.array([c.wall_seconds for c in curve], pa.float64()),
        "eval_seconds": pa.array([c.eval_seconds for c in curve], pa.float64()),
        "reward": pa.array([c.reward for c in curve], pa.float64()),
    }
    for t in TERMS:
        cols[f"sum_{t}"] = pa.array([c.term_sums.get(t, float("nan")) for c in curve], pa.float64())
    return pa.table(cols)


def read_curve(path: str | Path) -> list[CurvePoint]:
    import pyarrow.parquet as pq

    rows = pq.read_table(Path(path)).to_pylist()
    return [
        CurvePoint(
            int(r["steps"]), float(r["wall_seconds"]), float(r["reward"]),
            {t: float(r[f"sum_{t}"]) for t in TERMS}, float(r.get("eval_seconds", 0.0)),
        )
        for r in rows
    ]


def _write_curve(path: Path, curve: list[CurvePoint]) -> None:
    import pyarrow.parquet as pq

    table = curve_table(curve)
    _atomic_write(path, lambda tmp: pq.write_table(table, tmp))


def save_policy(model: Any, path: Path, config: TrainConfig, normalizer: ObsNormalizer | None, extra: Mapping[str, Any] | None = None) -> Path:
    """SB3 zip plus SiLa's metadata entry, written atomically."""
    meta = {
        "format": "sila-policy-1",
        "algo": config.algo,
        "obs_layout": observation_layout(config.policy_features),
        "policy_features": config.policy_features,
        "action_repeat": config.action_repeat,
        "env": config.env.to_dict(),
        "normalizer": normalizer.to_dict() if normalizer is not None else None,
        "train_config": config.to_dict(),
        **(dict(extra) if extra else {}),
    }

    def write(tmp: str) -> None:
        model.save(tmp)
        with zipfile.ZipFile(tmp, "a") as zf:
            zf.writestr(POLICY_META, json.dumps(meta))

    _atomic_write(path, write)
    return path


def git_commit() -> str | None:
    try:
        out = subprocess.run(
            ["git", "rev-parse", "HEAD"], cwd=Path(__file__).resolve().parent, capture_output=True, text=True, timeout=5
        )
    except (OSError, subprocess.SubprocessError):
        return None
    if out.returncode != 0:
        return None
    commit = out.stdout.strip()
    dirty = subprocess.run(
        ["git", "status", "--porcelain", "--untracked-files=no"], cwd=Path(__file__).resolve().parent,
        capture_output=True, text=True, timeout=5,
    ).stdout.strip()
    return commit + ("-dirty" if dirty else "")


# ---- training -----------------------------------------------------------------------------
class _Progress:
    """A rich progress bar: steps, last evaluation, steps/s, ETA."""

    def __init__(self, total: int, label: str) -> None:
        from rich.progress import (
            BarColumn,
            MofNCompleteColumn,
            Progress,
            TextColumn,
            TimeElapsedColumn,
            TimeRemainingColumn,
        )

        self._bar = Progress(
            TextColumn("[bold]{task.description}"), BarColumn(), MofNCompleteColumn(),
            TextColumn("reward {task.fields[reward]}"), TextColumn("{task.fields[sps]} steps/s"),
            TimeElapsedColumn(), TextColumn("ETA"), TimeRemainingColumn(), transient=False,
        )
        self._total = total
        self._task = self._bar.add_task(label, total=total, reward="-", sps="-")
        self._bar.start()

    def update(self, steps: int, sps: float, reward: float | None = None) -> None:
        fields_: dict[str, Any] = {"sps": f"{sps:.0f}"}
        if reward is not None:
            fields_["reward"] = f"{reward:.1f}"
        # PPO rolls out whole n_steps batches, so the last one can pass the budget a little.
        self._bar.update(self._task, completed=min(steps, self._total), **fields_)

    def close(self) -> None:
        self._bar.stop()


def train(
    config: TrainConfig,
    motion: ReferenceMotion,
    out_dir: Path | None = None,
    *,
    progress: bool = False,
    on_evaluation: Callable[[CurvePoint], bool] | None = None,
) -> TrainResult:
    """Train one policy; evaluate every `config.eval_every` steps (and at 0 and at the end).

    `on_evaluation(point)` is called after each evaluation; returning True stops training
    (TrainResult.pruned is True), e.g. for Optuna pruning.
    """
    import torch
    from stable_baselines3.common.callbacks import BaseCallback
    from stable_baselines3.common.utils import set_random_seed

    if not isinstance(config, TrainConfig):
        raise ConfigError(f"config: {type(config).__name__}, expected a TrainConfig")
    if not isinstance(motion, ReferenceMotion):
        raise ConfigError(f"motion: {type(motion).__name__}, expected a ReferenceMotion")
    torch.set_num_threads(1)
    set_random_seed(config.seed)
    out = Path(out_dir) if out_dir is not None else None
    if out is not None:
        out.mkdir(parents=True, exist_ok=True)
        _write_json(out / "config.json", config.to_dict())
    run_info: dict[str, Any] = {
        "seed": config.seed,
        "git_commit": git_commit(),
        "motion": motion.name,
        "motion_source": motion.source,
        "started_unix": time.time(),
        "status": "running",
        "versions": _versions(),
    }
    if out is not None:
        _write_json(out / "run.json", run_info)

    venv = _make_vec_env(config, motion)
    bar = _Progress(config.total_steps, f"{config.algo} {config.preset} {motion.name}") if progress else None
    curve: list[CurvePoint] = []
    state = {"pruned": False, "eval_seconds": 0.0, "best": -float("inf"), "next_eval": config.eval_every}
    start = time.perf_counter()
    model = None
    try:
        model = _build_model(config, venv)

        def normalizer() -> ObsNormalizer | None:
            return ObsNormalizer.from_vecnormalize(venv) if config.normalize_observations else None

        def do_eval(steps: int) -> CurvePoint:
            t0 = time.perf_counter()
            ctrl = PolicyController(
                model, normalizer(), config.env, features=config.policy_features, action_repeat=config.action_repeat
            )
            res = evaluate(ctrl, motion, config.eval_steps, config.env)
            state["eval_seconds"] += time.perf_counter() - t0
            point = CurvePoint(steps, time.perf_counter() - start, res.total, dict(res.term_sums), state["eval_seconds"])
            curve.append(point)
            if out is not None:
                # Checkpoint before the curve, so every curve row has its checkpoint on disk.
                save_policy(model, out / MODEL_FILE, config, ctrl.normalizer, {"steps": steps, "reward": res.total})
                if config.checkpoint_best and res.total > state["best"]:
                    save_policy(model, out / BEST_MODEL_FILE, config, ctrl.normalizer, {"steps": steps, "reward": res.total})
                _write_curve(out / CURVE_FILE, curve)
            state["best"] = max(state["best"], res.total)
            if bar is not None:
                bar.update(steps, _train_sps(point), res.total)
            if on_evaluation is not None and on_evaluation(point):
                state["pruned"] = True
            return point

        anneal_steps = config.algo_params.get("log_std_anneal_steps")

        class _Callback(BaseCallback):
            def _on_rollout_start(self) -> None:
                if anneal_steps is None:
                    return
                # Explore widely early (fast learning), less later: with a fixed log-std -1.0 the
                # deterministic score peaked and then slid (letter E: 1959.8 at 338 s, 1958.2 at 595 s).
                frac = min(1.0, self.num_timesteps * config.action_repeat / anneal_steps)
                p = config.algo_params
                value = p["log_std_init"] + frac * (p["log_std_final"] - p["log_std_init"])
                with torch.no_grad():
                    self.model.policy.log_std.fill_(float(value))

            def _on_step(self) -> bool:
                n = self.num_timesteps * config.action_repeat  # env (control) steps
                if bar is not None and n % 500 < config.n_envs * config.action_repeat:
                    elapsed = time.perf_counter() - start - state["eval_seconds"]
                    bar.update(n, n / max(elapsed, 1e-9))
                if n >= state["next_eval"] and n < config.total_steps:
                    while state["next_eval"] <= n:
                        state["next_eval"] += config.eval_every
                    do_eval(n)
                    if state["pruned"]:
                        return False
                return True

        do_eval(0)
        if not state["pruned"] and config.total_steps > 0:
            decisions = -(-config.total_steps // config.action_repeat)
            model.learn(total_timesteps=decisions, callback=_Callback(), progress_bar=False)
            if not state["pruned"]:
                do_eval(int(model.num_timesteps) * config.action_repeat)
    except BaseException as exc:
        run_info["status"] = "failed"
        run_info["error"] = f"{type(exc).__name__}: {exc}"
        raise
    finally:
        if bar is not None:
            bar.close()
        venv.close()
        run_info["wall_seconds"] = time.perf_counter() - start
        if run_info["status"] == "running":
            run_info["status"] = "pruned" if state["pruned"] else "finished"
        if out is not None:
            run_info["curve_rows"] = len(curve)
            _write_json(out / "run.json", run_info)

    last = curve[-1]
    best_path = out / BEST_MODEL_FILE if out is not None and config.checkpoint_best else None
    return TrainResult(
        final_reward=last.reward,
        final_term_sums=dict(last.term_sums),
        curve=curve,
        model_path=out / MODEL_FILE if out is not None else None,
        out_dir=out,
        pruned=bool(state["pruned"]),
        steps=last.steps,
        wall_seconds=run_info["wall_seconds"],
        best_reward=float(state["best"]),
        best_model_path=best_path,
    )


def _train_sps(point: CurvePoint) -> float:
    t = point.wall_seconds - point.eval_seconds
    return point.steps / t if t > 0 else 0.0


def _versions() -> dict[str, str]:
    import gymnasium
    import stable_baselines3
    import torch

    return {"stable_baselines3": stable_baselines3.__version__, "torch": torch.__version__, "gymnasium": gymnasium.__version__}


def config_with(config: TrainConfig, **changes: Any) -> TrainConfig:
    """`dataclasses.replace` that re-validates (frozen configs are validated in __post_init__)."""
    return replace(config, **changes)
