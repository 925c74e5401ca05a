"""Policy inputs: the env's observation as is, or the "tracking" inputs computed from it.

DeepMimic gives the policy only the phase, so the network must learn the reference motion
itself as a function of phase before it can improve on following it. Retargeting's loss is
mostly PD lag, and the residual that removes lag is close to linear in the reference's next
pose error and velocity. Handing the policy those two vectors (what the retargeting
controller already uses) turns that into an almost linear problem.

Feature sets:
    none       the env's observation as is (OBS_SIZE values): the paper's policy input
    tracking   only what a tracking controller needs (46 values): the phase, the joint
               velocities, the reference pose at the next control time minus the current
               angles (15) and the reference velocity at the next control time (15). The link
               positions and orientations (120 of the 151 values) are functions of the angles,
               which the pose error already carries relative to the reference.
    tracking_no_phase
               the same with the phase held at 0: nothing in it identifies a particular motion,
               so one policy can follow motions it has never seen (words, for example)
    phase_fourier
               the env's observation, then sin and cos of 2 pi k phase for k = 1..PHASE_FREQUENCIES:
               the paper's input with its phase spread over a Fourier basis, so that targets that
               change sharply with phase are within an MLP's easy reach
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np

from sila_core.env import ImitationEnv
from sila_core.env.step_kernel import obs_size, tracking_features
from sila_core.model.hand import NUM_JOINTS
from sila_core.model.hands import DEFAULT_HAND_MODEL, hand_model

FEATURE_SETS: tuple[str, ...] = ("none", "tracking", "tracking_no_phase", "phase_fourier")
PHASE_FREQUENCIES = 8
_FREQS = 2.0 * np.pi * np.arange(1, PHASE_FREQUENCIES + 1)
# The sets with per-joint channels (the per-joint actor and pooled scales read them).
TRACKING_SETS: tuple[str, ...] = ("tracking", "tracking_no_phase")

def _kept(features: str, n: int) -> Any:
    """Which env observation values the policy keeps for a hand of n joints ("tracking": the
    phase and the velocities); the two reference vectors (2n values) follow them."""
    return np.r_[0, 1 + n : 1 + 2 * n] if features in TRACKING_SETS else slice(None)


def _extra(features: str, n: int) -> int:
    return 2 * n if features in TRACKING_SETS else (2 * PHASE_FREQUENCIES if features == "phase_fourier" else 0)


# Where each joint's values sit in the "tracking" inputs (sila_core.learning.policies reads them):
# the phase, then per joint its velocity, reference pose - angle, and reference velocity.
TRACKING_PHASE_INDEX = 0


def joint_channels(n: int) -> tuple[slice, slice, slice]:
    """The three per-joint channels of the "tracking" inputs of a hand of n joints."""
    return tuple(slice(1 + k * n, 1 + (k + 1) * n) for k in range(3))  # type: ignore[return-value]


TRACKING_JOINT_CHANNELS: tuple[slice, ...] = joint_channels(NUM_JOINTS)  # paper15's


def _env_obs_size(hand: str) -> int:
    spec = hand_model(hand)
    return obs_size(spec.num_joints, len(spec.segment_links) + 5)


def observation_size(features: str, hand: str = DEFAULT_HAND_MODEL) -> int:
    n = hand_model(hand).num_joints
    return np.arange(_env_obs_size(hand))[_kept(features, n)].size + _extra(features, n)


def observation_layout(features: str, hand: str = DEFAULT_HAND_MODEL) -> str:
    """A name for the policy's input layout; saved policies are refused for another one. Another
    hand than `paper15` is named in it."""
    size = observation_size(features, hand)
    where = "" if hand == DEFAULT_HAND_MODEL else f"{hand}/"
    if features == "tracking":
        return f"sila-tracking-v1/{where}{size}"
    if features == "tracking_no_phase":
        return f"sila-tracking-no-phase-v1/{where}{size}"
    if features == "phase_fourier":
        return f"sila-obs-phase-fourier-v1/{where}{size}"
    return f"sila-obs-v1/{where}{size}"


def policy_observation(env: ImitationEnv, observation: np.ndarray, features: str) -> np.ndarray:
    obs = np.asarray(observation, dtype=np.float32)
    if features == "none":
        return obs
    if features == "phase_fourier":
        angles = _FREQS * float(obs[0])
        return np.concatenate([obs, np.sin(angles), np.cos(angles)]).astype(np.float32)
    # The reference at the next control time: the env computed it with its last measurement.
    ref_pose, ref_vel = env.next_reference(copy=False)
    out = np.empty(1 + 3 * env.num_joints, dtype=np.float32)
    tracking_features(obs, ref_pose, ref_vel, out)  # obs[_KEPT], then ref_pose - angles, ref_vel
    if features == "tracking_no_phase":
        out[TRACKING_PHASE_INDEX] = 0.0
    return out


class FeatureWrapper(gym.ObservationWrapper):
    """ImitationEnv with the chosen feature set appended to its observations."""

    def __init__(self, env: gym.Env, features: str) -> None:
        super().__init__(env)
        self.features = features
        base = env.observation_space
        assert isinstance(base, gym.spaces.Box)
        num_joints = env.unwrapped.num_joints  # type: ignore[attr-defined]
        kept, n = _kept(features, num_joints), _extra(features, num_joints)
        low = np.concatenate([base.low[kept], np.full(n, -np.inf, dtype=np.float32)])
        high = np.concatenate([base.high[kept], np.full(n, np.inf, dtype=np.float32)])
        self.observation_space = gym.spaces.Box(low, high, dtype=np.float32)

    def observation(self, observation: Any) -> np.ndarray:
        return policy_observation(self.env.unwrapped, observation, self.features)  # type: ignore[arg-type]
