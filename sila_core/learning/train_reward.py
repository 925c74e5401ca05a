"""Training-only reward shaping that the evaluation protocol never sees.

WindowedVelocityReward swaps the reward's velocity term for one computed from the mean
velocities over the last `window` control steps, (q_t - q_(t-N)) / (N dt) for the simulated
joints and the same difference of reference poses. Why: exploration noise on 240 Hz PD targets
makes the instantaneous joint velocities jitter, and feedback on the pose error turns that
jitter into velocity error. So under white noise the policy scoring best on the instantaneous
velocity term is one with little feedback, which is not the best policy without noise. Letter B,
linear controller ref + k (ref - q), target noise std 0.03 rad, 1000 steps (mean of 2 noise
seeds), paper's weights: with the instantaneous term k = 0, 1, 2, 4 score 942.6, 944.2, 944.3,
943.7; with an 8-step window 978.2, 986.7, 989.8, 991.5, the order the noiseless scores have
(1974.7 at k = 0 and 1991.0 at k = 4 over 2000 steps). A smooth noiseless trajectory has
nearly the same velocities either way, so the target is unchanged where it matters.
"""

from __future__ import annotations

import math
from typing import Any

import gymnasium as gym
import numpy as np
from numba import njit

from sila_core.env import ImitationEnv
from sila_core.env.reward import TERMS
from sila_core.errors import ConfigError
from sila_core.util.exact_sum import pairwise_sum


@njit(cache=True, fastmath=False)
def _windowed_velocity_value(ring, angles, ref, newest, oldest, span, k_velocity, d2):  # noqa: ANN001, ANN202, PLR0913
    """Records the newest angles and reference in the ring, then returns exp(-k * sum(d2)) with
    d2 = ((ref_new - ref_old) / span - (q_new - q_old) / span) ** 2, as numpy computes it
    elementwise and np.sum adds it; in one call, because separate numpy calls right after a physics
    step cost ~15 us a step here (cold caches)."""
    for j in range(d2.shape[0]):
        ring[0, newest, j] = angles[j]
        ring[1, newest, j] = ref[j]
    for j in range(d2.shape[0]):
        sim_v = (ring[0, newest, j] - ring[0, oldest, j]) / span
        ref_v = (ring[1, newest, j] - ring[1, oldest, j]) / span
        d = ref_v - sim_v
        d2[j] = d * d
    return math.exp(-k_velocity * pairwise_sum(d2, 0, d2.shape[0]))


class WindowedVelocityReward(gym.Wrapper):
    """Wraps an ImitationEnv, or a wrapper of one that leaves its steps alone (it reads the angles
    and reference of every control step)."""

    def __init__(self, env: ImitationEnv, window: int) -> None:
        if isinstance(window, bool) or not isinstance(window, int) or window < 1:
            raise ConfigError(f"velocity window: {window!r}, expected an integer >= 1")
        if not isinstance(env.unwrapped, ImitationEnv):
            raise ConfigError(f"WindowedVelocityReward: wraps an ImitationEnv, got {type(env).__name__}")
        super().__init__(env)
        self.window = window
        base: ImitationEnv = env.unwrapped  # type: ignore[assignment]
        self._base = base
        reward = base.config.reward
        self._w_velocity = float(reward.weights[TERMS.index("velocity")])
        self._k_velocity = float(reward.k_velocity)
        self._dt = base.dt
        # The last window + 1 angles (ring[0]) and reference poses (ring[1]), a ring buffer.
        self._ring = np.zeros((2, window + 1, base.num_joints))
        self._newest, self._count = -1, 0
        self._angles, self._ref = base.work_view("q"), base.work_view("ref_pose")
        self._d2 = np.empty(base.num_joints)

    def _advance(self) -> None:
        self._newest = (self._newest + 1) % (self.window + 1)
        self._count = min(self._count + 1, self.window + 1)

    def reset(self, **kwargs: Any) -> tuple[Any, dict]:
        obs, info = self.env.reset(**kwargs)
        self._newest, self._count = 0, 1
        self._ring[0, 0], self._ring[1, 0] = self._angles, self._ref
        return obs, info

    def step(self, action: Any) -> tuple[Any, float, bool, bool, dict]:
        obs, reward, terminated, truncated, info = self.env.step(action)
        self._advance()
        # Until `window` steps have passed since the reset, the window is what there is.
        span = (self._count - 1) * self._dt
        oldest = (self._newest - self._count + 1) % (self.window + 1)
        value = _windowed_velocity_value(self._ring, self._angles, self._ref, self._newest, oldest, span, self._k_velocity,
                                         self._d2)
        if info:  # the env's per-step info, when it gives one
            info["reward_velocity_window"] = value
        reward = float(reward) + self._w_velocity * (value - self._base.term_value("velocity"))
        return obs, reward, terminated, truncated, info
