"""Per-joint actors: one small MLP, shared by all 15 joints, maps each joint's own tracking
inputs to that joint's residual action.

The residual that removes retargeting's PD lag is close to the same function of (pose error,
joint velocity, reference velocity) for every joint. A shared actor learns that one function
from 15 samples per env step instead of learning 15 entangled copies of it inside one MLP. A
one-hot joint index among the inputs lets it still differ per joint. The critic stays a full
MLP over all inputs: the reward couples the joints (one pose term, fingertip positions).

Needs the `tracking` policy inputs (sila_core.learning.features), whose per-joint channels it
reads. Classes are module-level so that SB3's `PPO.load` / `SAC.load` can unpickle them.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import torch as th
from stable_baselines3.common.policies import ActorCriticPolicy
from stable_baselines3.common.torch_layers import create_mlp
from stable_baselines3.sac.policies import Actor, SACPolicy
from torch import nn

from sila_core.learning.features import TRACKING_PHASE_INDEX, joint_channels
from sila_core.model.hand import NUM_JOINTS


def joint_input_size(num_joints: int) -> int:
    return 1 + 3 + num_joints  # the phase, the three channels, the joint's one-hot


JOINT_INPUT_SIZE = joint_input_size(NUM_JOINTS)  # paper15's


def _mlp(in_size: int, hidden_sizes: Sequence[int], activation_fn: type[nn.Module]) -> tuple[nn.Sequential, int]:
    """SB3's hidden layers (Linear + activation each) and the size of the last one."""
    layers = create_mlp(in_size, -1, list(hidden_sizes), activation_fn)
    return nn.Sequential(*layers), (hidden_sizes[-1] if hidden_sizes else in_size)


def joint_inputs(obs: th.Tensor, joint_one_hot: th.Tensor) -> th.Tensor:
    """(batch, tracking inputs) -> (batch, n, joint_input_size(n)): each joint's own inputs."""
    batch, n = obs.shape[0], joint_one_hot.shape[0]
    phase = obs[:, TRACKING_PHASE_INDEX, None, None].expand(batch, n, 1)
    channels = th.stack([obs[:, c] for c in joint_channels(n)], dim=-1)
    return th.cat([phase, channels, joint_one_hot.expand(batch, n, n)], dim=-1)


class JointSharedTrunk(nn.Module):
    """(batch, tracking inputs) -> (batch, n * hidden_sizes[-1]): the shared MLP per joint."""

    def __init__(self, hidden_sizes: Sequence[int], activation_fn: type[nn.Module], num_joints: int = NUM_JOINTS) -> None:
        super().__init__()
        self.net, self.latent_size = _mlp(joint_input_size(num_joints), hidden_sizes, activation_fn)
        self.register_buffer("joint_one_hot", th.eye(num_joints), persistent=False)

    def forward(self, obs: th.Tensor) -> th.Tensor:
        return self.net(joint_inputs(obs, self.joint_one_hot)).reshape(obs.shape[0], -1)


class JointSharedHead(nn.Linear):
    """(batch, n * latent) -> (batch, n): one output per joint, shared weights.

    A Linear(latent, 1), so code that initialises `.weight` / `.bias` works unchanged."""

    def __init__(self, latent_size: int, num_joints: int = NUM_JOINTS) -> None:
        super().__init__(latent_size, 1)
        self.num_joints = num_joints

    def forward(self, latent: th.Tensor) -> th.Tensor:
        per_joint = latent.reshape(latent.shape[0], self.num_joints, self.in_features)
        return super().forward(per_joint).squeeze(-1)


class _PerJointExtractor(nn.Module):
    """SB3's MlpExtractor contract: a per-joint policy latent and a full-MLP value latent."""

    def __init__(self, features_dim: int, joint_net_arch: Sequence[int], vf_arch: Sequence[int],
                 activation_fn: type[nn.Module], num_joints: int) -> None:
        super().__init__()
        self.policy_net = JointSharedTrunk(joint_net_arch, activation_fn, num_joints)
        self.value_net, self.latent_dim_vf = _mlp(features_dim, vf_arch, activation_fn)
        self.latent_dim_pi = num_joints * self.policy_net.latent_size

    def forward(self, features: th.Tensor) -> tuple[th.Tensor, th.Tensor]:
        return self.forward_actor(features), self.forward_critic(features)

    def forward_actor(self, features: th.Tensor) -> th.Tensor:
        return self.policy_net(features)

    def forward_critic(self, features: th.Tensor) -> th.Tensor:
        return self.value_net(features)


class PerJointActorCriticPolicy(ActorCriticPolicy):
    """PPO policy: shared per-joint actor (`joint_net_arch`), MLP critic (`net_arch["vf"]`)."""

    def __init__(self, *args: Any, joint_net_arch: Sequence[int] = (64, 64), **kwargs: Any) -> None:
        self.joint_net_arch = tuple(int(h) for h in joint_net_arch)
        super().__init__(*args, **kwargs)

    def _build_mlp_extractor(self) -> None:
        vf_arch = self.net_arch["vf"] if isinstance(self.net_arch, dict) else self.net_arch
        self.mlp_extractor = _PerJointExtractor(self.features_dim, self.joint_net_arch, vf_arch, self.activation_fn,
                                                int(self.action_space.shape[0]))

    def _build(self, lr_schedule: Any) -> None:
        super()._build(lr_schedule)
        # SB3 built action_net as one Linear over all joints' latents; share it per joint, with
        # SB3's gain-0.01 init (residual action ~0 at the start: retargeting).
        self.action_net = JointSharedHead(self.joint_net_arch[-1], int(self.action_space.shape[0]))
        nn.init.orthogonal_(self.action_net.weight, gain=0.01)
        nn.init.zeros_(self.action_net.bias)
        self.optimizer = self.optimizer_class(self.parameters(), lr=lr_schedule(1), **self.optimizer_kwargs)

    def _get_constructor_parameters(self) -> dict[str, Any]:
        return {**super()._get_constructor_parameters(), "joint_net_arch": self.joint_net_arch}


class PerJointActor(Actor):
    """SAC actor whose mean and log-std come from a shared per-joint MLP."""

    def __init__(self, *args: Any, joint_net_arch: Sequence[int] = (64, 64), **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        self.joint_net_arch = tuple(int(h) for h in joint_net_arch)
        n = int(self.action_space.shape[0])
        self.latent_pi = JointSharedTrunk(self.joint_net_arch, self.activation_fn, n)
        self.mu = JointSharedHead(self.joint_net_arch[-1], n)
        self.log_std = JointSharedHead(self.joint_net_arch[-1], n)

    def _get_constructor_parameters(self) -> dict[str, Any]:
        return {**super()._get_constructor_parameters(), "joint_net_arch": self.joint_net_arch}


class PerJointSACPolicy(SACPolicy):
    """SAC policy: shared per-joint actor (`joint_net_arch`), MLP critics (`net_arch["qf"]`)."""

    def __init__(self, *args: Any, joint_net_arch: Sequence[int] = (64, 64), **kwargs: Any) -> None:
        self.joint_net_arch = tuple(int(h) for h in joint_net_arch)
        super().__init__(*args, **kwargs)

    def make_actor(self, features_extractor: Any = None) -> PerJointActor:
        actor_kwargs = self._update_features_extractor(self.actor_kwargs, features_extractor)
        return PerJointActor(**actor_kwargs, joint_net_arch=self.joint_net_arch).to(self.device)

    def _get_constructor_parameters(self) -> dict[str, Any]:
        return {**super()._get_constructor_parameters(), "joint_net_arch": self.joint_net_arch}
