"""Extraction onto the robot hands: landmarks fitted as human23, then each frame retargeted onto the
robot (`sila_core.extraction.pipeline.retargeted`), read out in the robot's alphabet."""

from __future__ import annotations

import json

import numpy as np
import pytest

from sila_core.extraction.fit_tree import CAMERA_TO_ROOT, fit_tree_series
from sila_core.extraction.mediapipe_hands import HandDetection
from sila_core.extraction.pipeline import ExtractionConfig, detection_angles, motion_from_detections, retargeted
from sila_core.model.hands import hand_model
from sila_core.model.kinematics import HandKinematics
from sila_core.model.retarget import RetargetConfig, Retargeter
from sila_core.motion import alphabet_human23 as h23

LETTERS = ("V", "L", "O")  # legible on both robots (their alphabets' verdicts)
FRAMES = 12  # frames per held letter


def _detection(q: np.ndarray) -> HandDetection:
    """Clean landmarks of human23 at q as MediaPipe reports a right hand facing the camera."""
    world = HandKinematics(hand="human23").landmarks(q) @ CAMERA_TO_ROOT
    world -= world.mean(axis=0)
    image = np.column_stack([2.0 * world[:, :2] + 0.5, np.zeros(21)])
    return HandDetection("Left", 1.0, True, image, world)


@pytest.mark.parametrize("robot", ["shadow", "leap"])
def test_a_robot_motion_is_the_human23_fit_retargeted_and_reads_its_letters(robot: str, tmp_path) -> None:  # noqa: ANN001
    assert retargeted(robot) and not retargeted("human23") and not retargeted("paper15")
    per_frame = [[_detection(h23.ALPHABET[c].angles)] for c in LETTERS for _ in range(FRAMES)]
    src = tmp_path / "clip.mp4"
    src.write_bytes(b"not read: sha256 only")
    result = motion_from_detections(src, per_frame, 25.0, ExtractionConfig(hand_model=robot, fps=25.0))
    m, spec = result.motion, hand_model(robot)
    assert m.hand_model == robot and result.raw_angles.shape == (len(per_frame), spec.num_joints)
    assert np.all(m.angles >= np.array(spec.lower) - 1e-9) and np.all(m.angles <= np.array(spec.upper) + 1e-9)
    # The raw angles are the human23 fit of the same landmarks, retargeted frame by frame.
    d = per_frame[0][0]
    xy = d.image_landmarks[None, :, :2] * np.array([d.image_aspect, 1.0])
    human = fit_tree_series("human23", d.world_landmarks[None], xy, True, ExtractionConfig().fit, sequential=False).angles
    expected = Retargeter(RetargetConfig(robot=robot, source="human23")).motion(human)[0]
    np.testing.assert_allclose(detection_angles(d, hand_model=robot), expected, atol=1e-9)
    # Read in the robot's own alphabet: the letters held, in order.
    readout = json.loads(m.metadata["readout"])
    assert readout["hand_model"] == robot
    assert "".join(h["nearest"] for h in readout["held_shapes"]) == "".join(LETTERS)


@pytest.mark.parametrize("robot", ["shadow", "leap"])
def test_a_real_photo_becomes_a_robot_motion_that_opens_to_the_robots_rest(robot: str, shared_data) -> None:  # noqa: ANN001
    from sila_core.extraction.pipeline import extract_images

    photo = shared_data / "images" / "asl_digits" / "Examples" / "example_3.JPG"
    result = extract_images(photo, ExtractionConfig(hand_model=robot))
    m, spec = result.motion, hand_model(robot)
    assert m.hand_model == robot and m.angles.shape[1] == spec.num_joints
    wrist = list(spec.wrist_joints)
    rest = np.array(spec.default)
    rest[wrist] = m.angles[len(m.angles) // 2, wrist]  # the shape's wrist, held from start to end
    np.testing.assert_allclose(m.angles[0], rest, atol=1e-9)
    assert json.loads(m.metadata["readout"])["hand_model"] == robot
