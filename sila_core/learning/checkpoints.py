"""What a training run writes and reads back: policy zips (SB3's, with SiLa's metadata), the
deterministic policy controller, and learning curves.

A policy zip is an ordinary SB3 zip (`PPO.load` / `SAC.load` work on it) that also holds
`sila_policy.json`: the observation-normaliser statistics, the env config and the observation
layout, so the zip alone is a usable policy.
"""

from __future__ import annotations

import json
import zipfile
import zlib
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from sila_core.env import TERMS, EnvConfig, ImitationEnv
from sila_core.errors import PolicyError, SiLaError, shown
from sila_core.evaluation import EvaluationResult, evaluate
from sila_core.learning.algorithms import algo_class
from sila_core.learning.config import ALGOS, TrainConfig
from sila_core.learning.features import FEATURE_SETS, observation_layout, observation_size, policy_observation
from sila_core.learning.normalize import ObsNormalizer
from sila_core.model.hands import hand_model
from sila_core.motion import ReferenceMotion
from sila_core.util.io import atomic_write, check_input_file

# A policy saved for another observation layout (another size or meaning of the observation
# vector) is refused at load time.
OBS_LAYOUT = observation_layout("none")
POLICY_META = "sila_policy.json"
MODEL_FILE = "model.zip"
BEST_MODEL_FILE = "best_model.zip"
CURVE_FILE = "curve.parquet"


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


class PolicyController:
    """A trained policy as a `sila_core.env.Controller`: targets = env.action_to_targets(action).

    Deterministic (the mean action). Unpacks as `model, normalizer = load_policy(path)`.
    """

    def __init__(
        self, model: Any, normalizer: ObsNormalizer | None, env_config: EnvConfig, name: str = "policy",
        features: str = "none",
    ) -> None:
        self.model = model
        self.normalizer = normalizer
        self.env_config = env_config
        self.name = name
        self.features = features
        self._env: ImitationEnv | None = None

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
            self._env = env
            self.model.policy.set_training_mode(False)  # as predict() does; learn() may have changed it
        return env.action_to_targets(self.action(policy_observation(env, observation, self.features)))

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


def load_policy(path: str | Path) -> PolicyController:
    """Load a SiLa policy zip (or any SB3 PPO/SAC zip with a matching observation space).

    A missing, damaged or foreign zip, or a damaged `sila_policy.json` in it, is a PolicyError
    naming `path`."""
    path = Path(path)
    check_input_file(path, "an SB3 policy .zip written by `sila-orchestrate train`", PolicyError)
    if not zipfile.is_zipfile(path):
        raise PolicyError(f"{path}: not a zip archive, expected an SB3 policy .zip")
    try:
        with zipfile.ZipFile(path) as zf:
            names = set(zf.namelist())
            if "data" not in names or "policy.pth" not in names:
                raise PolicyError(f"{path}: a zip without SB3's data and policy.pth, expected an SB3 policy .zip")
            raw_meta = zf.read(POLICY_META) if POLICY_META in names else None
            raw_data = zf.read("data")
    # What zipfile raises on a truncated or altered archive (a bad CRC, a broken deflate stream,
    # an unknown compression method, an encrypted entry).
    except (zipfile.BadZipFile, zipfile.LargeZipFile, zlib.error, EOFError, OSError, ValueError, NotImplementedError,
            RuntimeError) as exc:
        raise PolicyError(f"{path}: a damaged zip archive ({type(exc).__name__}), expected an SB3 policy .zip") from None
    data = _json_object(path, raw_data, "SB3 data")
    meta = {} if raw_meta is None else _json_object(path, raw_meta, POLICY_META)
    env_dict = _meta_value(path, meta, "env", dict, None)
    try:
        env_config = EnvConfig.from_dict(env_dict) if env_dict else EnvConfig()
    except SiLaError as exc:
        raise PolicyError(f"{path}: {POLICY_META} {exc}") from None
    except (TypeError, ValueError) as exc:  # a value of the wrong kind deep inside
        raise PolicyError(f"{path}: {POLICY_META} env: {type(exc).__name__}, "
                          "expected the env config `sila-orchestrate train` writes") from None
    hand = env_config.sim.hand_model
    layout = _meta_value(path, meta, "obs_layout", str, OBS_LAYOUT)
    features = _meta_value(path, meta, "policy_features", str, "none")
    if features not in FEATURE_SETS or layout != observation_layout(features, hand):
        expected = " or ".join(observation_layout(f, hand) for f in FEATURE_SETS)
        raise PolicyError(f"{path}: trained for observation layout {layout[:80]}, expected {expected}")
    algo = _meta_value(path, meta, "algo", str, None) or _guess_algo(data)
    if algo not in ALGOS:
        raise PolicyError(f"{path}: policy class {shown(algo)}, expected a PPO or SAC policy")
    action_repeat = _meta_value(path, meta, "action_repeat", int, 1)
    if action_repeat != 1:
        raise PolicyError(f"{path}: trained with action_repeat {shown(action_repeat)}, "
                          "expected a policy queried every control step")
    normalizer = _normalizer(path, _meta_value(path, meta, "normalizer", dict, None), observation_size(features, hand))
    import torch

    torch.set_num_threads(1)
    try:
        model = algo_class(algo).load(path, device="cpu")
    except Exception as exc:  # SB3 raises many kinds on a damaged or foreign zip
        raise PolicyError(f"{path}: SB3 could not load it ({type(exc).__name__}), expected an SB3 {algo.upper()} zip") from None
    obs_shape = tuple(model.observation_space.shape or ())
    if obs_shape != (observation_size(features, hand),):
        raise PolicyError(
            f"{path}: trained for observations of shape {obs_shape}, expected ({observation_size(features, hand)},) ({layout})"
        )
    act_shape = tuple(model.action_space.shape or ())
    n = hand_model(hand).num_joints
    if act_shape != (n,):
        raise PolicyError(f"{path}: actions of shape {act_shape}, expected ({n},) for hand model {hand!r}")
    return PolicyController(model, normalizer, env_config, name=f"{algo}:{path.parent.name or path.stem}", features=features)


def _json_object(path: Path, raw: bytes, what: str) -> dict[str, Any]:
    try:
        doc = json.loads(raw)
    except (ValueError, RecursionError):  # not JSON, not UTF-8, or an integer of too many digits
        raise PolicyError(f"{path}: {what} is not readable JSON, expected an SB3 policy .zip") from None
    if not isinstance(doc, dict):
        raise PolicyError(f"{path}: {what} holds a JSON {type(doc).__name__}, expected a JSON object")
    return doc


def _meta_value(path: Path, meta: Mapping[str, Any], key: str, kind: type, default: Any) -> Any:
    """meta[key] (default when absent or null), refused unless of `kind` (bools are not ints)."""
    value = meta.get(key)
    if value is None:
        return default
    if not isinstance(value, kind) or (kind is int and isinstance(value, bool)):
        what = {str: "a string", int: "an integer", dict: "a JSON object"}[kind]
        raise PolicyError(f"{path}: {POLICY_META} {key} is {shown(value, 40)}, expected {what}")
    return value


def _normalizer(path: Path, d: Mapping[str, Any] | None, size: int) -> ObsNormalizer | None:
    """The saved observation statistics: `size` finite means, non-negative variances."""
    if not d:
        return None
    where = f"{path}: {POLICY_META} normalizer"
    try:
        norm = ObsNormalizer.from_dict(d)
    except KeyError as exc:
        raise PolicyError(f"{where}: no {exc.args[0]!r}, expected mean, var, epsilon and clip") from None
    except (TypeError, ValueError, OverflowError):
        raise PolicyError(f"{where}: values that are not numbers, expected mean, var, epsilon and clip numbers") from None
    for name, arr in (("mean", norm.mean), ("var", norm.var)):
        if arr.shape != (size,):
            raise PolicyError(f"{where}: {name} has shape {arr.shape}, expected ({size},)")
    values = np.concatenate([norm.mean, norm.var, [norm.epsilon, norm.clip]])
    if not np.all(np.isfinite(values)) or np.any(norm.var < 0) or norm.epsilon < 0 or norm.clip <= 0:
        raise PolicyError(f"{where}: NaN, inf or negative statistics, expected finite means and variances >= 0")
    return norm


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


def write_curve(path: Path, curve: list[CurvePoint]) -> None:
    import pyarrow.parquet as pq

    table = curve_table(curve)
    atomic_write(path, lambda tmp: pq.write_table(table, tmp))


def save_policy(model: Any, path: Path, config: TrainConfig, normalizer: ObsNormalizer | None, extra: Mapping[str, Any] | None = None) -> Path:
    """SB3 zip plus SiLa's metadata entry, written atomically."""
    meta = {
        "format": "sila-policy-1",
        "algo": config.algo,
        "obs_layout": observation_layout(config.policy_features, config.env.sim.hand_model),
        "policy_features": config.policy_features,
        "env": config.env.to_dict(),
        "normalizer": normalizer.to_dict() if normalizer is not None else None,
        "train_config": config.to_dict(),
        **(dict(extra) if extra else {}),
    }

    def write(tmp: str) -> None:
        model.save(tmp)
        with zipfile.ZipFile(tmp, "a") as zf:
            zf.writestr(POLICY_META, json.dumps(meta))

    return atomic_write(path, write)
