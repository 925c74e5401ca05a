"""A PPO policy's actor in numpy, for the rollout worker (sila_core.learning.async_ppo).

At the rollout's batch (8 envs) torch spends ~300 us a step on dispatch and on building the
Gaussian, against ~40 us for the same arithmetic in numpy: most of the step's non-physics time.
This samples the same Gaussian (SB3's DiagGaussianDistribution: a mean from the actor, a
state-independent log-std) with its own seeded generator and gives each sample's log-probability,
which the learner uses as the behaviour policy's.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from sila_core.learning.features import TRACKING_PHASE_INDEX, joint_channels

_LOG_SQRT_2PI = 0.5 * math.log(2 * math.pi)


def _layers(seq: Any) -> list[tuple[np.ndarray, np.ndarray, str | None]]:
    """(weight transposed, bias, activation after it) for each Linear of an SB3 hidden-layer Sequential."""
    import torch.nn as nn

    out: list[tuple[np.ndarray, np.ndarray, str | None]] = []
    for module in seq:
        if isinstance(module, nn.Linear):
            out.append((module.weight.detach().numpy().T.copy(), module.bias.detach().numpy().copy(), None))
        elif isinstance(module, (nn.ReLU, nn.Tanh)) and out:
            w, b, _ = out[-1]
            out[-1] = (w, b, "relu" if isinstance(module, nn.ReLU) else "tanh")
        else:
            raise TypeError(f"rollout policy: layer {type(module).__name__}, expected Linear, ReLU or Tanh")
    return out


def _forward(x: np.ndarray, layers: list[tuple[np.ndarray, np.ndarray, str | None]]) -> np.ndarray:
    for w, b, act in layers:
        x = x @ w + b
        if act == "relu":
            np.maximum(x, 0.0, out=x)
        elif act == "tanh":
            np.tanh(x, out=x)
    return x


class NumpyActor:
    """The Gaussian of an SB3 PPO policy (MLP or sila_core.learning.policies' per-joint actor).

    `load(policy)` copies the current weights; `sample(obs)` -> (actions, their log-probabilities)."""

    def __init__(self, policy: Any, seed: int) -> None:
        from stable_baselines3.common.torch_layers import FlattenExtractor

        from sila_core.learning.policies import PerJointActorCriticPolicy

        if getattr(policy, "use_sde", False) or getattr(policy, "squash_output", False):
            raise TypeError("rollout policy: gSDE or squashed actions, expected SB3's diagonal Gaussian")
        if not isinstance(policy.pi_features_extractor, FlattenExtractor):
            raise TypeError(f"rollout policy: features extractor {type(policy.pi_features_extractor).__name__}, "
                            "expected SB3's FlattenExtractor")
        self.per_joint = isinstance(policy, PerJointActorCriticPolicy)
        # A stream of its own: default_rng(seed) would repeat env 0's (gymnasium seeds it seed + 0).
        self.rng = np.random.default_rng([seed, 0xAC7])
        self.num_joints = n = int(policy.action_space.shape[0])
        self._channels = joint_channels(n)
        self._one_hot = np.eye(n, dtype=np.float32)
        self.load(policy)

    def load(self, policy: Any) -> None:
        extractor = policy.mlp_extractor
        if self.per_joint:
            self.trunk = _layers(extractor.policy_net.net)
        else:
            self.trunk = _layers(extractor.policy_net)
        head = policy.action_net
        self.head_w, self.head_b = head.weight.detach().numpy().T.copy(), head.bias.detach().numpy().copy()
        self.log_std = policy.log_std.detach().numpy().astype(np.float32).copy()
        self.std = np.exp(self.log_std)

    def mean(self, obs: np.ndarray) -> np.ndarray:
        obs = np.asarray(obs, dtype=np.float32)
        if not self.per_joint:
            return _forward(obs, self.trunk) @ self.head_w + self.head_b
        n, joints = obs.shape[0], self.num_joints
        x = np.empty((n, joints, 1 + len(self._channels) + joints), dtype=np.float32)
        x[:, :, 0] = obs[:, TRACKING_PHASE_INDEX, None]
        for k, channel in enumerate(self._channels):
            x[:, :, 1 + k] = obs[:, channel]
        x[:, :, 1 + len(self._channels):] = self._one_hot
        latent = _forward(x.reshape(n * joints, -1), self.trunk)
        return (latent @ self.head_w + self.head_b).reshape(n, joints)

    def sample(self, obs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        mu = self.mean(obs)
        noise = self.rng.standard_normal(mu.shape, dtype=np.float32)
        actions = mu + self.std * noise
        return actions, (-0.5 * noise * noise - self.log_std - _LOG_SQRT_2PI).sum(axis=1)
