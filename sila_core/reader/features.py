"""Features of 21 hand landmarks (MediaPipe's layout) for the letter reader.

Landmarks: 0 wrist; thumb 1 CMC, 2 MCP, 3 IP, 4 tip; index 5-8; middle 9-12; ring 13-16;
pinky 17-20. Points are in the viewer's frame: x right, y down, z away from the viewer (as
MediaPipe's world landmarks), in any unit.

- Handshape (`handshape`): invariant to scale, to the hand's rotation and to mirroring, in the
  spirit of Shin et al. (Sensors 2021): all 210 distances between landmarks divided by the palm's
  length (wrist to middle knuckle), the 15 bending angles along the five chains, and the 4 angles
  between neighbouring fingers' proximal bones (spread). Mirror invariance means a left hand, or
  a handedness label MediaPipe got wrong, reads as the same shape.
- Orientation (`orientation`), kept apart: where the hand points and faces relative to the viewer,
  for letters that are one handshape in two orientations (G/Q, H/U, K/P). The directions of the
  palm (wrist to middle knuckle) and of the index (knuckle to tip), as unit vectors in the
  viewer's frame, with x taken as |x| so that a left and a right hand pointing sideways agree.

`FEATURE_SETS` names what a reader was trained on: "3d" on one set of 3D points, "2d" on x, y
alone (all that SigNN's landmarks have), "3d+world" on MediaPipe's image landmarks (x, y and its
relative depth) and its world landmarks (metres), each set's handshape features side by side, the
orientation from the image landmarks. A model hand has one set of 3D points, given for both.
All are functions of the landmarks alone, so any hand that can produce them (real, or a model's
forward kinematics) is read the same way.
"""

from __future__ import annotations

import numpy as np

NUM_LANDMARKS = 21
WRIST, MIDDLE_MCP = 0, 9
CHAINS: tuple[tuple[int, ...], ...] = (
    (0, 1, 2, 3, 4), (0, 5, 6, 7, 8), (0, 9, 10, 11, 12), (0, 13, 14, 15, 16), (0, 17, 18, 19, 20),
)
BONES: tuple[tuple[int, int], ...] = tuple((c[k], c[k + 1]) for c in CHAINS for k in range(4))
PAIRS: tuple[tuple[int, int], ...] = tuple((i, j) for i in range(NUM_LANDMARKS) for j in range(i + 1, NUM_LANDMARKS))
# Bones whose neighbours' angle is the spread: thumb-index metacarpals, then proximal phalanges.
SPREAD: tuple[tuple[tuple[int, int], tuple[int, int]], ...] = (
    ((1, 2), (5, 6)), ((5, 6), (9, 10)), ((9, 10), (13, 14)), ((13, 14), (17, 18)),
)
FEATURE_SETS = ("3d", "2d", "3d+world")
_EPS = 1e-9


def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.maximum(np.linalg.norm(v, axis=-1, keepdims=True), _EPS)


def _angle(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Unsigned angle (rad) between vectors a and b (..., d)."""
    a, b = _unit(a), _unit(b)
    return np.arccos(np.clip(np.sum(a * b, axis=-1), -1.0, 1.0))


def points(landmarks: np.ndarray, feature_set: str) -> np.ndarray:
    """The coordinates a feature set uses: (..., 21, 3) or (..., 21, 2)."""
    p = np.asarray(landmarks, dtype=np.float64)
    if p.shape[-2] != NUM_LANDMARKS or p.shape[-1] not in (2, 3):
        raise ValueError(f"landmarks have shape {p.shape}, expected (..., {NUM_LANDMARKS}, 2 or 3)")
    if feature_set == "2d":
        return p[..., :2]
    if feature_set in ("3d", "3d+world"):
        if p.shape[-1] != 3:
            raise ValueError("the 3d features need x, y and z")
        return p
    raise ValueError(f"feature set {feature_set!r}, expected one of {', '.join(FEATURE_SETS)}")


def handshape(p: np.ndarray) -> np.ndarray:
    """(..., 229) scale-, rotation- and mirror-invariant features of (..., 21, d) points."""
    i, j = np.array(PAIRS).T
    scale = np.linalg.norm(p[..., MIDDLE_MCP, :] - p[..., WRIST, :], axis=-1)[..., None]
    dist = np.linalg.norm(p[..., j, :] - p[..., i, :], axis=-1) / np.maximum(scale, _EPS)
    bends = [_angle(p[..., c[k + 1], :] - p[..., c[k], :], p[..., c[k + 2], :] - p[..., c[k + 1], :])
             for c in CHAINS for k in range(3)]
    spread = [_angle(p[..., b, :] - p[..., a, :], p[..., d, :] - p[..., c, :]) for (a, b), (c, d) in SPREAD]
    return np.concatenate([dist, np.stack(bends + spread, axis=-1)], axis=-1)


def orientation(p: np.ndarray) -> np.ndarray:
    """(..., 2d) directions of the palm and the index in the viewer's frame, x as |x|."""
    palm = _unit(p[..., MIDDLE_MCP, :] - p[..., WRIST, :])
    index = _unit(p[..., 8, :] - p[..., 5, :])
    out = np.concatenate([palm, index], axis=-1)
    d = p.shape[-1]
    out[..., 0] = np.abs(out[..., 0])
    out[..., d] = np.abs(out[..., d])
    return out


def feature_names(feature_set: str, with_orientation: bool) -> list[str]:
    axes = "xy" if feature_set == "2d" else "xyz"
    names = [f"d{i}-{j}" for i, j in PAIRS]
    names += [f"bend{c[k + 1]}" for c in CHAINS for k in range(3)]
    names += [f"spread{a}-{c}" for (a, _), (c, _) in SPREAD]
    if feature_set == "3d+world":
        names += [f"world_{n}" for n in names]
    if with_orientation:
        names += [f"palm_{a}" for a in axes] + [f"index_{a}" for a in axes]
    return names


def features(landmarks: np.ndarray, feature_set: str = "3d", with_orientation: bool = True,
             world: np.ndarray | None = None) -> np.ndarray:
    """(..., F) features of (..., 21, 2|3) landmarks; F = len(feature_names(...)).

    world: MediaPipe's world landmarks for "3d+world" (None: `landmarks` again, as for a model hand).
    """
    p = points(landmarks, feature_set)
    parts = [handshape(p)]
    if feature_set == "3d+world":
        parts.append(handshape(points(p if world is None else world, "3d")))
    if with_orientation:
        parts.append(orientation(p))
    return np.concatenate(parts, axis=-1)
