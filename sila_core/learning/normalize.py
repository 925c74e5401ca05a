"""Observation normalisation: SB3's VecNormalize, optionally with pooled per-joint scales, and
the frozen transform a saved policy applies."""

from __future__ import annotations

import functools
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from sila_core.learning.features import TRACKING_JOINT_CHANNELS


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


def batch_moments(arr: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """np.mean(arr, axis=0) and np.var(arr, axis=0) to the last bit (the same reductions in the same
    order as numpy's own), for a floating array of two or more dimensions, without the dozen
    Python-level steps of np.var (~25 us of a training vec step)."""
    count = np.intp(arr.shape[0])
    mean = np.add.reduce(arr, axis=0)
    np.true_divide(mean, count, out=mean, casting="unsafe")
    dev = np.subtract(arr, mean)
    np.square(dev, out=dev)
    var = np.add.reduce(dev, axis=0)
    np.true_divide(var, count, out=var, casting="unsafe")
    return mean, var


@functools.cache
def vec_normalize_class(pool_joint_scales: bool) -> Any:
    """SB3's VecNormalize with the same numbers at less cost per step, for the training envs; with
    pool_joint_scales, each tracking channel is divided by one pooled scale
    (TrainConfig.pool_joint_scales)."""
    from stable_baselines3.common.running_mean_std import RunningMeanStd
    from stable_baselines3.common.vec_env import VecNormalize

    class BatchRunningMeanStd(RunningMeanStd):
        def update(self, arr: np.ndarray) -> None:
            if arr.ndim < 2 or arr.dtype.kind != "f":
                super().update(arr)
            else:
                self.update_from_moments(*batch_moments(arr), arr.shape[0])

    class TrainingVecNormalize(VecNormalize):
        def __init__(self, *args: Any, **kwargs: Any) -> None:
            super().__init__(*args, **kwargs)
            if self.norm_obs and not isinstance(self.obs_rms, dict):
                self.obs_rms = BatchRunningMeanStd(shape=self.obs_rms.mean.shape)

        def _update_reward(self, reward: np.ndarray) -> None:
            # SB3 keeps the return statistics up to date even when nothing reads them.
            if self.norm_reward:
                super()._update_reward(reward)

    if not pool_joint_scales:
        return TrainingVecNormalize

    class PooledVecNormalize(TrainingVecNormalize):
        """Running statistics per input, as SB3's, but each tracking channel divided by one scale."""

        pool_joint_scales = True

        def _normalize_obs(self, obs: np.ndarray, obs_rms: Any) -> np.ndarray:
            scale = np.sqrt(pooled_joint_variance(obs_rms.var) + self.epsilon)
            return np.clip((obs - obs_rms.mean) / scale, -self.clip_obs, self.clip_obs)

        def _unnormalize_obs(self, obs: np.ndarray, obs_rms: Any) -> np.ndarray:
            return obs * np.sqrt(pooled_joint_variance(obs_rms.var) + self.epsilon) + obs_rms.mean

    return PooledVecNormalize
