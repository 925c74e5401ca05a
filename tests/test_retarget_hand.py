"""Retargeting a pose onto a robot hand (`sila_core.model.retarget`): a robot's own pose comes
back through its landmarks, human poses land within the robot's limits and nearer their vectors
than the start, the same input gives the same angles, and bad settings are one line."""

from __future__ import annotations

import numpy as np
import pytest

from sila_core.errors import ConfigError
from sila_core.model.hands import hand_model
from sila_core.model.kinematics import HandKinematics
from sila_core.model.retarget import RetargetConfig, Retargeter

ROBOTS = ("shadow", "leap")


@pytest.mark.parametrize("robot", ROBOTS)
def test_a_robot_pose_comes_back_through_its_landmarks(robot: str) -> None:
    # The robot's own pose as the source (scale 1): its landmarks' vectors, retargeted from the
    # default pose, give back the same landmarks to 0.05 mm (about 0.002 mm measured).
    spec, kin = hand_model(robot), HandKinematics(hand=robot)
    lower, upper = np.array(spec.lower), np.array(spec.upper)
    retarget = Retargeter(RetargetConfig(robot=robot, source=robot, scale=1.0))
    present = np.array(spec.landmark_present)
    rng = np.random.default_rng(11)
    for _ in range(3):
        q = lower + (upper - lower) * rng.uniform(0.2, 0.8, lower.size)
        result = retarget.from_pose(q)
        gap = np.linalg.norm(kin.landmarks(result.angles) - kin.landmarks(q), axis=1)[present]
        assert gap.max() < 0.05e-3, gap.max()
        assert result.vector_error < 0.05e-3


@pytest.mark.parametrize("robot", ROBOTS)
def test_human_poses_land_within_the_limits_and_nearer_their_vectors(robot: str) -> None:
    human = hand_model("human23")
    retarget = Retargeter(RetargetConfig(robot=robot))
    spec = retarget.robot
    lower, upper = np.array(spec.lower), np.array(spec.upper)
    rng = np.random.default_rng(5)
    for _ in range(3):
        q = rng.uniform(human.lower, human.upper)
        target = retarget.scale * retarget.vectors("human23", q)[0]
        start = np.linalg.norm(retarget.vectors(robot, np.array(spec.default))[0] - target, axis=1).max()
        result = retarget.from_pose(q)
        assert np.all(result.angles >= lower) and np.all(result.angles <= upper)
        assert result.vector_error < start


def test_retargeting_is_deterministic_and_a_motion_warm_starts() -> None:
    human = hand_model("human23")
    rng = np.random.default_rng(2)
    frames = rng.uniform(np.array(human.lower) * 0.5, np.array(human.upper) * 0.5, (3, human.num_joints))
    a = Retargeter(RetargetConfig(robot="leap")).motion(frames)
    b = Retargeter(RetargetConfig(robot="leap")).motion(frames)
    np.testing.assert_array_equal(a, b)
    assert a.shape == (3, 16)
    one = Retargeter(RetargetConfig(robot="leap"))
    np.testing.assert_array_equal(one.from_pose(frames[1], start=a[0]).angles, a[1])


def test_the_missing_little_finger_is_left_out() -> None:
    pairs = Retargeter(RetargetConfig(robot="leap")).pairs
    assert all(i < 17 and j < 17 for i, j in pairs)
    assert len(Retargeter(RetargetConfig(robot="shadow")).pairs) > len(pairs)


def test_bad_settings_are_one_line() -> None:
    with pytest.raises(ConfigError, match="hand_model: 'allegro'"):
        RetargetConfig(robot="allegro")
    with pytest.raises(ConfigError, match="retarget.tip_weight: -1"):
        RetargetConfig(tip_weight=-1)
    with pytest.raises(ConfigError, match="retarget.scale: 0"):
        RetargetConfig(scale=0)
    with pytest.raises(ConfigError, match="nothing to match"):
        RetargetConfig(tip_weight=0, knuckle_weight=0, pinch_weight=0)
    with pytest.raises(ConfigError, match="retarget.max_evaluations"):
        RetargetConfig(max_evaluations=0)
    with pytest.raises(ConfigError, match="expected 23 finite numbers for hand model 'human23'"):
        Retargeter(RetargetConfig(robot="leap")).from_pose(np.zeros(16))
