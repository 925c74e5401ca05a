"""Env throughput against bare PyBullet stepping of the same model, in one process.

Prints steps/s of:
  bare      stepSimulation x substeps per control step (the same URDF, fixed base, PD motors engaged)
  control   bare + setting the 15 PD targets + reading the joint states (what any controller does)
  env       ImitationEnv.step (PD targets, physics, state, reference, reward, observation, info)
  train     the same with step_info=False, as the training envs run it (no info dict)
  *-py      the same loop with pybullet's Python functions doing the control step's calls
            instead of HandSim's compiled C calls (sila_core.sim.pybullet_capi)
for the hand with self-collision on (the default) and off, and the ratios to bare, with each
loop's per-step overhead in microseconds beside the bare step time. The physics cost depends on
the trajectory (joint limits add constraint rows), so the -py env loops also time their own
stepSimulation calls: "in-loop" overhead = step time - physics time of the same steps, which
holds on any host. The compiled loops step the same trajectory to the last bit, so their in-loop
overhead is taken against the physics time of their -py twin. Rounds alternate between the loops
and the best round of each counts, so a noisy neighbour on the machine affects all of them
alike. Last, the cost of self-collision: each loop's steps/s with it on over the same with it off.

    python benchmarks/env_throughput.py [--steps 3000] [--rounds 5] [--substeps 1 8] [--self-collision on off]
"""

from __future__ import annotations

import argparse
import time

import numpy as np
import pybullet as p

import sila_core.sim.hand_sim
from sila_core.env import EnvConfig, ImitationEnv
from sila_core.model.hands import DEFAULT_HAND_MODEL, HAND_MODELS
from sila_core.motion import random_motion
from sila_core.sim import SimConfig
from sila_core.sim.pybullet_capi import unavailable_reason


class TimedPyBullet:
    """pybullet with stepSimulation timed; every other function is pybullet's own (bound as
    instance attributes, so looking one up costs what a module attribute does)."""

    def __init__(self) -> None:
        self.__dict__.update({k: getattr(p, k) for k in dir(p) if not k.startswith("__")})
        self.seconds = 0.0
        clock, step = time.perf_counter, p.stepSimulation

        def stepSimulation(**kwargs: int) -> None:  # noqa: N802 - pybullet's name
            t0 = clock()
            step(**kwargs)
            self.seconds += clock() - t0

        self.stepSimulation = stepSimulation


def bare_loop(env: ImitationEnv, steps: int) -> float:
    sim, c = env.sim, env.sim._client
    # Engage the same PD motors once: their constraint rows are part of each physics step,
    # so bare stepping without them would not be the same model.
    sim.step(_hold_pose(env))
    t0 = time.perf_counter()
    for _ in range(steps):
        for _ in range(sim.config.substeps):
            p.stepSimulation(physicsClientId=c)
    return steps / (time.perf_counter() - t0)


def _hold_pose(env: ImitationEnv) -> np.ndarray:
    """The middle of each joint's range (1 rad on paper15)."""
    return 0.5 * (np.array(env.hand.lower) + np.array(env.hand.upper))


def control_loop(env: ImitationEnv, steps: int) -> float:
    sim = env.sim
    targets = _hold_pose(env)
    t0 = time.perf_counter()
    for _ in range(steps):
        sim.step(targets)
        sim.joint_state()
    return steps / (time.perf_counter() - t0)


def env_loop(env: ImitationEnv, steps: int, timed: TimedPyBullet | None = None) -> float:
    """steps/s; with `timed`, its stepSimulation calls are timed (the in-loop physics time)."""
    action = np.zeros(env.num_joints, dtype=np.float32)
    env.reset(seed=0)
    if timed is not None:
        timed.seconds, sila_core.sim.hand_sim.p = 0.0, timed
    try:
        t0 = time.perf_counter()
        for _ in range(steps):
            _, _, terminated, truncated, _ = env.step(action)
            if terminated or truncated:
                env.reset()
        return steps / (time.perf_counter() - t0)
    finally:
        sila_core.sim.hand_sim.p = p


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=3000)
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--substeps", type=int, nargs="+", default=[1, 8])
    ap.add_argument("--self-collision", nargs="+", choices=("on", "off"), default=["on", "off"])
    ap.add_argument("--hand-model", choices=HAND_MODELS, default=DEFAULT_HAND_MODEL, help="the hand (default paper15)")
    args = ap.parse_args()
    motion = random_motion(0, hand=args.hand_model)
    print(f"hand model {args.hand_model}")
    rates: dict[tuple[int, str], dict[str, float]] = {}
    if (reason := unavailable_reason()) is not None:
        print(f"note: the compiled C calls are not available ({reason}); every loop uses pybullet's Python calls")
    print(f"{'contact':>7} {'substeps':>8} {'Hz':>5} {'loop':>8} {'steps/s':>8} {'/bare':>6} {'us/step':>8} {'overhead us':>12} "
          f"{'in-loop physics us':>19} {'in-loop overhead us':>20}")
    for substeps, contact in ((s, c) for s in args.substeps for c in args.self_collision):
        config = EnvConfig(sim=SimConfig(substeps=substeps, self_collision=contact == "on", hand_model=args.hand_model))
        envs = {"env": ImitationEnv(motion, config), "train": ImitationEnv(motion, config, step_info=False),
                "env-py": ImitationEnv(motion, config), "train-py": ImitationEnv(motion, config, step_info=False)}
        envs["env-py"].sim.use_python_calls()
        envs["train-py"].sim.use_python_calls()
        env, py_env = envs["env"], envs["env-py"]
        timed = TimedPyBullet()
        best = {"bare": 0.0, "control": 0.0, "control-py": 0.0, "env": 0.0, "env-py": 0.0, "train": 0.0, "train-py": 0.0}
        physics_us = {"env": np.inf, "train": np.inf}  # the best round's physics time of each -py loop
        for _ in range(args.rounds):
            env.reset(seed=0)
            best["bare"] = max(best["bare"], bare_loop(env, args.steps))
            env.reset(seed=0)
            best["control"] = max(best["control"], control_loop(env, args.steps))
            py_env.reset(seed=0)
            best["control-py"] = max(best["control-py"], control_loop(py_env, args.steps))
            for name in ("env", "train"):
                for n in (name, name + "-py"):
                    best[n] = max(best[n], env_loop(envs[n], args.steps))
                env_loop(envs[name + "-py"], args.steps, timed)
                physics_us[name] = min(physics_us[name], timed.seconds / args.steps * 1e6)
        for e in envs.values():
            e.close()
        hz = 1.0 / SimConfig(substeps=substeps).control_dt
        bare_us = 1e6 / best["bare"]
        for name, rate in best.items():
            ph = physics_us.get(name.removesuffix("-py"))
            tail = f"{ph:>19.1f} {1e6 / rate - ph:>20.1f}" if ph is not None else f"{'':>19} {'':>20}"
            print(f"{contact:>7} {substeps:>8} {hz:>5.0f} {name:>8} {rate:>8.0f} {rate / best['bare']:>6.2f} {1e6 / rate:>8.1f} "
                  f"{1e6 / rate - bare_us:>12.1f} {tail}")
        rates[substeps, contact] = best
    for substeps in args.substeps:
        if (substeps, "on") in rates and (substeps, "off") in rates:
            on, off = rates[substeps, "on"], rates[substeps, "off"]
            ratios = ", ".join(f"{k} {on[k] / off[k]:.3f} ({1e6 / on[k] - 1e6 / off[k]:+.1f} us)" for k in on)
            print(f"self-collision cost, substeps {substeps}: steps/s on/off: {ratios}")


if __name__ == "__main__":
    main()
