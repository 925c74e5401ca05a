"""Retargeting a pose onto another hand (a robot's), in the manner of dex-retargeting's vector
optimiser: the robot's joint angles whose fingertip and knuckle vectors, through the robot's own
forward kinematics, best match the source hand's, scaled for the two hands' sizes, within the
robot's joint limits (scipy's bounded least squares).

The vectors, each in its hand's palm frame (SiLa's: fingers +z, palm -y, thumb +x): wrist -> each
fingertip, wrist -> each finger's PIP and DIP (the thumb's MCP and IP), and the thumb's tip -> each other fingertip (the
pinches); fingers the robot lacks (`HandSpec.absent_fingers`) are left out. On a hand with a wrist,
the palm's rotation against its root is matched too (`orientation_weight`). A small pull toward
the start pose (`regularization`) settles joints the vectors leave free.

Contacts and self-penetration are not kept here: `sila_core.sim.contact.ContactModel(robot).project`
takes a result to the nearest pose without overlap.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import least_squares

from sila_core.errors import ConfigError
from sila_core.model.hands import check_hand_model, hand_model
from sila_core.model.kinematics import HandKinematics
from sila_core.model.spec import FINGERS, LANDMARK_NAMES

WRIST = 0
TIPS = {f: LANDMARK_NAMES.index(f"{f}_tip") for f in FINGERS}
# Each finger's two middle landmarks (the thumb's MCP and IP, a finger's PIP and DIP).
KNUCKLES = {f: (LANDMARK_NAMES.index(f"{f}_mcp") + 1, LANDMARK_NAMES.index(f"{f}_mcp") + 2) if f != "thumb" else
            (LANDMARK_NAMES.index("thumb_mcp"), LANDMARK_NAMES.index("thumb_ip")) for f in FINGERS}
ORIENTATION_LENGTH_M = 0.05  # the palm rotation's residual in metres: its matrix difference x this


def _weight(name: str, v: object) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not np.isfinite(v) or v < 0:
        raise ConfigError(f"retarget.{name}: {v!r}, expected a finite number >= 0")
    return float(v)


@dataclass(frozen=True)
class RetargetConfig:
    """robot: the hand the angles are for; source: the hand the poses come from (`human23`, a
    human's range). scale: the robot's size over the source's (None: the ratio of their wrist to
    middle fingertip distances at the default pose)."""

    robot: str = "shadow"
    source: str = "human23"
    scale: float | None = None
    tip_weight: float = 1.0
    knuckle_weight: float = 0.5
    pinch_weight: float = 0.5
    orientation_weight: float = 0.5
    regularization: float = 1e-5  # per joint, in rad^-2 against the vectors' m^-2
    max_evaluations: int = 400

    def __post_init__(self) -> None:
        check_hand_model(self.robot)
        check_hand_model(self.source)
        for name in ("tip_weight", "knuckle_weight", "pinch_weight", "orientation_weight", "regularization"):
            _weight(name, getattr(self, name))
        if self.tip_weight + self.knuckle_weight + self.pinch_weight <= 0:
            raise ConfigError("retarget: tip_weight, knuckle_weight and pinch_weight are all 0: nothing to match")
        if self.scale is not None and (_weight("scale", self.scale) <= 0):
            raise ConfigError(f"retarget.scale: {self.scale!r}, expected a number > 0 or None")
        if isinstance(self.max_evaluations, bool) or not isinstance(self.max_evaluations, int) or self.max_evaluations < 1:
            raise ConfigError(f"retarget.max_evaluations: {self.max_evaluations!r}, expected an integer >= 1")


@dataclass(frozen=True)
class Retargeted:
    angles: np.ndarray  # (n,) the robot's joint vector, within its limits
    vector_error: float  # m: the largest distance of a robot vector from its scaled target
    evaluations: int


class Retargeter:
    """The vectors of both hands and the fit of the robot's to the source's."""

    def __init__(self, config: RetargetConfig | None = None) -> None:
        self.config = cfg = config or RetargetConfig()
        self.robot, self.source = hand_model(cfg.robot), hand_model(cfg.source)
        self._robot_kin, self._source_kin = HandKinematics(hand=cfg.robot), HandKinematics(hand=cfg.source)
        self.lower, self.upper = np.array(self.robot.lower), np.array(self.robot.upper)
        present = [f for f in FINGERS if f not in self.robot.absent_fingers and f not in self.source.absent_fingers]
        pairs: list[tuple[int, int, float]] = []
        pairs += [(WRIST, TIPS[f], cfg.tip_weight) for f in present]
        pairs += [(WRIST, k, cfg.knuckle_weight) for f in present for k in KNUCKLES[f]]
        pairs += [(TIPS["thumb"], TIPS[f], cfg.pinch_weight) for f in present if f != "thumb"]
        pairs = [p for p in pairs if p[2] > 0]
        self.pairs = tuple((a, b) for a, b, _ in pairs)
        self._origin = np.array([a for a, _, _ in pairs])
        self._target = np.array([b for _, b, _ in pairs])
        self._sqrt_w = np.sqrt(np.array([w for _, _, w in pairs]))[:, None]
        self._has_palm = {h.name: "palm" in h.links_by_name for h in (self.robot, self.source)}
        if cfg.scale is None:
            self.scale = self._size(self._robot_kin, self.robot.default) / self._size(self._source_kin, self.source.default)
        else:
            self.scale = float(cfg.scale)

    @staticmethod
    def _size(kin: HandKinematics, q: tuple[float, ...]) -> float:
        marks = kin.landmarks(np.array(q))
        return float(np.linalg.norm(marks[TIPS["middle"]] - marks[WRIST]))

    def vectors(self, hand: str, angles: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(V, 3) vectors of `self.pairs` in the hand's palm frame and the palm's rotation in its root
        frame, for `hand` (the robot or the source) at these angles."""
        kin = self._robot_kin if hand == self.robot.name else self._source_kin
        q = np.asarray(angles, dtype=np.float64)
        marks = kin.landmarks(q)
        palm = kin.frame(q, "palm")[0] if self._has_palm[hand] else np.eye(3)
        return (marks[self._target] - marks[self._origin]) @ palm, palm

    def fit(self, vectors: np.ndarray, palm: np.ndarray | None = None, start: np.ndarray | None = None) -> Retargeted:
        """The robot's angles whose vectors are nearest `vectors` (already scaled, robot's palm
        frame), and its palm's rotation nearest `palm` where given; from `start` (the robot's
        default pose unless given), which the regularisation pulls toward."""
        cfg = self.config
        target = np.asarray(vectors, dtype=np.float64)
        if target.shape != (len(self.pairs), 3) or not np.all(np.isfinite(target)):
            raise ConfigError(f"vectors: expected ({len(self.pairs)}, 3) finite numbers, got shape {target.shape}")
        q0 = np.array(self.robot.default) if start is None else np.asarray(start, dtype=np.float64)
        if q0.shape != self.lower.shape or not np.all(np.isfinite(q0)):
            raise ConfigError(f"start: expected {self.lower.size} finite angles, got shape {q0.shape}")
        q0 = np.clip(q0, self.lower, self.upper)
        w_reg = np.sqrt(cfg.regularization) * ORIENTATION_LENGTH_M

        def residual(q: np.ndarray) -> np.ndarray:
            return np.concatenate([self._misses(q, target, palm), w_reg * (q - q0)])

        result = least_squares(residual, q0, bounds=(self.lower, self.upper), method="trf", x_scale=1.0,
                               max_nfev=cfg.max_evaluations, xtol=1e-10, ftol=1e-12, gtol=1e-10)
        q = np.clip(result.x, self.lower, self.upper)
        error = float(np.linalg.norm(self.vectors(self.robot.name, q)[0] - target, axis=1).max())
        return Retargeted(q, error, int(result.nfev))

    def _misses(self, q: np.ndarray, target: np.ndarray, palm: np.ndarray | None) -> np.ndarray:
        """The fit's residuals at robot angles q, without the pull toward the start: the weighted
        vector misses and, where `palm` is given, the palm rotation's (in metres)."""
        v, r = self.vectors(self.robot.name, q)
        parts = [(self._sqrt_w * (v - target)).ravel()]
        if palm is not None and self.config.orientation_weight:
            parts.append(np.sqrt(self.config.orientation_weight) * ORIENTATION_LENGTH_M * (r - palm).ravel())
        return np.concatenate(parts)

    def cost(self, source_angles: np.ndarray, angles: np.ndarray) -> float:
        """How far robot `angles` are from retargeting the source pose: the fit's objective
        without its pull toward the start (m^2)."""
        v, palm = self.vectors(self.source.name, np.asarray(source_angles, dtype=np.float64))
        misses = self._misses(np.asarray(angles, dtype=np.float64), self.scale * v,
                              palm if self._has_palm[self.robot.name] else None)
        return float(np.sum(misses**2))

    def from_pose(self, angles: np.ndarray, start: np.ndarray | None = None) -> Retargeted:
        """The robot's angles for a pose of the source hand (its joint vector)."""
        q = np.asarray(angles, dtype=np.float64)
        if q.shape != (self.source.num_joints,) or not np.all(np.isfinite(q)):
            raise ConfigError(f"angles: expected {self.source.num_joints} finite numbers for hand model "
                              f"{self.source.name!r}, got shape {q.shape}")
        v, palm = self.vectors(self.source.name, q)
        return self.fit(self.scale * v, palm if self._has_palm[self.robot.name] else None, start)

    def motion(self, angles: np.ndarray) -> np.ndarray:
        """(T, n_robot) angles for a (T, n_source) motion, each frame started from the last one's."""
        frames = np.asarray(angles, dtype=np.float64)
        out = np.empty((len(frames), self.robot.num_joints))
        start = None
        for t, q in enumerate(frames):
            out[t] = start = self.from_pose(q, start).angles
        return out
