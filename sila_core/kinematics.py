"""Forward kinematics of the hand URDF in numpy: kinematics only, no dynamics.

Used for the reference motion's own link poses and fingertip positions, which the reward
compares with the simulated hand. Parsed from the same URDF the simulator loads.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from sila_core.hand_model import JOINT_NAMES, SEGMENT_LINKS, TIP_LINKS, URDF_PATH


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


@dataclass(frozen=True)
class LinkPoses:
    """Poses in the palm frame. positions (N, 3) metres; quaternions (N, 4) xyzw."""

    names: tuple[str, ...]
    positions: np.ndarray
    quaternions: np.ndarray

    def position(self, name: str) -> np.ndarray:
        return self.positions[self.names.index(name)]


class HandKinematics:
    """Forward kinematics for the SiLa hand URDF (a tree of revolute and fixed joints)."""

    def __init__(self, urdf_path: Path = URDF_PATH) -> None:
        root = ET.parse(urdf_path).getroot()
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
            specs.append(
                _JointSpec(
                    name=j.get("name", ""),
                    parent=j.find("parent").get("link"),  # type: ignore[union-attr]
                    child=j.find("child").get("link"),  # type: ignore[union-attr]
                    rotation=_rpy_matrix(*rpy),
                    translation=xyz,
                    axis=axis,
                )
            )
        # URDF order is parent before child for this model; keep it (topological).
        self._specs = specs
        revolute = [s.name for s in specs if s.axis is not None]
        if tuple(revolute) != JOINT_NAMES:
            raise ValueError(f"{urdf_path}: revolute joints {revolute} do not match {JOINT_NAMES}")
        self._angle_index = {name: i for i, name in enumerate(JOINT_NAMES)}
        self.link_names: tuple[str, ...] = SEGMENT_LINKS + TIP_LINKS

    def forward(self, angles: np.ndarray) -> LinkPoses:
        """Link frames (URDF link origins) in the palm frame for 15 joint angles."""
        rot = {"palm": np.eye(3)}
        pos = {"palm": np.zeros(3)}
        for s in self._specs:
            r = rot[s.parent] @ s.rotation
            p = pos[s.parent] + rot[s.parent] @ s.translation
            if s.axis is not None:
                r = r @ _axis_angle_matrix(s.axis, float(angles[self._angle_index[s.name]]))
            rot[s.child], pos[s.child] = r, p
        names = self.link_names
        return LinkPoses(
            names=names,
            positions=np.array([pos[n] for n in names]),
            quaternions=np.array([matrix_to_quat_xyzw(rot[n]) for n in names]),
        )

    def fingertips(self, angles: np.ndarray) -> np.ndarray:
        """(5, 3) fingertip positions in the palm frame."""
        return self.forward(angles).positions[len(SEGMENT_LINKS) :]


class FastHandKinematics:
    """Vectorised forward kinematics for this hand's structure, for the per-step hot path.

    Each finger is a fixed base frame followed by three revolute joints that share one axis
    (local x) and whose origins are pure translations along the parent's z, then a fixed tip.
    Then link k's rotation is R_base * Rx(theta_1 + ... + theta_k), which needs one cos/sin
    per joint instead of a matrix chain. The constructor checks the URDF has this structure;
    `HandKinematics.forward` is the general reference implementation it is tested against.
    """

    def __init__(self, urdf_path: Path = URDF_PATH) -> None:
        generic = HandKinematics(urdf_path)
        specs = {s.child: s for s in generic._specs}
        fingers = [n.split("_")[0] for n in TIP_LINKS]
        base_r, base_t, lengths = [], [], []
        for f in fingers:
            chain = [specs[f"{f}_{seg}"] for seg in ("proximal", "middle", "distal")] + [specs[f"{f}_tip"]]
            for s in chain[:3]:
                if s.axis is None or not np.allclose(s.axis, [1.0, 0.0, 0.0]):
                    raise ValueError(f"{urdf_path}: joint {s.name} is not a revolute joint about x")
            for s in chain[1:]:
                if not (np.allclose(s.rotation, np.eye(3)) and np.allclose(s.translation[:2], 0.0)):
                    raise ValueError(f"{urdf_path}: joint {s.name} origin is not a translation along z")
            base_r.append(chain[0].rotation)
            base_t.append(chain[0].translation)
            lengths.append([chain[k].translation[2] for k in (1, 2, 3)])
        self.base_rotation = np.array(base_r)  # (5, 3, 3)
        self.base_translation = np.array(base_t)  # (5, 3)
        self.lengths = np.array(lengths)  # (5, 3): segment k's length, joint k to joint k+1 (or tip)
        qb = np.array([matrix_to_quat_xyzw(r) for r in base_r])  # xyzw
        self._qb = qb
        # q_base (x) q_x(phi) = cos(phi/2) q_base + sin(phi/2) (q_base (x) [1,0,0,0]_xyzw)
        x, y, z, w = qb.T
        self._qbi = np.column_stack([w, z, -y, -x])
        # Columns 1 and 2 of R_base: Rx(phi) (0,0,L) = (0, -L sin phi, L cos phi) in the base frame.
        self._col_y = self.base_rotation[:, :, 1]  # (5, 3)
        self._col_z = self.base_rotation[:, :, 2]
        # Broadcast-ready copies for (B, 5, 3 segments, 3 xyz) arithmetic.
        self._col_y3 = self._col_y[None, :, None, :]
        self._col_z3 = self._col_z[None, :, None, :]
        self._len3 = self.lengths[None, :, :, None]
        self._base_t3 = self.base_translation[None, :, None, :]
        self._qb3 = qb[None, :, None, :]
        self._qbi3 = self._qbi[None, :, None, :]

    def forward_batch(self, angles: np.ndarray, quaternions: bool = True) -> tuple[np.ndarray, np.ndarray | None]:
        """For angles (B, 15): positions (B, 20, 3) of the 15 segment links then the 5 tips,
        and the 15 segment quaternions (B, 15, 4) xyzw (None when not asked for)."""
        b = angles.shape[0]
        cum = np.cumsum(angles.reshape(b, 5, 3), axis=2)  # (B, 5, 3) cumulative flexion
        c, s = np.cos(cum), np.sin(cum)
        # Segment k's offset in the palm frame: L_k (cos(phi_k) col_z - sin(phi_k) col_y).
        off = self._len3 * (c[..., None] * self._col_z3 - s[..., None] * self._col_y3)  # (B, 5, 3, 3)
        positions = np.empty((b, 5, 4, 3))
        positions[:, :, 0] = self.base_translation
        np.cumsum(off, axis=2, out=positions[:, :, 1:])
        positions[:, :, 1:] += self._base_t3
        # Reorder to 15 segment links (joint order), then 5 tips.
        positions = np.concatenate([positions[:, :, :3].reshape(b, 15, 3), positions[:, :, 3]], axis=1)
        if not quaternions:
            return positions, None
        ch, sh = np.cos(0.5 * cum), np.sin(0.5 * cum)
        quats = (ch[..., None] * self._qb3 + sh[..., None] * self._qbi3).reshape(b, 15, 4)
        quats *= np.where(quats[..., 3:4] < 0, -1.0, 1.0)  # w >= 0, as HandKinematics does
        return positions, quats

    def forward(self, angles: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Positions (20, 3) of the 15 segment links then 5 tips, and the 15 segment quaternions (15, 4) xyzw."""
        pos, quat = self.forward_batch(np.asarray(angles, dtype=np.float64)[None])
        assert quat is not None
        return pos[0], quat[0]

    def fingertips(self, angles: np.ndarray) -> np.ndarray:
        return self.forward_batch(np.asarray(angles, dtype=np.float64)[None], quaternions=False)[0][0, 15:]
