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
Reward: `sila_core.env.reward`; every term's value and error is in `info` at every step.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Protocol

import gymnasium as gym
import numpy as np

from sila_core.env.config import EnvConfig
from sila_core.env.reward import FIXED_ROOT_ERROR, TERMS, RewardTerms
from sila_core.env.step_kernel import (
    ABSOLUTE,
    ERRORS,
    RESIDUAL_CLIP,
    RESIDUAL_SYMMETRIC,
    VALUES,
    EnvKernels,
    Q,
    env_targets,
)
from sila_core.model.hand import JOINT_LOWER, JOINT_UPPER, NUM_JOINTS, SEGMENT_LINKS, TIP_LINKS
from sila_core.model.kinematics import FingerChains
from sila_core.motion import ReferenceMotion, load_motion, shipped_motion_path
from sila_core.sim import HandSim, HandState

NUM_LINKS = len(SEGMENT_LINKS) + len(TIP_LINKS)
OBS_SIZE = 1 + 2 * NUM_JOINTS + 3 * NUM_LINKS + 4 * len(SEGMENT_LINKS)
# Physical bounds of each observation block (the hand spans < 0.25 m; velocities are clipped
# to +/-MAX_OBS_VELOCITY in the observation, far beyond what the PD-driven fingers reach).
MAX_OBS_VELOCITY = 100.0
_BOUNDS = [(0.0, 1.0, 1), (-np.pi, np.pi, NUM_JOINTS), (-MAX_OBS_VELOCITY, MAX_OBS_VELOCITY, NUM_JOINTS),
           (-1.0, 1.0, 3 * NUM_LINKS), (-1.0, 1.0, 4 * len(SEGMENT_LINKS))]
OBS_LOW = np.concatenate([np.full(n, lo) for lo, _, n in _BOUNDS]).astype(np.float32)
OBS_HIGH = np.concatenate([np.full(n, hi) for _, hi, n in _BOUNDS]).astype(np.float32)


@dataclass(frozen=True)
class ReferenceState:
    """The reference at one control time, as the reward saw it."""

    pose: np.ndarray  # (15,) rad
    velocity: np.ndarray  # (15,) rad/s
    tips: np.ndarray  # (5, 3) fingertip positions (m), palm frame


class ImitationEnv(gym.Env):
    """`step_info=False` (the training envs): `step` returns an empty info dict instead of every
    term's value and error. The values are the same either way, and `state`, `reference` and
    `last_terms` still give them; they are built when read, not every step."""

    metadata = {"render_modes": []}

    def __init__(self, motion: ReferenceMotion | str | None = None, config: EnvConfig | None = None,
                 *, step_info: bool = True) -> None:
        super().__init__()
        if motion is None:
            motion = load_motion(shipped_motion_path("A"))
        elif not isinstance(motion, ReferenceMotion):
            motion = load_motion(motion)
        self.config = config or EnvConfig()
        self.step_info = bool(step_info)
        self.sim = HandSim(self.config.sim)
        reward = self.config.reward
        self._kernels = EnvKernels(FingerChains(), reward.scales, reward.weights, FIXED_ROOT_ERROR, MAX_OBS_VELOCITY)
        self._work = self._kernels.work
        cfg = self.config
        mode = ABSOLUTE if cfg.action_mode == "absolute" else (
            RESIDUAL_SYMMETRIC if cfg.residual_bounds == "symmetric" else RESIDUAL_CLIP)
        self._target_args = (mode, float(cfg.feedback_gain), float(cfg.residual_scale), float(JOINT_LOWER), float(JOINT_UPPER))
        self._views = {name: self._kernels.view(name) for name in ("q", "qd", "next_target", "next_pose", "next_vel")}
        self._clipped = self._kernels.view("clipped")
        self.motion = motion  # after _target_args: the compiled step's constants need both
        self._termination = cfg.termination_pose_error
        self._obs: np.ndarray | None = None
        self._total = 0.0
        self.dt = self.config.sim.control_dt
        # The sim time the work array's reference at the next control time belongs to (NaN: none).
        self._measured_at = math.nan
        self.observation_space = gym.spaces.Box(OBS_LOW, OBS_HIGH, dtype=np.float32)
        self.action_space = gym.spaces.Box(-1.0, 1.0, shape=(NUM_JOINTS,), dtype=np.float32)
        self._steps = 0
        self._stepped = False  # a step since the last reset (last_terms is None until then)
        self._state: HandState | None = None
        self._ref: ReferenceState | None = None

    # ---- helpers --------------------------------------------------------------------
    @property
    def motion(self) -> ReferenceMotion:
        return self._motion

    @motion.setter
    def motion(self, motion: ReferenceMotion) -> None:
        """Another motion to imitate from the next reset on (the compiled step reads its arrays)."""
        if not isinstance(motion, ReferenceMotion):
            raise TypeError(f"motion: {type(motion).__name__}, expected a ReferenceMotion")
        self._motion = motion
        self._motion_args = (motion.angles, motion.frame_duration, motion.duration, motion.loop)
        self._step_consts = np.array([*self._target_args, motion.frame_duration, motion.duration, float(motion.loop)])

    @property
    def time(self) -> float:
        return self.sim.time

    @property
    def state(self) -> HandState:
        """The hand's state at the last measurement (after reset or the last step)."""
        if self._state is None:
            if self._obs is None:
                raise RuntimeError("ImitationEnv.state read before reset()")
            v = self._kernels.view
            self._state = HandState(v("q").copy(), v("qd").copy(), v("positions").reshape(20, 3).copy(),
                                    v("quats").reshape(20, 4).copy())
        return self._state

    @property
    def reference(self) -> ReferenceState:
        """The reference the last reward was computed against (pose, velocity, fingertip positions)."""
        if self._ref is None:
            if self._obs is None:
                raise RuntimeError("ImitationEnv.reference read before reset()")
            v = self._kernels.view
            self._ref = ReferenceState(v("ref_pose").copy(), v("ref_vel").copy(), v("ref_positions").reshape(20, 3)[15:].copy())
        return self._ref

    @property
    def last_terms(self) -> RewardTerms | None:
        """The last step's reward terms (None after reset)."""
        if not self._stepped:
            return None
        v = self._kernels.view
        errors, values = v("errors").tolist(), v("values").tolist()
        return RewardTerms(self._total, dict(zip(TERMS, errors, strict=True)), dict(zip(TERMS, values, strict=True)))

    def term_value(self, name: str) -> float:
        """exp(-k * eps) of one reward term at the last measurement, without building last_terms."""
        return float(self._work[VALUES + TERMS.index(name)])

    def work_view(self, name: str) -> np.ndarray:
        """A view of one block of the last measurement (sila_core.env.step_kernel.WORK_SLICES:
        "q", "ref_pose", ...), overwritten in place by every step: for wrappers that read it
        each step without copies."""
        return self._kernels.view(name)

    def next_reference(self, *, copy: bool = True) -> tuple[np.ndarray, np.ndarray]:
        """The reference pose and velocity at the next control time (ReferenceMotion.sample).
        copy=False may return views that the next step overwrites."""
        if self.sim.time != self._measured_at:
            return self.motion.sample(self.sim.time + self.dt)
        pose, vel = self._views["next_pose"], self._views["next_vel"]
        return (pose.copy(), vel.copy()) if copy else (pose, vel)

    def reference_target(self) -> np.ndarray:
        """The reference pose at the next control time: the retargeting PD target."""
        return self.motion.pose(self.sim.time + self.dt)

    def action_to_targets(self, action: np.ndarray) -> np.ndarray:
        self._targets_into_work(action)
        return self._kernels.view("targets").copy()

    def _targets_into_work(self, action: np.ndarray) -> None:
        if self._obs is None and self.config.feedback_gain:
            raise RuntimeError("ImitationEnv.action_to_targets called before reset()")
        a = action if isinstance(action, np.ndarray) and action.shape == (NUM_JOINTS,) else (
            np.asarray(action, dtype=np.float64).reshape(NUM_JOINTS))
        if self.sim.time == self._measured_at:
            reference = self._views["next_target"]
        else:  # the sim moved without a measurement (e.g. a lookahead controller's trial steps)
            reference = self.reference_target()
        env_targets(a, reference, self._views["q"], self._work, *self._target_args)

    def _measure(self) -> None:
        """Read the joints; compute the reference, link poses, the reward and the observation.

        Link poses come from the hand's kinematics applied to the simulated joint angles rather than
        from PyBullet's getLinkStates: with a fixed palm they agree to float precision (tested),
        and one compiled call (sila_core.env.step_kernel) is far cheaper than the numpy version.
        """
        sim = self.sim
        sim.read_joint_state_into(self._work, Q)
        t = sim.time
        self._total, self._obs = self._kernels.measure(*self._motion_args, t, t + self.dt)
        self._measured_at = t
        self._state = None
        self._ref = None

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
        self._measure()
        self._steps = 0
        self._stepped = False
        return self._obs, {"start_time": start}

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict]:
        if self._obs is None:
            raise RuntimeError("ImitationEnv.step called before reset()")
        sim = self.sim
        c = sim.c_control
        if (c is not None and sim.time == self._measured_at and type(action) is np.ndarray
                and action.shape == (NUM_JOINTS,)):  # the whole step as one compiled call
            t = sim.time + self.dt  # HandSim.step's own time update
            self._total, self._obs = self._kernels.step_c(c, action, self._step_consts, self._motion.angles, t,
                                                          t + self.dt)
            sim.time = t
            self._measured_at = t  # _measure's bookkeeping, inline: a helper call costs ~1% of the step
            self._state = None
            self._ref = None
            return self._finish_step()
        self._targets_into_work(action)
        sim.step_clipped(self._clipped)
        return self._after_step()

    def step_targets(self, targets: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict]:
        """Advance one control step with explicit PD targets (used by non-learned controllers)."""
        if self._obs is None:
            raise RuntimeError("ImitationEnv.step called before reset()")
        self.sim.step(targets)
        return self._after_step()

    def _after_step(self) -> tuple[np.ndarray, float, bool, bool, dict]:
        self._measure()
        return self._finish_step()

    def _finish_step(self) -> tuple[np.ndarray, float, bool, bool, dict]:
        self._steps += 1
        self._stepped = True
        terminated = self._termination is not None and self._work[ERRORS] > self._termination
        truncated = self._steps >= self.config.episode_steps and not terminated
        if not self.step_info:
            return self._obs, self._total, terminated, truncated, {}
        info = self.last_terms.as_info()  # type: ignore[union-attr]
        info["time"] = self.sim.time
        return self._obs, self._total, terminated, truncated, info

    def close(self) -> None:
        self.sim.close()


class Controller(Protocol):
    """Anything that chooses PD targets for the env each control step."""

    def targets(self, env: ImitationEnv, observation: np.ndarray) -> np.ndarray: ...

