"""The paper's PD controller tuning objective: eps_control = eps_pose + eps_vel.

The hand is simulated under PD gains (kp, kd) with the PD target set to the reference pose
(the retargeting controller), on a seeded random reference motion, over the fixed evaluation
protocol (start at phase 0 in the reference pose, no early termination). eps_pose and eps_vel
are the reward's error terms (`sila_core.env.reward`): per step, the sum over the 15 joints of the
squared angle error (rad^2) and of the squared velocity error ((rad/s)^2).

We report their MEANS over the steps, not sums: a mean does not change with the episode length,
so sweeps of different `steps` stay comparable, and ranking by mean or sum is the same for a fixed
length. Because eps_vel is in (rad/s)^2 it dominates eps_pose by orders of magnitude once the
gains are badly off; that is the paper's definition, kept as is.
"""

from __future__ import annotations

from dataclasses import dataclass

from sila_core.control.retargeting import RetargetingController
from sila_core.env import EnvConfig
from sila_core.errors import ConfigError
from sila_core.evaluation import EvaluationResult, evaluate
from sila_core.motion import ReferenceMotion, random_motion
from sila_core.sim import SimConfig


@dataclass(frozen=True)
class ControlError:
    kp: float
    kd: float
    eps_pose: float  # mean over steps of the summed squared joint-angle error (rad^2)
    eps_vel: float  # mean over steps of the summed squared joint-velocity error ((rad/s)^2)
    steps: int
    total_reward: float  # the retargeting score under these gains, for reference

    @property
    def eps_control(self) -> float:
        return self.eps_pose + self.eps_vel


def tuning_motion(seed: int, hand: str = "paper15") -> ReferenceMotion:
    """The seeded random reference motion the gains are tuned on."""
    if not isinstance(seed, int) or seed < 0:
        raise ConfigError(f"motion_seed: {seed!r}, expected an integer >= 0")
    return random_motion(seed, hand=hand)


def simulate_gains(
    kp: float, kd: float, motion: ReferenceMotion, steps: int = 2000, base: EnvConfig | None = None
) -> EvaluationResult:
    """Run retargeting under gains (kp, kd); the rest of the env config comes from `base`."""
    base = base or EnvConfig()
    sim = SimConfig(**{**base.sim.to_dict(), "kp": float(kp), "kd": float(kd)})
    config = EnvConfig(**{**{k: getattr(base, k) for k in base.__dataclass_fields__}, "sim": sim})
    return evaluate(RetargetingController(), motion, steps, config, name=f"pd(kp={kp:.4g},kd={kd:.4g})")


def control_error_of(result: EvaluationResult, kp: float, kd: float) -> ControlError:
    errors = result.trace.term_errors
    eps_pose = float(errors["pose"].mean())
    eps_vel = float(errors["velocity"].mean())
    return ControlError(kp, kd, eps_pose, eps_vel, result.steps, result.total)


def control_error(
    kp: float, kd: float, motion_seed: int = 0, steps: int = 2000, hand: str = "paper15"
) -> tuple[ControlError, EvaluationResult]:
    """eps_control for gains (kp, kd) on random_motion(motion_seed) of a hand; also the full evaluation."""
    base = EnvConfig(sim=SimConfig(hand_model=hand))
    result = simulate_gains(kp, kd, tuning_motion(motion_seed, hand), steps, base)
    return control_error_of(result, kp, kd), result
