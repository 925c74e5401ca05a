"""`ImitationEnv`: a gymnasium env in which the hand imitates a reference motion (DeepMimic style).

Observation (float32; for a hand of n joints and S segment links, 1 + 2n + 3(S + 5) + 4S values;
151 on `paper15`, n = S = 15; all in the hand's root frame, the palm on `paper15`):
    [0]        phase of the reference, in [0, 1)
    [1:1+n]    joint angles (rad), joint order
    [..+n]     joint velocities (rad/s)
    [..+3(S+5)] positions (m) of the S segment links then the 5 fingertips, xyz each
    [..+4S]    orientations of the S segment links, quaternion xyzw each
Action in [-1, 1]^n:
    absolute  PD target = the middle of each joint's range + half its width * action: action + 1,
              i.e. [0, 2] rad, on `paper15` (the paper's formulation)
    residual  PD target = reference pose at the next control time + residual_scale * action,
              kept within the joint limits by clipping or by symmetric bounds (EnvConfig.residual_bounds);
              action 0 is exactly the retargeting baseline. With EnvConfig.feedback_gain g > 0
              the residual is around clip(reference + g * (reference - joint angle)) instead.
Reward: `sila_core.env.reward`; every term's value and error is in `info` at every step.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Any, Protocol

import gymnasium as gym
import numpy as np

from sila_core.env.config import EnvConfig
from sila_core.env.reward import FIXED_ROOT_ERROR, TERMS, RewardTerms
from sila_core.env.step_kernel import ABSOLUTE, RESIDUAL_CLIP, RESIDUAL_SYMMETRIC, EnvKernels, Q, env_targets, obs_size
from sila_core.errors import ConfigError
from sila_core.model.hand import NUM_JOINTS, SEGMENT_LINKS, TIP_LINKS
from sila_core.model.kinematics import HandKinematics
from sila_core.motion import ReferenceMotion, load_motion, random_motion, shipped_motion_path
from sila_core.sim import HandSim, HandState

# Physical bounds of each observation block (a hand and forearm span < 0.5 m; velocities are
# clipped to +/-MAX_OBS_VELOCITY in the observation, far beyond what the PD-driven fingers reach).
MAX_OBS_VELOCITY = 100.0


def obs_bounds(num_joints: int, num_links: int) -> tuple[np.ndarray, np.ndarray]:
    """(low, high) of the observation of a hand with these joints and reported links."""
    blocks = [(0.0, 1.0, 1), (-np.pi, np.pi, num_joints), (-MAX_OBS_VELOCITY, MAX_OBS_VELOCITY, num_joints),
              (-1.0, 1.0, 3 * num_links), (-1.0, 1.0, 4 * (num_links - 5))]
    return (np.concatenate([np.full(n, lo) for lo, _, n in blocks]).astype(np.float32),
            np.concatenate([np.full(n, hi) for _, hi, n in blocks]).astype(np.float32))


# paper15's sizes (the paper's hand); an env has its own hand's as `num_joints`, `num_links`.
NUM_LINKS = len(SEGMENT_LINKS) + len(TIP_LINKS)
OBS_SIZE = obs_size(NUM_JOINTS, NUM_LINKS)
OBS_LOW, OBS_HIGH = obs_bounds(NUM_JOINTS, NUM_LINKS)


@dataclass(frozen=True)
class ReferenceState:
    """The reference at one control time, as the reward saw it."""

    pose: np.ndarray  # (n,) rad
    velocity: np.ndarray  # (n,) rad/s
    tips: np.ndarray  # (5, 3) fingertip positions (m), the hand's root frame


class ImitationEnv(gym.Env):
    """`step_info=False` (the training envs): `step` returns an empty info dict instead of every
    term's value and error. The values are the same either way, and `state`, `reference` and
    `last_terms` still give them; they are built when read, not every step."""

    metadata = {"render_modes": []}

    def __init__(self, motion: ReferenceMotion | str | None = None, config: EnvConfig | None = None,
                 *, step_info: bool = True, hand_model: str | None = None) -> None:
        super().__init__()
        config = config or EnvConfig()
        if hand_model is not None:  # gymnasium.make(id, hand_model=...): the id's formulation on that hand
            config = replace(config, sim=replace(config.sim, hand_model=hand_model))
        if motion is None:  # SiLa's letter A on the paper's hand; a smooth random motion on another
            hand = config.sim.hand_model
            motion = load_motion(shipped_motion_path("A")) if hand == "paper15" else random_motion(0, hand=hand)
        elif not isinstance(motion, ReferenceMotion):
            motion = load_motion(motion)
        self.config = config
        self.step_info = bool(step_info)
        self.sim = HandSim(self.config.sim)
        self.hand = hand = self.sim.hand
        self.num_joints = n = hand.num_joints
        reward = self.config.reward
        kinematics = HandKinematics(hand=hand.name)
        self.num_links = len(kinematics.link_names)
        self._kernels = EnvKernels(kinematics, reward.scales, reward.weights, FIXED_ROOT_ERROR, MAX_OBS_VELOCITY)
        self._work = self._kernels.work
        self._errors_at = self._kernels.slices["errors"].start
        self._values_at = self._kernels.slices["values"].start
        cfg = self.config
        mode = ABSOLUTE if cfg.action_mode == "absolute" else (
            RESIDUAL_SYMMETRIC if cfg.residual_bounds == "symmetric" else RESIDUAL_CLIP)
        self._lower, self._upper = np.array(hand.lower, dtype=np.float64), np.array(hand.upper, dtype=np.float64)
        self._target_args = (mode, float(cfg.feedback_gain), float(cfg.residual_scale), self._lower, self._upper)
        self._views = {name: self._kernels.view(name) for name in ("q", "qd", "next_target", "next_pose", "next_vel")}
        self._clipped = self._kernels.view("clipped")
        self.motion = motion  # after _target_args: the compiled step's constants need both
        self._termination = cfg.termination_pose_error
        self._obs: np.ndarray | None = None
        self._total = 0.0
        self.dt = self.config.sim.control_dt
        # The sim time the work array's reference at the next control time belongs to (NaN: none).
        self._measured_at = math.nan
        low, high = obs_bounds(n, self.num_links)
        self.observation_space = gym.spaces.Box(low, high, dtype=np.float32)
        self.action_space = gym.spaces.Box(-1.0, 1.0, shape=(n,), dtype=np.float32)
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
        if motion.hand_model != self.hand.name:
            raise ConfigError(f"motion {motion.name!r} is for hand model {motion.hand_model!r}, expected one for "
                              f"{self.hand.name!r} (the env's)")
        self._motion = motion
        self._motion_args = (motion.angles, motion.frame_duration, motion.duration, motion.loop)
        mode, gain, scale = self._target_args[:3]
        self._step_consts = np.concatenate([[mode, gain, scale, motion.frame_duration, motion.duration,
                                             float(motion.loop)], self._lower, self._upper])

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
            nl = self.num_links
            self._state = HandState(v("q").copy(), v("qd").copy(), v("positions").reshape(nl, 3).copy(),
                                    v("quats").reshape(nl, 4).copy())
        return self._state

    @property
    def reference(self) -> ReferenceState:
        """The reference the last reward was computed against (pose, velocity, fingertip positions)."""
        if self._ref is None:
            if self._obs is None:
                raise RuntimeError("ImitationEnv.reference read before reset()")
            v = self._kernels.view
            self._ref = ReferenceState(v("ref_pose").copy(), v("ref_vel").copy(),
                                       v("ref_positions").reshape(self.num_links, 3)[-5:].copy())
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
        return float(self._work[self._values_at + TERMS.index(name)])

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
        n = self.num_joints
        a = action if isinstance(action, np.ndarray) and action.shape == (n,) else (
            np.asarray(action, dtype=np.float64).reshape(n))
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
                and action.shape == (self.num_joints,)):  # the whole step as one compiled call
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
        terminated = self._termination is not None and self._work[self._errors_at] > self._termination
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

