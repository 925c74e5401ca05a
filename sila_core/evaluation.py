"""The evaluation protocol.

Every score in SiLa is the cumulative reward over a fixed number of control steps (2000 by
default, max 2000), starting at phase 0 in the reference pose, with no early termination.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from sila_core.control.lookahead import LookaheadController
from sila_core.control.retargeting import RetargetingController
from sila_core.env import TERMS, Controller, EnvConfig, ImitationEnv
from sila_core.errors import ConfigError
from sila_core.motion import ReferenceMotion


@dataclass(frozen=True)
class EpisodeTrace:
    """Per-step traces of one evaluation episode (T steps)."""

    time: np.ndarray  # (T,) simulated seconds after each step
    phase: np.ndarray  # (T,)
    ref_angles: np.ndarray  # (T, 15)
    sim_angles: np.ndarray  # (T, 15)
    ref_velocities: np.ndarray  # (T, 15)
    sim_velocities: np.ndarray  # (T, 15)
    targets: np.ndarray  # (T, 15) PD targets applied
    ref_tips: np.ndarray  # (T, 5, 3)
    sim_tips: np.ndarray  # (T, 5, 3)
    reward: np.ndarray  # (T,)
    penetration: np.ndarray  # (T,) deepest overlap of two of the hand's links (m); 0 without self-collision
    term_values: dict[str, np.ndarray]  # each (T,)
    term_errors: dict[str, np.ndarray]


@dataclass(frozen=True)
class EvaluationResult:
    motion: str
    controller: str
    steps: int
    total: float
    term_sums: dict[str, float]  # sum over steps of each weighted term; they add to `total`
    trace: EpisodeTrace
    hand_model: str = "paper15"  # the hand simulated

    def summary(self) -> dict[str, float]:
        return {"total": self.total, **{f"sum_{k}": v for k, v in self.term_sums.items()}}


def evaluate(
    controller: Controller,
    motion: ReferenceMotion,
    steps: int = 2000,
    env_config: EnvConfig | None = None,
    name: str | None = None,
) -> EvaluationResult:
    """Run one fixed-start episode and return the cumulative reward and traces."""
    if not isinstance(steps, int) or steps < 1:
        raise ConfigError(f"steps: {steps!r}, expected an integer >= 1")
    if env_config is None:
        # A trained policy carries the env config it was trained with (residual bounds, scale);
        # scoring it under the default config would silently change its action mapping.
        env_config = getattr(controller, "env_config", None)
    config = (env_config or EnvConfig()).evaluation(steps)
    env = ImitationEnv(motion, config)
    try:
        obs, _ = env.reset(seed=0, options={"start_time": 0.0})
        weights = config.reward.weights
        lower, upper = np.array(env.sim.hand.lower), np.array(env.sim.hand.upper)  # the targets the PD takes
        rows: dict[str, list] = {k: [] for k in ("time", "phase", "ra", "sa", "rv", "sv", "tg", "rt", "st", "r", "pen")}
        values = {k: [] for k in TERMS}
        errors = {k: [] for k in TERMS}
        for _ in range(steps):
            targets = np.asarray(controller.targets(env, obs), dtype=np.float64)
            obs, reward, terminated, truncated, info = env.step_targets(targets)
            state, ref = env.state, env.reference
            t = env.time
            ref_pose, ref_vel = ref.pose, ref.velocity
            rows["time"].append(t)
            rows["phase"].append(motion.phase(t))
            rows["ra"].append(ref_pose)
            rows["sa"].append(state.angles)
            rows["rv"].append(ref_vel)
            rows["sv"].append(state.velocities)
            rows["tg"].append(np.clip(targets, lower, upper))
            rows["rt"].append(ref.tips.copy())
            rows["st"].append(state.fingertips)
            rows["r"].append(reward)
            rows["pen"].append(env.sim.penetration())
            for k in TERMS:
                values[k].append(info[f"reward_{k}"])
                errors[k].append(info[f"error_{k}"])
            if terminated or truncated:
                break
    finally:
        env.close()
    term_values = {k: np.asarray(v) for k, v in values.items()}
    term_sums = {k: float(w * term_values[k].sum()) for k, w in zip(TERMS, weights, strict=False)}
    trace = EpisodeTrace(
        time=np.asarray(rows["time"]),
        phase=np.asarray(rows["phase"]),
        ref_angles=np.asarray(rows["ra"]),
        sim_angles=np.asarray(rows["sa"]),
        ref_velocities=np.asarray(rows["rv"]),
        sim_velocities=np.asarray(rows["sv"]),
        targets=np.asarray(rows["tg"]),
        ref_tips=np.asarray(rows["rt"]),
        sim_tips=np.asarray(rows["st"]),
        reward=np.asarray(rows["r"]),
        penetration=np.asarray(rows["pen"]),
        term_values=term_values,
        term_errors={k: np.asarray(v) for k, v in errors.items()},
    )
    return EvaluationResult(
        motion=motion.name,
        controller=name or getattr(controller, "name", type(controller).__name__),
        steps=len(trace.reward),
        total=float(trace.reward.sum()),
        term_sums=term_sums,
        trace=trace,
        hand_model=motion.hand_model,
    )


def evaluate_retargeting(motion: ReferenceMotion, steps: int = 2000, env_config: EnvConfig | None = None) -> EvaluationResult:
    return evaluate(RetargetingController(), motion, steps, env_config)


def evaluate_lookahead(motion: ReferenceMotion, steps: int = 2000, env_config: EnvConfig | None = None) -> EvaluationResult:
    return evaluate(LookaheadController(), motion, steps, env_config)
