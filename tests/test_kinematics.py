"""Forward kinematics of the reference agree with PyBullet on the same pose."""

from __future__ import annotations

import numpy as np

from sila_core.model.kinematics import HandKinematics
from sila_core.sim import HandSim


def test_fingertips_agree_with_simulator_reset_to_the_same_pose() -> None:
    rng = np.random.default_rng(0)
    kin = HandKinematics()
    with HandSim() as sim:
        for _ in range(20):
            pose = rng.uniform(0.0, 2.0, 15)
            sim.reset(pose)
            state = sim.state()
            np.testing.assert_allclose(state.angles, pose, atol=1e-12)
            poses = kin.forward(pose)
            np.testing.assert_allclose(kin.fingertips(pose), state.fingertips, atol=1e-6)
            np.testing.assert_allclose(poses.positions, state.link_positions, atol=1e-6)
            # Quaternions up to sign.
            dots = np.abs(np.sum(poses.quaternions * state.link_quaternions, axis=1))
            np.testing.assert_allclose(dots, 1.0, atol=1e-6)


def test_open_hand_fingertips_are_anthropometric() -> None:
    tips = HandKinematics().fingertips(np.zeros(15))
    # Open hand: middle fingertip about 0.17-0.19 m above the wrist (a 0.19 m hand).
    assert 0.16 < tips[2, 2] < 0.20
    # Bending every finger pulls the tips toward the palm side (-y).
    bent = HandKinematics().fingertips(np.full(15, 1.0))
    assert np.all(bent[1:, 1] < tips[1:, 1] - 0.02)


def test_fingertips_in_a_link_are_the_root_fingertips_seen_from_that_link() -> None:
    kin = HandKinematics(hand="human23")
    q = np.linspace(-0.3, 0.9, kin.hand.num_joints)
    tips, rot = kin.fingertips_in(q, "palm")
    frame_rot, origin = kin.frame(q, "palm")
    np.testing.assert_array_equal(rot, frame_rot)
    np.testing.assert_array_equal(tips, (kin.fingertips(q) - origin) @ frame_rot)
