"""Env throughput against bare PyBullet stepping of the same model, in one process.

Prints steps/s of:
  bare      stepSimulation x substeps per control step (the same URDF, fixed base, PD motors engaged)
  control   bare + setting the 15 PD targets + reading the joint states (what any controller does)
  env       ImitationEnv.step (PD targets, physics, state, reference, reward, observation, info)
and the ratios env/bare and env/control. Rounds alternate between the three loops and the
best round of each counts, so a noisy neighbour on the machine affects all of them alike.

    python benchmarks/env_throughput.py [--steps 3000] [--rounds 5] [--substeps 1 8]
"""

from __future__ import annotations

import argparse
import time

import numpy as np
import pybullet as p

from sila_core.env import EnvConfig, ImitationEnv
from sila_core.motion import random_motion
from sila_core.sim import SimConfig


def bare_loop(env: ImitationEnv, steps: int) -> float:
    sim, c = env.sim, env.sim._client
    # Engage the same 15 PD motors once: their constraint rows are part of each physics step,
    # so bare stepping without them would not be the same model.
    sim.step(np.full(15, 1.0))
    t0 = time.perf_counter()
    for _ in range(steps):
        for _ in range(sim.config.substeps):
            p.stepSimulation(physicsClientId=c)
    return steps / (time.perf_counter() - t0)


def control_loop(env: ImitationEnv, steps: int) -> float:
    sim = env.sim
    targets = np.full(15, 1.0)
    t0 = time.perf_counter()
    for _ in range(steps):
        sim.step(targets)
        sim.joint_state()
    return steps / (time.perf_counter() - t0)


def env_loop(env: ImitationEnv, steps: int) -> float:
    action = np.zeros(15, dtype=np.float32)
    env.reset(seed=0)
    t0 = time.perf_counter()
    for _ in range(steps):
        _, _, terminated, truncated, _ = env.step(action)
        if terminated or truncated:
            env.reset()
    return steps / (time.perf_counter() - t0)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=3000)
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--substeps", type=int, nargs="+", default=[1, 8])
    args = ap.parse_args()
    motion = random_motion(0)
    print(f"{'substeps':>8} {'control Hz':>10} {'bare/s':>9} {'control/s':>10} {'env/s':>8} {'env/bare':>9} {'env/control':>12}")
    for substeps in args.substeps:
        env = ImitationEnv(motion, EnvConfig(sim=SimConfig(substeps=substeps)))
        env.reset(seed=0)
        best = {"bare": 0.0, "control": 0.0, "env": 0.0}
        for _ in range(args.rounds):
            env.reset(seed=0)
            best["bare"] = max(best["bare"], bare_loop(env, args.steps))
            env.reset(seed=0)
            best["control"] = max(best["control"], control_loop(env, args.steps))
            best["env"] = max(best["env"], env_loop(env, args.steps))
        env.close()
        hz = 1.0 / SimConfig(substeps=substeps).control_dt
        print(
            f"{substeps:>8} {hz:>10.0f} {best['bare']:>9.0f} {best['control']:>10.0f} {best['env']:>8.0f} "
            f"{best['env'] / best['bare']:>9.2f} {best['env'] / best['control']:>12.2f}"
        )


if __name__ == "__main__":
    main()
