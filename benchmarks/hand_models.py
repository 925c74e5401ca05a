"""Every hand model side by side: joints, what its kinematics can reach, and its physics speed.

For each hand: the number of joints; the closest its thumb tip comes to the pinky's (forward
kinematics over those two fingers' joints, the reach W needs); whether the index tip can pass the
middle finger's (R); the deepest self-overlap at rest; and bare PyBullet steps/s of the hand with
its PD motors engaged and self-collision on, as a ratio to `paper15`'s in the same command.

    python benchmarks/hand_models.py [--seconds 3]
"""

from __future__ import annotations

import argparse
import time

import numpy as np
import pybullet as p
from scipy.optimize import minimize

from sila_core.model.hands import HAND_MODELS, hand_model
from sila_core.model.kinematics import HandKinematics
from sila_core.sim import HandSim, SimConfig
from sila_core.sim.contact import ContactModel


def closest_tips(name: str, a: int, b: int, fingers: tuple[str, ...]) -> float:
    """Least distance (m) between fingertips a and b over the joints of `fingers`."""
    kin, spec = HandKinematics(hand=name), hand_model(name)
    free = [i for i, n in enumerate(spec.joint_names) if n.startswith(fingers)]
    lo, hi = np.array(spec.lower)[free], np.array(spec.upper)[free]

    def gap(x: np.ndarray) -> float:
        q = np.zeros(spec.num_joints)
        q[free] = x
        tips = kin.fingertips(q)
        return float(np.linalg.norm(tips[a] - tips[b]))

    rng = np.random.default_rng(1)
    return min(minimize(gap, rng.uniform(lo, hi), bounds=list(zip(lo, hi, strict=True)), method="L-BFGS-B").fun
               for _ in range(8))


def index_crosses_middle(name: str) -> bool:
    """Whether some pose of the index and middle fingers puts the index tip on the little-finger side of the middle tip."""
    kin, spec = HandKinematics(hand=name), hand_model(name)
    free = [i for i, n in enumerate(spec.joint_names) if n.startswith(("index", "middle"))]
    lo, hi = np.array(spec.lower)[free], np.array(spec.upper)[free]
    rng = np.random.default_rng(2)
    for _ in range(4000):
        q = np.zeros(spec.num_joints)
        q[free] = rng.uniform(lo, hi)
        tips = kin.fingertips(q)
        if tips[1, 0] < tips[2, 0] - 0.005:
            return True
    return False


def bare_steps_per_second(name: str, seconds: float) -> float:
    spec = hand_model(name)
    with HandSim(SimConfig(self_collision=True, hand_model=name)) as sim:
        rest = np.array(spec.default)
        sim.reset(rest)
        sim.step(rest)  # engage the PD motors at the rest pose
        client, n, start = sim._client, 0, time.perf_counter()
        while time.perf_counter() - start < seconds:
            for _ in range(100):
                p.stepSimulation(physicsClientId=client)
            n += 100
        return n / (time.perf_counter() - start)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=3.0, help="seconds of stepping per hand")
    args = ap.parse_args()
    speeds = {name: bare_steps_per_second(name, args.seconds) for name in HAND_MODELS}
    print("| hand | joints | thumb tip to pinky tip, closest (mm) | index crosses middle | rest overlap (mm) "
          "| bare steps/s | / paper15 |")
    print("|---|---|---|---|---|---|---|")
    for name in HAND_MODELS:
        spec = hand_model(name)
        with ContactModel(hand=name) as contact:
            rest = 1e3 * contact.deepest(np.array(spec.default))
        reach = 1e3 * closest_tips(name, 0, 4, ("thumb", "pinky"))
        print(f"| {name} | {spec.num_joints} | {reach:.1f} | {'yes' if index_crosses_middle(name) else 'no'} | "
              f"{rest:.2f} | {speeds[name]:,.0f} | {speeds[name] / speeds['paper15']:.2f} |")


if __name__ == "__main__":
    main()
