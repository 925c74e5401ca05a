"""The one-step lookahead controller: a reference point for learned policies, not one."""

from __future__ import annotations

from dataclasses import replace
from functools import cache

import numpy as np

from sila_core.env import ImitationEnv
from sila_core.errors import ConfigError
from sila_core.sim import HandSim, SimConfig

# A joint that moves less than this share of its free response to a change of its target is held
# (by a contact, or by its saturated motor): more target would not move it, and the Newton step,
# dividing by that near-zero response, would throw its target toward a limit and into the contact,
# where the hand chatters. Such a joint keeps the reference as its target this step.
HELD = 0.25


@cache
def free_response(config: SimConfig, probe: float) -> np.ndarray:
    """Each joint's d(next angle)/d(target) over one control step, measured on a hand of its own
    at rest mid-range, self-collision off (no contact, no limit, no motor saturated)."""
    with HandSim(replace(config, self_collision=False)) as sim:
        rest = (np.array(sim.hand.lower) + np.array(sim.hand.upper)) / 2.0
        sim.reset(rest)
        sim.step(rest)
        base = sim.joint_state()[0]
        sim.reset(rest)
        sim.step(rest + probe)
        return (sim.joint_state()[0] - base) / probe


class LookaheadController:
    """A reference point, not a learned policy: the PD target that puts each joint on the
    reference pose one control step ahead, found on the simulator itself.

    Each step it snapshots the physics, tries the retargeting target, measures each joint's
    response to a small target change, and takes `iterations` Newton steps on the target, then
    restores the snapshot. It knows the exact dynamics (a perfect one-step model), which no
    policy has, and it is greedy: it ignores the velocity term and what comes after the next
    step. Its score says how much of retargeting's PD lag a purely reactive correction can
    remove; learned policies can be compared with it. A joint held by a contact or its saturated
    motor (its response below `HELD` of its free one) is not corrected. Costs ~(iterations + 2)
    simulator steps per control step.
    """

    name = "lookahead"

    def __init__(self, iterations: int = 2, probe: float = 0.05) -> None:
        if not isinstance(iterations, int) or iterations < 0:
            raise ConfigError(f"LookaheadController iterations: {iterations!r}, expected an integer >= 0")
        if not probe > 0:
            raise ConfigError(f"LookaheadController probe: {probe!r}, expected a number > 0")
        self.iterations = iterations
        self.probe = probe

    def targets(self, env: ImitationEnv, observation: np.ndarray) -> np.ndarray:
        sim = env.sim
        goal = env.reference_target()
        lower, upper = np.array(sim.hand.lower), np.array(sim.hand.upper)  # the hand's own joint limits
        snapshot, start = sim.save_state(), sim.time

        def next_angles(targets: np.ndarray) -> np.ndarray:
            sim.step(targets)
            angles = sim.joint_state()[0]
            sim.restore_state(snapshot, start)
            return angles

        try:
            targets = goal.copy()
            reached = next_angles(targets)
            # Each joint's gain d(next angle)/d(target); the joints barely couple in one step.
            gain = (next_angles(targets + self.probe) - reached) / self.probe
            held = gain < HELD * free_response(sim.config, self.probe)
            gain = np.maximum(gain, 1e-3)
            for _ in range(self.iterations):
                targets = np.where(held, goal, np.clip(targets + (goal - reached) / gain, lower, upper))
                reached = next_angles(targets)
        finally:
            sim.restore_state(snapshot, start, discard=True)
        return targets
