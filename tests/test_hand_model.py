"""The paper's hand (`paper15`): the URDF loads, has 15 revolute joints with limits, and simulates sanely
(tests/test_hand_models.py loads and simulates every hand model)."""

from __future__ import annotations

import numpy as np
import pybullet as p

from sila_core.model.hand import JOINT_NAMES, TIP_LINKS, URDF_PATH, generate_urdf
from sila_core.sim import HandSim, SimConfig


def test_committed_urdf_matches_generator() -> None:
    assert URDF_PATH.read_text() == generate_urdf(), "run `python -m sila_core.model.hand` to regenerate"


def test_urdf_has_15_revolute_joints_with_limits() -> None:
    client = p.connect(p.DIRECT)
    try:
        body = p.loadURDF(str(URDF_PATH), useFixedBase=True, physicsClientId=client)
        revolute, links = [], []
        for i in range(p.getNumJoints(body, physicsClientId=client)):
            info = p.getJointInfo(body, i, physicsClientId=client)
            links.append(info[12].decode())
            if info[2] == p.JOINT_REVOLUTE:
                revolute.append((info[1].decode(), info[8], info[9], tuple(info[13])))
        assert [r[0] for r in revolute] == list(JOINT_NAMES)
        for name, lower, upper, axis in revolute:
            assert (lower, upper) == (0.0, 2.0), name
            assert sum(abs(a) > 0 for a in axis) == 1, f"{name} must have a single axis"
        assert set(TIP_LINKS) <= set(links)
    finally:
        p.disconnect(client)


def test_random_pd_targets_stay_within_limits() -> None:
    # Without self-collision: targets that jump across the range drive the joints at up to
    # PyBullet's 100 rad/s, a link then moves farther in one 1/240 s step than a finger is thick,
    # and with contact on it can pass through another and be pushed past its limit
    # (test_self_collision covers the speeds where contact holds).
    rng = np.random.default_rng(42)
    config = SimConfig(self_collision=False)
    with HandSim(config) as sim:
        sim.reset(np.full(15, 1.0))
        seconds = 5.0
        steps = int(seconds / config.control_dt)
        lowest, highest = np.inf, -np.inf
        for k in range(steps):
            if k % 24 == 0:  # a new random target 10 times a second
                targets = rng.uniform(-0.5, 2.5, 15)  # deliberately beyond the limits
            sim.step(targets)
            q, qd = sim.joint_state()
            assert np.all(np.isfinite(q)) and np.all(np.isfinite(qd))
            lowest, highest = min(lowest, q.min()), max(highest, q.max())
        assert lowest >= -0.05 and highest <= 2.05, (lowest, highest)
        assert highest - lowest > 1.5, "the targets should have moved the joints across their range"
