"""`TrainConfig`: one training run. Its defaults are the `fast` PPO preset.

Build other presets with `TrainConfig.from_preset(algo, preset, **overrides)`; the values of each
are in `sila_core.learning.presets`, and why each was chosen is in docs/presets.md.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import asdict, dataclass, field, fields, replace
from types import MappingProxyType
from typing import Any

from sila_core.env import EnvConfig, RewardConfig
from sila_core.errors import ConfigError, reject_unknown_keys, shown
from sila_core.learning.features import FEATURE_SETS, TRACKING_SETS
from sila_core.learning.motion_mix import MotionMix
from sila_core.learning.presets import PRESET_VALUES
from sila_core.learning.sb3_ranges import check_sb3_params

ALGOS: tuple[str, ...] = ("ppo", "sac")
PRESETS: tuple[str, ...] = ("fast", "paper", "paper-tuned", "spell")
ACTIVATIONS: dict[str, str] = {"relu": "ReLU", "tanh": "Tanh"}  # the name of each one's torch.nn module

# SB3 constructor keyword arguments a config may set (SB3 2.9). SiLa sets policy, env, seed,
# device, verbose and policy_kwargs itself.
SB3_KWARGS: dict[str, frozenset[str]] = {
    "ppo": frozenset(
        "learning_rate n_steps batch_size n_epochs gamma gae_lambda clip_range clip_range_vf normalize_advantage "
        "ent_coef vf_coef max_grad_norm use_sde sde_sample_freq target_kl stats_window_size".split()
    ),
    "sac": frozenset(
        "learning_rate buffer_size learning_starts batch_size tau gamma train_freq gradient_steps "
        "optimize_memory_usage n_steps ent_coef target_update_interval target_entropy use_sde sde_sample_freq "
        "use_sde_at_warmup stats_window_size".split()
    ),
}
# Keys SiLa routes itself (sila_core.learning.algorithms.build_model):
#   log_std_init        PPO: policy_kwargs; SAC: the bias of the log-std head
#   weight_decay        the optimiser's
#   action_init_gain    orthogonal-init gain of the action-mean layer, bias zeroed
#   learning_rate_final, learning_rate_anneal_steps
#                       learning_rate falls linearly to learning_rate_final over that many env
#                       steps, then holds
#   actor_delay_updates, actor_lr_scale
#                       SAC: critic burn-in and a slower actor (algorithms.ResidualSAC)
SPECIAL_KEYS: dict[str, frozenset[str]] = {
    "ppo": frozenset({"log_std_init", "weight_decay", "action_init_gain", "learning_rate_final",
                      "learning_rate_anneal_steps"}),
    "sac": frozenset({"log_std_init", "weight_decay", "action_init_gain", "actor_delay_updates", "actor_lr_scale",
                      "learning_rate_final", "learning_rate_anneal_steps"}),
}


def _freeze(d: Mapping[str, Any]) -> Mapping[str, Any]:
    return MappingProxyType(dict(d))


def _fast_ppo_params() -> dict[str, Any]:
    return {
        "learning_rate": 3e-4, "gamma": 0.95, "n_steps": 512, "batch_size": 256, "n_epochs": 5,
        "log_std_init": -1.0, "learning_rate_final": 3e-5, "learning_rate_anneal_steps": 500_000,
    }


@dataclass(frozen=True)
class TrainConfig:
    """One training run; the defaults are the `fast` PPO preset (docs/presets.md)."""

    algo: str = "ppo"
    preset: str = "fast"
    total_steps: int = 200_000
    seed: int = 0
    n_envs: int = 8  # envs stepped in the training process; one policy forward serves them all
    # Worker processes that step the n_envs envs (sila_core.learning.vec_env), 0: this process.
    # The numbers are the same either way; only the speed differs.
    env_workers: int = 0
    # PPO. True: a worker process collects each rollout while this process learns from the one
    # before (sila_core.learning.async_ppo): the rollouts are one update stale, corrected as in
    # decoupled PPO, and the two overlap on two cores. False: SB3's PPO, collect then update.
    # None: True for PPO, False for SAC (which has no rollouts).
    async_rollouts: bool | None = None
    # SAC. True: each gradient step runs as one compiled function (sila_core.learning.sac_update),
    # the same step as SB3's SAC.train up to float rounding, at a fraction of its per-operation
    # cost. False: SB3's SAC.train.
    compiled_update: bool = False
    # SAC with compiled_update and env_workers >= 1. True: the gradient steps of each train call run
    # one per env step of the collection that follows, each while the env workers step the envs, so
    # learner and simulation share the two cores. The collecting policy then lags the learner by
    # up to one train call's steps, on a fixed schedule (the same seed gives the same run).
    # False: SB3's order, all gradient steps between two collections.
    overlap_updates: bool = False
    hidden_sizes: tuple[int, ...] = (128, 128)
    # None: the actor is an MLP over all inputs (hidden_sizes). A tuple: the actor is one MLP of
    # these sizes shared by the joints, each reading its own inputs (sila_core.learning.policies;
    # needs policy_features "tracking"); the critic keeps hidden_sizes.
    per_joint_actor: tuple[int, ...] | None = (32, 32)
    # The hidden layers' nonlinearity, actor and critic. SB3's PPO default is tanh, which costs
    # about 14x ReLU per element on a CPU; the paper's presets keep SB3's defaults.
    activation: str = "relu"
    # SB3 constructor kwargs (learning_rate, n_steps, batch_size, gamma, ...), plus the keys of
    # SPECIAL_KEYS that SiLa routes itself (log_std_init, weight_decay, ...).
    algo_params: Mapping[str, Any] = field(default_factory=_fast_ppo_params)
    env: EnvConfig = field(default_factory=EnvConfig.residual)
    normalize_observations: bool = True
    # One scale per "tracking" channel (velocity, pose error, reference velocity), pooled over
    # its 15 joints, instead of one per input: a per-joint actor shares its weights across
    # joints, so per-input scales would turn one learned gain into gains that differ per joint.
    pool_joint_scales: bool = True
    policy_features: str = "tracking"  # the policy's inputs, see sila_core.learning.features
    # Training reward = env reward - reward_offset (scores always use the env reward). Per-step
    # rewards sit near 0.95; centring lets a critic spend its capacity on the differences (a
    # constant shift changes no optimal policy here: episodes end only by time limit, which SB3
    # bootstraps).
    reward_offset: float = 0.0
    # The reward the training envs use (None: env.reward; scores always use env.reward).
    train_reward: RewardConfig | None = field(default_factory=lambda: RewardConfig(k_velocity=0.03, w_velocity=0.15))
    # Training only: the reward's velocity term from the mean velocities over this many control
    # steps instead of the instantaneous ones (sila_core.learning.train_reward; 1: instantaneous).
    train_velocity_window: int = 8
    # None: train on the one motion given to train(). A MotionMix: every episode draws a new motion
    # from it (words, letter strings, curves), and the given motion is only evaluated.
    motion_mix: MotionMix | None = None
    eval_every: int = 20_000  # env steps (all envs together) between evaluations
    eval_steps: int = 2000
    checkpoint_best: bool = True  # also keep best_model.zip

    def __post_init__(self) -> None:
        if self.algo not in ALGOS:
            raise ConfigError(f"algo: {shown(self.algo)}, expected one of {', '.join(ALGOS)}")
        if self.preset not in PRESETS:
            raise ConfigError(f"preset: {shown(self.preset)}, expected one of {', '.join(PRESETS)}")
        for name, low in (("total_steps", 0), ("seed", 0), ("n_envs", 1), ("env_workers", 0), ("eval_every", 1), ("eval_steps", 1),
                          ("train_velocity_window", 1)):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int) or v < low:
                raise ConfigError(f"{name}: {shown(v)}, expected an integer >= {low}")
        if self.env_workers > self.n_envs:
            raise ConfigError(f"env_workers: {shown(self.env_workers)}, expected at most n_envs ({self.n_envs})")
        if self.eval_steps > 2000:
            raise ConfigError(f"eval_steps: {shown(self.eval_steps)}, expected at most 2000 (the paper's protocol)")
        object.__setattr__(self, "hidden_sizes", _layer_sizes("hidden_sizes", self.hidden_sizes, "expected"))
        if self.per_joint_actor is not None:
            sizes = _layer_sizes("per_joint_actor", self.per_joint_actor, "expected null or")
            object.__setattr__(self, "per_joint_actor", sizes)
        if self.activation not in ACTIVATIONS:
            raise ConfigError(f"activation: {shown(self.activation)}, expected one of {', '.join(ACTIVATIONS)}")
        if not isinstance(self.env, EnvConfig):
            raise ConfigError(f"env: {type(self.env).__name__}, expected an EnvConfig")
        if self.policy_features not in FEATURE_SETS:
            raise ConfigError(f"policy_features: {shown(self.policy_features)}, expected one of {', '.join(FEATURE_SETS)}")
        if not _finite_number(self.reward_offset):
            raise ConfigError(f"reward_offset: {shown(self.reward_offset)}, expected a finite number")
        if self.train_reward is not None and not isinstance(self.train_reward, RewardConfig):
            raise ConfigError(f"train_reward: {type(self.train_reward).__name__}, expected a RewardConfig or null")
        if not isinstance(self.normalize_observations, bool):
            raise ConfigError(f"normalize_observations: {shown(self.normalize_observations)}, expected true or false")
        if self.motion_mix is not None and not isinstance(self.motion_mix, MotionMix):
            raise ConfigError(f"motion_mix: {type(self.motion_mix).__name__}, expected a MotionMix or null")
        if self.async_rollouts is None:
            object.__setattr__(self, "async_rollouts", self.algo == "ppo")
        if not isinstance(self.async_rollouts, bool):
            raise ConfigError(f"async_rollouts: {shown(self.async_rollouts)}, expected true or false")
        if self.async_rollouts and self.algo != "ppo":
            raise ConfigError(f"async_rollouts: true for {self.algo}, expected it only with algo ppo")
        if not isinstance(self.compiled_update, bool):
            raise ConfigError(f"compiled_update: {shown(self.compiled_update)}, expected true or false")
        if self.compiled_update and self.algo != "sac":
            raise ConfigError(f"compiled_update: true for {self.algo}, expected it only with algo sac")
        if not isinstance(self.pool_joint_scales, bool):
            raise ConfigError(f"pool_joint_scales: {shown(self.pool_joint_scales)}, expected true or false")
        self._check_algo_params()
        if not isinstance(self.overlap_updates, bool):
            raise ConfigError(f"overlap_updates: {shown(self.overlap_updates)}, expected true or false")
        if self.overlap_updates and not self.compiled_update:
            raise ConfigError("overlap_updates: true without compiled_update, expected compiled_update true"
                              " or overlap_updates false")
        if self.overlap_updates and self.env_workers == 0:
            # In one process the interleaved steps only lose the learner's caches (slower than SB3's order).
            raise ConfigError("overlap_updates: true with env_workers 0, expected env_workers 1 or more"
                              " or overlap_updates false")
        if self.compiled_update:
            p = self.algo_params
            for what, bad in (("ent_coef", str(p.get("ent_coef", "auto")).startswith("auto")),
                              ("use_sde", bool(p.get("use_sde"))),
                              ("target_update_interval", p.get("target_update_interval", 1) != 1),
                              ("n_steps", p.get("n_steps", 1) != 1), ("weight_decay", bool(p.get("weight_decay")))):
                if bad:
                    raise ConfigError(f"compiled_update: not available with algo_params.{what} {shown(p.get(what, 'auto'))}"
                                      " (sila_core.learning.sac_update runs a fixed ent_coef, no gSDE, 1-step returns,"
                                      " target updates every step, no weight decay), expected compiled_update false")
        if self.per_joint_actor is not None:
            if self.policy_features not in TRACKING_SETS:
                raise ConfigError(
                    "per_joint_actor: needs policy_features " + " or ".join(repr(f) for f in TRACKING_SETS)
                    + f" (per-joint inputs), got {shown(self.policy_features)}"
                )
            if self.algo_params.get("use_sde"):
                raise ConfigError("per_joint_actor: not available with algo_params.use_sde, expected use_sde false")
        if self.async_rollouts and self.algo_params.get("use_sde"):
            raise ConfigError("async_rollouts: not available with algo_params.use_sde, expected use_sde false")
        if self.pool_joint_scales and not (self.normalize_observations and self.policy_features in TRACKING_SETS):
            raise ConfigError(
                "pool_joint_scales: true, expected it only with normalize_observations: true and policy_features: "
                + " or ".join(TRACKING_SETS)
            )

    def _check_algo_params(self) -> None:
        if not isinstance(self.algo_params, Mapping):
            raise ConfigError(f"algo_params: {type(self.algo_params).__name__}, expected a mapping")
        allowed = SB3_KWARGS[self.algo] | SPECIAL_KEYS[self.algo]
        unknown = sorted(str(k) for k in set(self.algo_params) - allowed)
        if unknown:
            raise ConfigError(
                f"algo_params: unknown key(s) {', '.join(unknown)} for {self.algo}, expected some of {', '.join(sorted(allowed))}"
            )
        lr_anneal = [k for k in ("learning_rate_final", "learning_rate_anneal_steps") if k in self.algo_params]
        if len(lr_anneal) == 1:
            raise ConfigError(
                f"algo_params: learning_rate_final and learning_rate_anneal_steps go together, got only {lr_anneal[0]}"
            )
        for key in ("learning_rate", "gamma", "learning_rate_final"):
            v = self.algo_params.get(key)
            if v is not None and not (isinstance(v, (int, float)) and v > 0):
                raise ConfigError(f"algo_params.{key}: {shown(v)}, expected a positive number")
        for key in ("n_steps", "batch_size", "n_epochs", "gradient_steps", "buffer_size", "learning_starts",
                    "learning_rate_anneal_steps"):
            v = self.algo_params.get(key)
            if v is not None and (isinstance(v, bool) or not isinstance(v, int) or v < (0 if key == "learning_starts" else 1)):
                raise ConfigError(f"algo_params.{key}: {shown(v)}, expected a positive integer")
        # The ranges SB3 itself needs or that make training meaningless (gamma inf, n_steps 1).
        check_sb3_params(self.algo_params, "algo_params", self.algo)
        object.__setattr__(self, "algo_params", _freeze(self.algo_params))

    # ---- construction ------------------------------------------------------------------
    @classmethod
    def from_preset(cls, algo: str, preset: str = "fast", **overrides: Any) -> TrainConfig:
        """The preset's values, then `overrides` (algo_params, env and train_reward merge key by key)."""
        if algo not in ALGOS:
            raise ConfigError(f"algo: {shown(algo)}, expected one of {', '.join(ALGOS)}")
        if preset not in PRESETS:
            raise ConfigError(f"preset: {shown(preset)}, expected one of {', '.join(PRESETS)}")
        if (algo, preset) not in PRESET_VALUES:
            have = [p for p in PRESETS if (algo, p) in PRESET_VALUES]
            raise ConfigError(f"preset: {preset!r} is not defined for {algo}, expected one of {', '.join(have)}")
        base = _preset_values(algo, preset)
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
            elif key in ("train_reward", "motion_mix") and isinstance(val, Mapping) and base.get(key):
                data[key] = {**base[key], **val}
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
            "env_workers": self.env_workers,
            "async_rollouts": self.async_rollouts,
            "compiled_update": self.compiled_update,
            "overlap_updates": self.overlap_updates,
            "hidden_sizes": list(self.hidden_sizes),
            "per_joint_actor": None if self.per_joint_actor is None else list(self.per_joint_actor),
            "activation": self.activation,
            "algo_params": dict(self.algo_params),
            "env": self.env.to_dict(),
            "normalize_observations": self.normalize_observations,
            "pool_joint_scales": self.pool_joint_scales,
            "policy_features": self.policy_features,
            "reward_offset": self.reward_offset,
            "train_reward": None if self.train_reward is None else asdict(self.train_reward),
            "train_velocity_window": self.train_velocity_window,
            "motion_mix": None if self.motion_mix is None else self.motion_mix.to_dict(),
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
        # A config.json written before async_rollouts existed describes a run of SB3's loop.
        data.setdefault("async_rollouts", False)
        env = data.get("env")
        if isinstance(env, Mapping):
            data["env"] = EnvConfig.from_dict(dict(env))
        if isinstance(data.get("train_reward"), Mapping):
            reject_unknown_keys("train_reward", data["train_reward"], RewardConfig)
            data["train_reward"] = RewardConfig(**data["train_reward"])
        if data.get("motion_mix") is not None:
            data["motion_mix"] = MotionMix.from_dict(data["motion_mix"])
        for key in ("hidden_sizes", "per_joint_actor"):
            if isinstance(data.get(key), list):
                data[key] = tuple(data[key])
        try:
            return cls(**data)
        except TypeError as exc:  # e.g. a value of the wrong kind deep inside EnvConfig
            raise ConfigError(f"train config: {exc}") from None


def config_with(config: TrainConfig, **changes: Any) -> TrainConfig:
    """`dataclasses.replace` that re-validates (frozen configs are validated in __post_init__)."""
    return replace(config, **changes)


def _layer_sizes(name: str, value: Any, expected: str) -> tuple[int, ...]:
    sizes = tuple(value) if isinstance(value, (list, tuple)) else None
    if not sizes or any(isinstance(h, bool) or not isinstance(h, int) or h < 1 for h in sizes):
        raise ConfigError(f"{name}: {shown(value)}, {expected} a non-empty list of positive integers")
    return sizes


def _finite_number(value: Any) -> bool:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return False
    try:
        return math.isfinite(value)
    except OverflowError:  # an int too big for a float
        return False


def _merge(base: Mapping[str, Any], over: Mapping[str, Any]) -> dict[str, Any]:
    out = dict(base)
    for k, v in over.items():
        out[k] = _merge(out[k], v) if isinstance(v, Mapping) and isinstance(out.get(k), Mapping) else v
    return out


def _preset_values(algo: str, preset: str) -> dict[str, Any]:
    """The preset as a plain dict of TrainConfig fields (env and train_reward as dicts)."""
    values = TrainConfig().to_dict()
    values["async_rollouts"] = None  # the algorithm's default unless the preset says
    for key, val in PRESET_VALUES[(algo, preset)].items():
        if isinstance(val, (EnvConfig, MotionMix)):
            val = val.to_dict()
        elif isinstance(val, tuple):
            val = list(val)
        values[key] = dict(val) if isinstance(val, dict) else val
    values["algo"] = algo
    values["preset"] = preset
    return values
