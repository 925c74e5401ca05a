"""A model hand's landmarks as a viewer sees them: what the letter reader reads of a simulated hand.

`viewer_landmarks(angles)` takes joint angles through the hand's forward kinematics to the 21
landmarks of MediaPipe's layout (`sila_core.extraction.angles.skeleton_from_angles` for the SiLa
hand), then turns them into the viewer's frame (x right, y down, z away from the viewer) of a
signer who faces the camera and holds the hand up, palm to the viewer, as fingerspelling is
shown: the palm's length (wrist to middle knuckle) points up and the palm's normal towards the
viewer, both measured on the hand itself in its open pose. A hand with a fixed palm, like SiLa's,
is always seen so; a hand that turns its wrist would give the reader its own orientation (pass
`skeleton` and leave `to_viewer` as the identity).

Any hand model that can produce the 21 landmarks works: `skeleton` is a function from (N, J)
angles to (N, 21, 3) points in the hand's own frame. `hand_viewer_landmarks(angles, hand)` does it
for SiLa's hand models by name: `paper15` as above; a hand with a wrist and forearm (`human23`) by
its own forward kinematics (`HandKinematics.landmarks`), its root frame turned to the viewer's
(its camera is on -y, the fingers up +z, the thumb on +x) and nothing else, so its wrist and forearm
give the reader the orientation they make.
"""

from __future__ import annotations

from collections.abc import Callable
from functools import cache

import numpy as np

from sila_core.extraction.angles import palm_frame, skeleton_from_angles
from sila_core.model.kinematics import HandKinematics

Skeleton = Callable[[np.ndarray], np.ndarray]
UP = np.array([0.0, -1.0, 0.0])  # y is down in the viewer's frame
TOWARDS_VIEWER = np.array([0.0, 0.0, -1.0])  # z is away from the viewer


def viewer_rotation(open_hand: np.ndarray) -> np.ndarray:
    """The rotation (3, 3) that takes a hand's open-pose landmarks (21, 3), in its own frame,
    to a palm held up facing the viewer."""
    u, l_axis, n = palm_frame(open_hand)
    source = np.stack([u, l_axis, n])  # rows: the hand's palm axes in its own frame
    target = np.stack([UP, np.cross(UP, TOWARDS_VIEWER), TOWARDS_VIEWER])
    return target.T @ source


@cache
def _sila_rotation() -> np.ndarray:
    return viewer_rotation(skeleton_from_angles(np.zeros(15)))


def viewer_landmarks(angles: np.ndarray, skeleton: Skeleton = skeleton_from_angles,
                     rotation: np.ndarray | None = None) -> np.ndarray:
    """(N, 21, 3) landmarks in the viewer's frame (metres) of (N, J) or (J,) joint angles."""
    a = np.atleast_2d(np.asarray(angles, dtype=np.float64))
    points = np.asarray(skeleton(a)).reshape(a.shape[0], 21, 3)
    if rotation is None:
        rotation = _sila_rotation() if skeleton is skeleton_from_angles else viewer_rotation(
            np.asarray(skeleton(np.zeros((1, a.shape[1])))).reshape(21, 3))
    wrist = points[:, :1, :]
    return (points - wrist) @ rotation.T


# A forearm hand's root frame (camera on -y, fingers up +z, thumb +x) to the viewer's: x stays,
# the viewer's y (down) is -z, and the viewer's z (away) is +y.
ROOT_TO_VIEWER = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]])


@cache
def _kinematics(hand: str) -> HandKinematics:
    return HandKinematics(hand=hand)


def hand_viewer_landmarks(angles: np.ndarray, hand: str = "paper15") -> np.ndarray:
    """(N, 21, 3) viewer-frame landmarks of a SiLa hand model's (N, J) or (J,) angles."""
    if hand == "paper15":
        return viewer_landmarks(angles)
    kin = _kinematics(hand)
    a = np.atleast_2d(np.asarray(angles, dtype=np.float64))
    points = np.array([kin.landmarks(q) for q in a])
    return (points - points[:, :1, :]) @ ROOT_TO_VIEWER.T
