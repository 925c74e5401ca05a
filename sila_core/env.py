"""`ImitationEnv`: a gymnasium env in which the hand imitates a reference motion (DeepMimic style).

Observation (float32, 151 values, all in the palm frame; bounds in OBS_LOW/OBS_HIGH):
    [0]        phase of the reference, in [0, 1)
    [1:16]     joint angles (rad), joint order
    [16:31]    joint velocities (rad/s)
    [31:91]    positions (m) of the 15 segment links then the 5 fingertips, xyz each
    [91:151]   orientations of the 15 segment links, quaternion xyzw each
Action in [-1, 1]^15:
    absolute  PD target = action + 1, i.e. [0, 2] rad (the paper's formulation)
    residual  PD target = reference pose at the next control time + residual_scale * action,
              kept in [0, 2] by clipping or by symmetric bounds (EnvConfig.residual_bounds);
              action 0 is exactly the retargeting baseline. With EnvConfig.feedback_gain g > 0
              the residual is around clip(reference + g * (reference - joint angle)) instead.
Reward: `sila_core.reward`; every term's value and error is in `info` at every step.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field, replace
from typing import Any, Protocol

import gymnasium as gym
import numpy as np

from sila_core._step_kernel import StepKernel
from sila_core.errors import ConfigError, reject_unknown_keys
from sila_core.hand_model import JOINT_LOWER, JOINT_UPPER, NUM_JOINTS, SEGMENT_LINKS, TIP_LINKS
from sila_core.kinematics import FingerChains
from sila_core.motion import ReferenceMotion, load_motion, shipped_motion_path
from sila_core.reward import _FIXED_ROOT_ERROR, TERMS, RewardConfig, RewardTerms
from sila_core.sim import HandSim, HandState, SimConfig

ENV_ID = "SiLa/HandImitation-v0"
NUM_LINKS = len(SEGMENT_LINKS) + len(TIP_LINKS)
OBS_SIZE = 1 + 2 * NUM_JOINTS + 3 * NUM_LINKS + 4 * len(SEGMENT_LINKS)
ACTION_MODES = ("absolute", "residual")
RESIDUAL_BOUNDS = ("clip", "symmetric")
# Physical bounds of each observation block (the hand spans < 0.25 m; velocities are clipped
# to +/-MAX_OBS_VELOCITY in the observation, far beyond what the PD-driven fingers reach).
MAX_OBS_VELOCITY = 100.0
_BOUNDS = [(0.0, 1.0, 1), (-np.pi, np.pi, NUM_JOINTS), (-MAX_OBS_VELOCITY, MAX_OBS_VELOCITY, NUM_JOINTS),
           (-1.0, 1.0, 3 * NUM_LINKS), (-1.0, 1.0, 4 * len(SEGMENT_LINKS))]
OBS_LOW = np.concatenate([np.full(n, lo) for lo, _, n in _BOUNDS]).astype(np.float32)
OBS_HIGH = np.concatenate([np.full(n, hi) for _, hi, n in _BOUNDS]).astype(np.float32)


@dataclass(frozen=True)
class EnvConfig:
    sim: SimConfig = field(default_factory=SimConfig)
    reward: RewardConfig = field(default_factory=RewardConfig)
    action_mode: str = "residual"
    residual_scale: float = 0.3  # rad per unit action in residual mode
    # Residual mode, how the target is kept in the joint range [0, 2]:
    #   clip       target = clip(reference + residual_scale * action)
    #   symmetric  target = reference + w * action, w = min(residual_scale, distance from the
    #              reference to the nearer limit): action noise stays zero-mean in the target
    #              (clipping rectifies it wherever the reference sits at a limit).
    residual_bounds: str = "clip"
    # Residual mode: the action's zero point becomes clip(reference + feedback_gain * (reference -
    # joint angle), 0, 2), a proportional correction of the PD lag: with the PD's own kp it makes
    # the stiffness toward the reference kp * (1 + g), kd unchanged. 0 keeps retargeting as the
    # zero point. Why a fixed term and not a learned one: PPO given a zero-initialised linear
    # skip of the pose error left its weight near 0 (training_presets), while g = 4 alone
    # scores above the half-gap on all six authors' letters.
    feedback_gain: float = 0.0
    episode_steps: int = 2000  # the paper's evaluation horizon
    random_start: bool = True  # reference-state initialisation at a random phase
    # End the episode when the pose error eps_p exceeds this (None: never).
    termination_pose_error: float | None = None

    def __post_init__(self) -> None:
        if self.action_mode not in ACTION_MODES:
            raise ConfigError(f"env.action_mode: {self.action_mode!r}, expected one of {', '.join(ACTION_MODES)}")
        if self.residual_bounds not in RESIDUAL_BOUNDS:
            raise ConfigError(f"env.residual_bounds: {self.residual_bounds!r}, expected one of {', '.join(RESIDUAL_BOUNDS)}")
        if not isinstance(self.episode_steps, int) or self.episode_steps < 1:
            raise ConfigError(f"env.episode_steps: {self.episode_steps!r}, expected an integer >= 1")
        if not (isinstance(self.residual_scale, (int, float)) and 0 < self.residual_scale <= 2):
            raise ConfigError(f"env.residual_scale: {self.residual_scale!r}, expected a number in (0, 2]")
        g = self.feedback_gain
        if isinstance(g, bool) or not (isinstance(g, (int, float)) and np.isfinite(g) and g >= 0):
            raise ConfigError(f"env.feedback_gain: {g!r}, expected a finite number >= 0")
        if g and self.action_mode != "residual":
            raise ConfigError(f"env.feedback_gain: {g!r} applies to residual actions, expected 0 with action_mode 'absolute'")
        t = self.termination_pose_error
        if t is not None and not (isinstance(t, (int, float)) and t > 0):
            raise ConfigError(f"env.termination_pose_error: {t!r}, expected a positive number or null")

    def evaluation(self, steps: int = 2000) -> EnvConfig:
        """The fixed evaluation protocol: start at phase 0, no early termination."""
        return replace(self, episode_steps=steps, random_start=False, termination_pose_error=None)

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)

    @classmethod
    def from_dict(cls, data: dict[str, Any], where: str = "env") -> EnvConfig:
        data = dict(data)
        reject_unknown_keys(where, data, cls)
        sub = {"sim": SimConfig, "reward": RewardConfig}
        for key, klass in sub.items():
            if key in data:
                val = data[key]
                if isinstance(val, klass):
                    continue
                if not isinstance(val, dict):
                    raise ConfigError(f"{where}.{key}: expected a mapping")
                reject_unknown_keys(f"{where}.{key}", val, klass)
                data[key] = klass(**val)
        return cls(**data)


class ImitationEnv(gym.Env):
    metadata = {"render_modes": []}

    def __init__(self, motion: ReferenceMotion | str | None = None, config: EnvConfig | None = None) -> None:
        super().__init__()
        if motion is None:
            motion = load_motion(shipped_motion_path("A"))
        elif not isinstance(motion, ReferenceMotion):
            motion = load_motion(motion)
        self.motion = motion
        self.config = config or EnvConfig()
        self.sim = HandSim(self.config.sim)
        reward = self.config.reward
        self._kernel = StepKernel(FingerChains(), reward.scales, reward.weights, _FIXED_ROOT_ERROR, MAX_OBS_VELOCITY)
        self._obs: np.ndarray | None = None
        self.dt = self.config.sim.control_dt
        self.observation_space = gym.spaces.Box(OBS_LOW, OBS_HIGH, dtype=np.float32)
        self.action_space = gym.spaces.Box(-1.0, 1.0, shape=(NUM_JOINTS,), dtype=np.float32)
        self._steps = 0
        self._state: HandState | None = None
        self.last_terms: RewardTerms | None = None

    # ---- helpers --------------------------------------------------------------------
    @property
    def time(self) -> float:
        return self.sim.time

    def reference_target(self) -> np.ndarray:
        """The reference pose at the next control time: the retargeting PD target."""
        return self.motion.pose(self.sim.time + self.dt)

    def action_to_targets(self, action: np.ndarray) -> np.ndarray:
        # np.minimum/np.maximum: the same as np.clip, several microseconds cheaper per call.
        a = np.minimum(np.maximum(np.asarray(action, dtype=np.float64), -1.0), 1.0)
        if self.config.action_mode == "absolute":
            return a + 1.0
        ref = self.reference_target()
        if self.config.feedback_gain:
            assert self._state is not None, "action_to_targets before reset()"
            ref = ref + self.config.feedback_gain * (ref - self._state.angles)
            ref = np.minimum(np.maximum(ref, JOINT_LOWER), JOINT_UPPER)
        if self.config.residual_bounds == "symmetric":
            width = np.minimum(self.config.residual_scale, np.minimum(ref - JOINT_LOWER, JOINT_UPPER - ref))
            return ref + np.maximum(width, 0.0) * a
        target = ref + self.config.residual_scale * a
        return np.minimum(np.maximum(target, JOINT_LOWER), JOINT_UPPER)

    def _measure(self, ref_pose: np.ndarray, ref_vel: np.ndarray) -> RewardTerms:
        """Read the joints; compute link poses, the reward against the reference and the observation.

        Link poses come from the hand's kinematics applied to the simulated joint angles rather than
        from PyBullet's getLinkStates: with a fixed palm they agree to float precision (tested),
        and one compiled call (sila_core._step_kernel) is far cheaper than the numpy version.
        """
        q, qd = self.sim.joint_state()
        total, errors, values, positions, quats, ref_positions, obs = self._kernel(
            q, qd, ref_pose, ref_vel, self.motion.phase(self.sim.time)
        )
        self._state = HandState(q, qd, positions, quats)
        # The reference the reward was computed against, for evaluation traces.
        self._ref_pose, self._ref_vel, self._ref_tips = ref_pose, ref_vel, ref_positions[15:]
        self._obs = obs
        return RewardTerms(float(total), dict(zip(TERMS, errors.tolist(), strict=True)), dict(zip(TERMS, values.tolist(), strict=True)))

    # ---- gymnasium API --------------------------------------------------------------
    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> tuple[np.ndarray, dict]:
        super().reset(seed=seed)
        start = 0.0
        if options and "start_time" in options:
            start = float(options["start_time"])
        elif self.config.random_start:
            start = float(self.np_random.uniform(0.0, self.motion.duration))
        # Reference-state initialisation: the hand starts in the reference pose and velocity.
        pose, vel = self.motion.sample(start)
        self.sim.reset(pose, vel, time=start)
        self._measure(pose, vel)
        self._steps = 0
        self.last_terms = None
        return self._obs, {"start_time": start}

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict]:
        return self.step_targets(self.action_to_targets(action))

    def step_targets(self, targets: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict]:
        """Advance one control step with explicit PD targets (used by non-learned controllers)."""
        if self._state is None:
            raise RuntimeError("ImitationEnv.step called before reset()")
        self.sim.step(targets)
        self._steps += 1
        t = self.sim.time
        ref_pose, ref_vel = self.motion.sample(t)
        terms = self._measure(ref_pose, ref_vel)
        self.last_terms = terms
        terminated = bool(
            self.config.termination_pose_error is not None
            and terms.errors["pose"] > self.config.termination_pose_error
        )
        truncated = self._steps >= self.config.episode_steps and not terminated
        info = terms.as_info()
        info["time"] = t
        return self._obs, terms.total, terminated, truncated, info

    def close(self) -> None:
        self.sim.close()


class Controller(Protocol):
    """Anything that chooses PD targets for the env each control step."""

    def targets(self, env: ImitationEnv, observation: np.ndarray) -> np.ndarray: ...


def register() -> None:
    if ENV_ID not in gym.registry:
        gym.register(id=ENV_ID, entry_point="sila_core.env:ImitationEnv")


register()
