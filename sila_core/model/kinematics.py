"""Forward kinematics of the hand URDF in numpy: kinematics only, no dynamics.

Used for the reference motion's own link poses and fingertip positions, which the reward
compares with the simulated hand. Parsed from the same URDF the simulator loads.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from sila_core.model.hand import TIP_LINKS
from sila_core.model.hands import DEFAULT_HAND_MODEL, hand_model, urdf_path


def _rpy_matrix(r: float, p: float, y: float) -> np.ndarray:
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    return np.array(
        [
            [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr],
        ]
    )


def _axis_angle_matrix(axis: np.ndarray, angle: float) -> np.ndarray:
    x, y, z = axis
    c, s = np.cos(angle), np.sin(angle)
    C = 1 - c
    return np.array(
        [
            [c + x * x * C, x * y * C - z * s, x * z * C + y * s],
            [y * x * C + z * s, c + y * y * C, y * z * C - x * s],
            [z * x * C - y * s, z * y * C + x * s, c + z * z * C],
        ]
    )


def matrix_to_quat_xyzw(m: np.ndarray) -> np.ndarray:
    """Rotation matrix to a unit quaternion (x, y, z, w), w >= 0 (PyBullet's order)."""
    tr = m[0, 0] + m[1, 1] + m[2, 2]
    if tr > 0:
        s = np.sqrt(tr + 1.0) * 2
        q = [(m[2, 1] - m[1, 2]) / s, (m[0, 2] - m[2, 0]) / s, (m[1, 0] - m[0, 1]) / s, 0.25 * s]
    elif m[0, 0] > m[1, 1] and m[0, 0] > m[2, 2]:
        s = np.sqrt(1.0 + m[0, 0] - m[1, 1] - m[2, 2]) * 2
        q = [0.25 * s, (m[0, 1] + m[1, 0]) / s, (m[0, 2] + m[2, 0]) / s, (m[2, 1] - m[1, 2]) / s]
    elif m[1, 1] > m[2, 2]:
        s = np.sqrt(1.0 + m[1, 1] - m[0, 0] - m[2, 2]) * 2
        q = [(m[0, 1] + m[1, 0]) / s, 0.25 * s, (m[1, 2] + m[2, 1]) / s, (m[0, 2] - m[2, 0]) / s]
    else:
        s = np.sqrt(1.0 + m[2, 2] - m[0, 0] - m[1, 1]) * 2
        q = [(m[0, 2] + m[2, 0]) / s, (m[1, 2] + m[2, 1]) / s, 0.25 * s, (m[1, 0] - m[0, 1]) / s]
    q = np.asarray(q)
    q /= np.linalg.norm(q)
    return q if q[3] >= 0 else -q


@dataclass(frozen=True)
class _JointSpec:
    name: str
    parent: str
    child: str
    rotation: np.ndarray  # fixed origin rotation
    translation: np.ndarray
    axis: np.ndarray | None  # None for fixed joints
    mimic: tuple[str, float] | None = None  # a coupled joint: (master, multiplier), from <mimic>


@dataclass(frozen=True)
class LinkPoses:
    """Poses in the palm frame. positions (N, 3) metres; quaternions (N, 4) xyzw."""

    names: tuple[str, ...]
    positions: np.ndarray
    quaternions: np.ndarray

    def position(self, name: str) -> np.ndarray:
        return self.positions[self.names.index(name)]


class HandKinematics:
    """Forward kinematics of a hand model's URDF (a tree of revolute and fixed joints), in its
    root link's frame: the palm on `paper15`, the elbow on hands with a wrist and forearm."""

    def __init__(self, urdf: Path | None = None, hand: str = DEFAULT_HAND_MODEL) -> None:
        spec = hand_model(hand)
        urdf = urdf_path(hand) if urdf is None else urdf
        root = ET.parse(urdf).getroot()
        specs: list[_JointSpec] = []
        for j in root.findall("joint"):
            origin = j.find("origin")
            xyz = np.array([float(v) for v in origin.get("xyz", "0 0 0").split()]) if origin is not None else np.zeros(3)
            rpy = [float(v) for v in origin.get("rpy", "0 0 0").split()] if origin is not None else [0.0] * 3
            axis_el = j.find("axis")
            axis = None
            if j.get("type") == "revolute":
                axis = np.array([float(v) for v in (axis_el.get("xyz") if axis_el is not None else "1 0 0").split()])
                axis /= np.linalg.norm(axis)
            mimic_el = j.find("mimic")
            mimic = None if mimic_el is None else (mimic_el.get("joint", ""), float(mimic_el.get("multiplier", "1")))
            specs.append(
                _JointSpec(
                    name=j.get("name", ""),
                    parent=j.find("parent").get("link"),  # type: ignore[union-attr]
                    child=j.find("child").get("link"),  # type: ignore[union-attr]
                    rotation=_rpy_matrix(*rpy),
                    translation=xyz,
                    axis=axis,
                    mimic=mimic,
                )
            )
        # URDF order is parent before child for this model; keep it (topological).
        self._specs = specs
        revolute = [s.name for s in specs if s.axis is not None and s.mimic is None]
        if tuple(revolute) != spec.joint_names:
            raise ValueError(f"{urdf}: revolute joints {revolute} do not match {spec.joint_names}")
        self.hand = spec
        self._root = spec.root
        self._angle_index = {name: i for i, name in enumerate(spec.joint_names)}
        # A coupled joint's angle: its multiplier times its master's (in the joint vector).
        self._mimic = {s.name: (self._angle_index[s.mimic[0]], s.mimic[1]) for s in specs if s.mimic is not None}
        self.link_names: tuple[str, ...] = spec.segment_links + spec.tip_links
        self._landmark_links = [link for link, _ in spec.landmarks]
        self._landmark_offsets = np.array([offset for _, offset in spec.landmarks], dtype=np.float64)

    def _frames(self, angles: np.ndarray) -> tuple[dict[str, np.ndarray], dict[str, np.ndarray]]:
        rot = {self._root: np.eye(3)}
        pos = {self._root: np.zeros(3)}
        for s in self._specs:
            r = rot[s.parent] @ s.rotation
            p = pos[s.parent] + rot[s.parent] @ s.translation
            if s.axis is not None:
                if s.mimic is None:
                    angle = float(angles[self._angle_index[s.name]])
                else:
                    master, ratio = self._mimic[s.name]
                    angle = float(angles[master]) * ratio
                r = r @ _axis_angle_matrix(s.axis, angle)
            rot[s.child], pos[s.child] = r, p
        return rot, pos

    def forward(self, angles: np.ndarray) -> LinkPoses:
        """Link frames (URDF link origins) in the root frame for the hand's joint angles."""
        rot, pos = self._frames(angles)
        names = self.link_names
        return LinkPoses(
            names=names,
            positions=np.array([pos[n] for n in names]),
            quaternions=np.array([matrix_to_quat_xyzw(rot[n]) for n in names]),
        )

    def frame(self, angles: np.ndarray, link: str) -> tuple[np.ndarray, np.ndarray]:
        """One link's frame in the root frame: its rotation (3, 3) and origin (3,), e.g. the palm's
        on a hand with a wrist (the hand's own frame, whatever the wrist and forearm do)."""
        rot, pos = self._frames(angles)
        return rot[link], pos[link]

    def fingertips(self, angles: np.ndarray) -> np.ndarray:
        """(5, 3) fingertip positions in the root frame."""
        return self.forward(angles).positions[-5:]

    def fingertips_in(self, angles: np.ndarray, link: str) -> tuple[np.ndarray, np.ndarray]:
        """(5, 3) fingertip positions in `link`'s frame and (3, 3) that link's rotation in the root
        frame, from one pass of the kinematics: in the palm's, the handshape whatever the wrist does."""
        rot, pos = self._frames(angles)
        return (np.array([pos[n] for n in self.link_names[-5:]]) - pos[link]) @ rot[link], rot[link]

    def landmarks(self, angles: np.ndarray) -> np.ndarray:
        """(21, 3) MediaPipe Hands' landmarks (metres, root frame) of the hand at these angles."""
        rot, pos = self._frames(angles)
        return np.array([pos[link] + rot[link] @ off for link, off in zip(self._landmark_links,
                                                                         self._landmark_offsets, strict=True)])


class FingerChains:
    """This hand's fingers as planar chains: the constants of the env's compiled step kernel.

    Each finger is a fixed base frame followed by three revolute joints that share one axis
    (local x) and whose origins are pure translations along the parent's z, then a fixed tip.
    Then link k's rotation is R_base * Rx(theta_1 + ... + theta_k), which needs one cos/sin
    per joint instead of a matrix chain (see sila_core.env.step_kernel). The constructor checks
    the URDF has this structure; `HandKinematics.forward` is the general reference the kernel
    is tested against.
    """

    def __init__(self, urdf_path: Path | None = None, hand: str = DEFAULT_HAND_MODEL) -> None:
        generic = HandKinematics(urdf_path, hand=hand)
        specs = {s.child: s for s in generic._specs}
        fingers = [n.split("_")[0] for n in TIP_LINKS]
        if generic.hand.joint_names != tuple(f"{f}_{k}" for f in fingers for k in ("mcp", "pip", "dip")):
            raise ValueError(f"hand {hand}: its joints are not five fingers' three flexion joints")
        base_r, base_t, lengths = [], [], []
        for f in fingers:
            chain = [specs[f"{f}_{seg}"] for seg in ("proximal", "middle", "distal")] + [specs[f"{f}_tip"]]
            for s in chain[:3]:
                if s.axis is None or not np.allclose(s.axis, [1.0, 0.0, 0.0]):
                    raise ValueError(f"{urdf_path}: joint {s.name} is not a revolute joint about x")
            if chain[0].parent != generic._root:
                raise ValueError(f"{urdf_path}: finger {f} does not hang from the root link")
            for s in chain[1:]:
                if not (np.allclose(s.rotation, np.eye(3)) and np.allclose(s.translation[:2], 0.0)):
                    raise ValueError(f"{urdf_path}: joint {s.name} origin is not a translation along z")
            base_r.append(chain[0].rotation)
            base_t.append(chain[0].translation)
            lengths.append([chain[k].translation[2] for k in (1, 2, 3)])
        base_rotation = np.array(base_r)  # (5, 3, 3)
        self.base_translation = np.array(base_t)  # (5, 3)
        self.lengths = np.array(lengths)  # (5, 3): segment k's length, joint k to joint k+1 (or tip)
        # Columns 1 and 2 of R_base: Rx(phi) (0,0,L) = (0, -L sin phi, L cos phi) in the base frame.
        self.col_y = np.ascontiguousarray(base_rotation[:, :, 1])  # (5, 3)
        self.col_z = np.ascontiguousarray(base_rotation[:, :, 2])
        self.base_quat = np.array([matrix_to_quat_xyzw(r) for r in base_r])  # (5, 4) xyzw
        # q_base (x) q_x(phi) = cos(phi/2) q_base + sin(phi/2) (q_base (x) [1,0,0,0]_xyzw)
        x, y, z, w = self.base_quat.T
        self.base_quat_times_x = np.column_stack([w, z, -y, -x])
