"""Observation normalisation: SB3's VecNormalize, optionally with pooled per-joint scales, and
the frozen transform a saved policy applies."""

from __future__ import annotations

import functools
import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
from numba import njit

from sila_core.learning.features import joint_channels
from sila_core.model.hand import NUM_JOINTS
from sila_core.util.exact_sum import pairwise_sum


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
            var = pooled_joint_variance(var, int(np.prod(venv.action_space.shape)))  # one action per joint
        return cls(np.array(rms.mean, dtype=np.float64), var, float(venv.epsilon), float(venv.clip_obs))


def pooled_joint_variance(var: np.ndarray, num_joints: int = NUM_JOINTS) -> np.ndarray:
    """Each tracking channel's variances replaced by their mean over the hand's joints."""
    pooled = np.array(var, dtype=np.float64)
    for channel in joint_channels(num_joints):
        pooled[channel] = pooled[channel].mean()
    return pooled


@njit(cache=True, fastmath=False, inline="always")
def _normalized(x, mean, scale, clip):  # noqa: ANN001, ANN201
    """VecNormalize's np.clip((x - mean) / scale, -clip, clip) for one float32 value, as float32."""
    z = (np.float64(x) - mean) / scale
    if z < -clip:
        z = -clip
    elif z > clip:
        z = clip
    return np.float32(z)


# The training normaliser's per-step work, SB3's RunningMeanStd.update then VecNormalize's
# normalisation, fused into one numba call: as a dozen numpy calls right after the physics steps
# (cold caches) it took over 100 us of each 8-env step here. Every operation is numpy's, in numpy's
# order and dtypes (float32 batch moments, as np.mean/np.var of float32 observations give), so the
# numbers are SB3's to the last bit (tests/test_vec_env.py).
@njit(cache=True, fastmath=False)
def _update_and_normalize(obs, mean, var, count, pooled_starts, pooled_size, epsilon, clip, out):  # noqa: ANN001, ANN201, PLR0913
    """Updates mean and var in place from the batch obs (n, d) float32; writes the normalised
    observations into out (float32) and returns the new count."""
    n, d = obs.shape
    bc = float(n)
    tot = count + bc
    for j in range(d):
        s = obs[0, j]
        for i in range(1, n):
            s += obs[i, j]
        bm = np.float32(np.float64(s) / bc)
        s2 = np.float32(0.0)
        for i in range(n):
            dev = obs[i, j] - bm
            s2 += dev * dev
        bv = np.float32(np.float64(s2) / bc)
        delta = np.float64(bm) - mean[j]
        m_b = bv * np.float32(n)
        m_2 = var[j] * count + np.float64(m_b) + delta * delta * count * bc / tot
        mean[j] = mean[j] + delta * bc / tot
        var[j] = m_2 / tot
    scale = np.empty(d)
    for j in range(d):
        scale[j] = var[j]
    for c in range(pooled_starts.shape[0]):
        start = pooled_starts[c]
        pooled = pairwise_sum(var, start, pooled_size) / pooled_size
        for j in range(start, start + pooled_size):
            scale[j] = pooled
    for j in range(d):
        scale[j] = math.sqrt(scale[j] + epsilon)
    for i in range(n):
        for j in range(d):
            out[i, j] = _normalized(obs[i, j], mean[j], scale[j], clip)
    return bc + count


# A replay batch's observations gathered and normalised in one pass: numpy's fancy indexing,
# then VecNormalize.normalize_obs (a deepcopy and three float64 temporaries), took 0.4 ms per
# 2048 rows here. The arithmetic is normalize_obs's, so the numbers are the same to the bit.
@njit(cache=True, fastmath=False)
def gather_normalized(src, rows, mean, scale, clip, out):  # noqa: ANN001, ANN201
    """out[i] = clip((src[rows[i]] - mean) / scale, -clip, clip) as float32, for src (m, d) float32."""
    d = src.shape[1]
    for i in range(rows.shape[0]):
        r = rows[i]
        for j in range(d):
            out[i, j] = _normalized(src[r, j], mean[j], scale[j], clip)


@functools.cache
def vec_normalize_class(pool_joint_scales: bool, num_joints: int = NUM_JOINTS) -> Any:
    """SB3's VecNormalize with the same numbers at less cost per step, for the training envs; with
    pool_joint_scales, each tracking channel is divided by one pooled scale
    (TrainConfig.pool_joint_scales)."""
    from stable_baselines3.common.vec_env import VecNormalize

    channels = joint_channels(num_joints) if pool_joint_scales else ()
    pooled_starts = np.array([c.start for c in channels], dtype=np.int64)
    pooled_size = channels[0].stop - channels[0].start if channels else 0

    class TrainingVecNormalize(VecNormalize):
        def step_wait(self) -> Any:
            # SB3's VecNormalize.step_wait, the observation update and normalisation fused.
            obs, rewards, dones, infos = self.venv.step_wait()
            self.old_obs, self.old_reward = obs, rewards
            rms = self.obs_rms
            if self.training and self.norm_obs and isinstance(obs, np.ndarray) and obs.ndim == 2 \
                    and obs.dtype == np.float32 and not isinstance(rms, dict):
                out = np.empty_like(obs)
                mean, var = np.array(rms.mean, dtype=np.float64), np.array(rms.var, dtype=np.float64)
                count = _update_and_normalize(obs, mean, var, float(rms.count), pooled_starts, pooled_size,
                                              float(self.epsilon), float(self.clip_obs), out)
                rms.mean, rms.var, rms.count = mean, var, count
                obs = out
            else:
                if self.training and self.norm_obs:
                    rms.update(obs)
                obs = self.normalize_obs(obs)
            # SB3 keeps the return statistics up to date even when nothing reads them.
            if self.training and self.norm_reward:
                self._update_reward(rewards)
            rewards = self.normalize_reward(rewards)
            for idx in np.flatnonzero(dones):
                if "terminal_observation" in infos[idx]:
                    infos[idx]["terminal_observation"] = self.normalize_obs(infos[idx]["terminal_observation"])
            self.returns[dones] = 0
            return obs, rewards, dones, infos

        def _normalize_obs(self, obs: np.ndarray, obs_rms: Any) -> np.ndarray:
            return np.clip((obs - obs_rms.mean) / self._scale(obs_rms), -self.clip_obs, self.clip_obs)

        def _scale(self, obs_rms: Any) -> np.ndarray:
            var = pooled_joint_variance(obs_rms.var, num_joints) if pool_joint_scales else obs_rms.var
            return np.sqrt(var + self.epsilon)

        def normalize_rows(self, src: np.ndarray, rows: np.ndarray) -> np.ndarray | None:
            """normalize_obs(src[rows]) for a 2-D float32 array, in one pass; None where
            normalize_obs does more than that (dict observations, other dtypes)."""
            rms = self.obs_rms
            if not self.norm_obs:
                return src[rows]
            if isinstance(rms, dict) or src.ndim != 2 or src.dtype != np.float32:
                return None
            out = np.empty((rows.shape[0], src.shape[1]), dtype=np.float32)
            gather_normalized(src, rows, np.asarray(rms.mean, dtype=np.float64),
                              np.asarray(self._scale(rms), dtype=np.float64), float(self.clip_obs), out)
            return out

        def _unnormalize_obs(self, obs: np.ndarray, obs_rms: Any) -> np.ndarray:
            return obs * self._scale(obs_rms) + obs_rms.mean

    TrainingVecNormalize.pool_joint_scales = pool_joint_scales
    return TrainingVecNormalize
