"""Extra policy inputs computed from the reference, appended to ImitationEnv's observation.

DeepMimic gives the policy only the phase, so the network must learn the reference motion
itself as a function of phase before it can improve on following it. Retargeting's loss is
mostly PD lag, and the residual that removes lag is close to linear in the reference's next
pose error and velocity. Handing the policy those two vectors (what the retargeting
controller already uses) turns that into an almost linear problem.

Feature sets:
    none       the env's observation as is (OBS_SIZE values): the paper's policy input
    reference  + (reference pose at the next control time - current angles) (15)
               + reference velocity at the next control time (15)
    tracking   only what a tracking controller needs, instead of the env's observation (46):
               phase, joint velocities, and the two reference vectors above. The link
               positions and orientations (120 of the 151 values) are functions of the angles,
               which the pose error already carries relative to the reference.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np

from sila_core.env import OBS_SIZE, ImitationEnv
from sila_core.hand_model import NUM_JOINTS

FEATURE_SETS: tuple[str, ...] = ("none", "reference", "tracking")
# Per feature set: which env observation values the policy keeps, and whether the two reference
# vectors (2 x NUM_JOINTS values) follow them. "tracking" keeps the phase and the velocities.
_KEPT: dict[str, Any] = {"none": slice(None), "reference": slice(None),
                         "tracking": np.r_[0, 1 + NUM_JOINTS : 1 + 2 * NUM_JOINTS]}
_EXTRA = {"none": 0, "reference": 2 * NUM_JOINTS, "tracking": 2 * NUM_JOINTS}
# Where each joint's values sit in the "tracking" inputs (sila_core.joint_policy reads them):
# the phase, then per joint its velocity, reference pose - angle, and reference velocity.
TRACKING_PHASE_INDEX = 0
TRACKING_JOINT_CHANNELS: tuple[slice, ...] = tuple(
    slice(1 + k * NUM_JOINTS, 1 + (k + 1) * NUM_JOINTS) for k in range(3)
)


def observation_size(features: str) -> int:
    return np.arange(OBS_SIZE)[_KEPT[features]].size + _EXTRA[features]


def observation_layout(features: str) -> str:
    """A name for the policy's input layout; saved policies are refused for another one."""
    if features == "tracking":
        return f"sila-tracking-v1/{observation_size(features)}"
    base = f"sila-obs-v1/{OBS_SIZE}"
    return base if features == "none" else f"{base}+{features}{_EXTRA[features]}"


def reference_features(env: ImitationEnv, observation: np.ndarray) -> np.ndarray:
    t_next = env.time + env.dt
    ref_pose, ref_vel = env.motion.sample(t_next)
    angles = np.asarray(observation[1 : 1 + NUM_JOINTS], dtype=np.float64)
    return np.concatenate([ref_pose - angles, ref_vel]).astype(np.float32)


def policy_observation(env: ImitationEnv, observation: np.ndarray, features: str) -> np.ndarray:
    obs = np.asarray(observation, dtype=np.float32)
    if features == "none":
        return obs
    return np.concatenate([obs[_KEPT[features]], reference_features(env, observation)])


class ActionRepeat(gym.Wrapper):
    """Hold each policy action for `repeat` control steps (a lower policy rate).

    In residual mode only the residual is held: the PD target still follows the reference at
    the control rate, since ImitationEnv adds the reference at every step. The reward is the
    mean over the held steps, so it stays in [0, 1] per decision.
    """

    def __init__(self, env: gym.Env, repeat: int) -> None:
        super().__init__(env)
        self.repeat = repeat

    def step(self, action: Any) -> tuple[Any, float, bool, bool, dict]:
        total, n = 0.0, 0
        for _ in range(self.repeat):
            obs, reward, terminated, truncated, info = self.env.step(action)
            total += float(reward)
            n += 1
            if terminated or truncated:
                break
        return obs, total / n, terminated, truncated, info


class FeatureWrapper(gym.ObservationWrapper):
    """ImitationEnv with the chosen feature set appended to its observations."""

    def __init__(self, env: gym.Env, features: str) -> None:
        super().__init__(env)
        self.features = features
        base = env.observation_space
        assert isinstance(base, gym.spaces.Box)
        kept, n = _KEPT[features], _EXTRA[features]
        low = np.concatenate([base.low[kept], np.full(n, -np.inf, dtype=np.float32)])
        high = np.concatenate([base.high[kept], np.full(n, np.inf, dtype=np.float32)])
        self.observation_space = gym.spaces.Box(low, high, dtype=np.float32)

    def observation(self, observation: Any) -> np.ndarray:
        return policy_observation(self.env.unwrapped, observation, self.features)  # type: ignore[arg-type]
