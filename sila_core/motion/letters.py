"""SiLa's own reference motions for the ASL letters A-F, built from handshape descriptions.

Each letter is a static handshape, 15 angles in `JOINT_NAMES` order (0 = straight, positive =
flexion, radians in [0, 2]). The angles were chosen by the project from the ASL handshape
descriptions below, not copied from anyone's capture. For the two letters whose description
is a contact (D: the thumb touches the middle finger; F: the thumb touches the index), the
thumb angles were picked with a coarse grid search (0.1 rad steps) over the model's own forward
kinematics (`sila_core.model.kinematics`), so that the fingertips meet on the SiLa hand. Then every
shape went through the contact projection (`sila_core.sim.contact`): only D moved (at most
0.049 rad), its thumb and middle fingertip closed from 2.2 mm apart to touching; a test checks each
shape is feasible and keeps its contact.

A motion is built from a shape as: open hand (held briefly) -> smooth transition -> hold ->
smooth return -> open hand. It loops ("wrap"): first and last frames are both the open hand,
so the wrap is continuous.

Regenerate the shipped files with `python -m sila_core.motion.letters` (a test checks that the
committed `sila_core/motion/shipped/{A..F}.parquet` equal this module's output).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from sila_core.errors import ConfigError
from sila_core.model.hand import JOINT_LOWER, JOINT_UPPER, NUM_JOINTS
from sila_core.model.hands import DEFAULT_HAND_MODEL, hand_model
from sila_core.motion import SHIPPED_MOTION_DIR, ReferenceMotion

LETTERS: tuple[str, ...] = ("A", "B", "C", "D", "E", "F")


def _shape(thumb: tuple[float, float, float], *fingers: tuple[float, float, float]) -> np.ndarray:
    """Angles from (thumb, index, middle, ring, pinky) triples of (mcp, pip, dip).

    For the thumb the triple is its chain (CMC, MCP, IP), in the model's thumb_mcp/pip/dip slots.
    """
    if len(fingers) != 4:
        raise ValueError(f"expected 4 finger triples after the thumb, got {len(fingers)}")
    out = np.array([thumb, *fingers], dtype=np.float64).reshape(NUM_JOINTS)
    out.setflags(write=False)
    return out


# The open hand every letter starts from and returns to: all joints straight.
OPEN_HAND: np.ndarray = _shape((0.0, 0.0, 0.0), *([(0.0, 0.0, 0.0)] * 4))

# A closed fist of the four fingers: knuckles ~90 deg, middle joints bent hard, tips curled.
_FIST = (1.5, 1.7, 0.9)

HANDSHAPES: dict[str, np.ndarray] = {
    # A: a fist, the thumb straight alongside the index (not across the fingers), so the thumb
    # barely flexes.
    "A": _shape((0.3, 0.2, 0.1), _FIST, _FIST, _FIST, _FIST),
    # B: a flat hand, fingers straight and together, the thumb folded across the palm.
    "B": _shape((1.2, 0.6, 0.4), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0)),
    # C: a curved hand, every joint moderately bent as if holding a cup; the thumb opposed in a
    # matching curve.
    "C": _shape((0.5, 0.4, 0.3), (0.6, 0.8, 0.5), (0.6, 0.8, 0.5), (0.6, 0.8, 0.5), (0.6, 0.8, 0.5)),
    # D: the index straight up, the middle, ring and pinky curled to meet the thumb tip
    # (thumb from the contact search against the middle fingertip, then the contact projection).
    "D": _shape((0.225, 1.11, 1.696), (0.0, 0.0, 0.0), (1.249, 1.388, 0.789), (1.2, 1.4, 0.8), (1.2, 1.4, 0.8)),
    # E: the fingers bent over the thumb: knuckles partly bent, middle and end joints bent hard so
    # the fingertips come down onto the thumb, which is tucked across the palm.
    "E": _shape((1.3, 0.6, 0.5), (0.6, 1.7, 1.2), (0.6, 1.7, 1.2), (0.6, 1.7, 1.2), (0.6, 1.7, 1.2)),
    # F: the index and thumb form a circle (tips touching, thumb from the contact search), the
    # middle, ring and pinky straight up.
    "F": _shape((0.0, 0.9, 1.9), (1.2, 1.3, 0.8), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0)),
}

DESCRIPTIONS: dict[str, str] = {
    "A": "fist, thumb alongside the index",
    "B": "flat hand, fingers together, thumb across the palm",
    "C": "curved hand",
    "D": "index up, other fingers touch the thumb",
    "E": "fingers bent over the thumb",
    "F": "index and thumb in a circle, other three up",
}

# Fingertip pairs that must touch in the shape (thumb tip index 0, then index..pinky 1..4).
CONTACTS: dict[str, tuple[int, int]] = {"D": (0, 2), "F": (0, 1)}


@dataclass(frozen=True)
class StaticMotionTiming:
    """Durations (seconds) of the phases of a static-handshape motion."""

    open_s: float = 0.3  # open hand before the transition
    transition_s: float = 0.6  # open -> shape
    hold_s: float = 1.0  # shape held
    release_s: float = 0.6  # shape -> open
    rest_s: float = 0.2  # open hand after the return, before the loop wraps
    frame_duration: float = 1.0 / 30.0

    def __post_init__(self) -> None:
        for name in ("open_s", "transition_s", "hold_s", "release_s", "rest_s"):
            v = getattr(self, name)
            if not (isinstance(v, int | float) and math.isfinite(v) and v >= 0):
                raise ConfigError(f"StaticMotionTiming.{name} = {v!r}, expected a finite number of seconds >= 0")
        if not (math.isfinite(self.frame_duration) and 0 < self.frame_duration <= 1):
            raise ConfigError(
                f"StaticMotionTiming.frame_duration = {self.frame_duration!r}, expected seconds in (0, 1]"
            )
        if self.transition_s + self.hold_s + self.release_s <= 0:
            raise ConfigError("StaticMotionTiming: transition, hold and release are all 0, expected a non-empty shape")


def _smoothstep(u: np.ndarray) -> np.ndarray:
    # Quintic smoothstep: zero velocity and acceleration at both ends, so the PD-tracked hand
    # starts and stops each transition without a jerk.
    u = np.clip(u, 0.0, 1.0)
    return u * u * u * (u * (u * 6.0 - 15.0) + 10.0)


def static_shape_motion(
    shape: np.ndarray,
    name: str,
    timing: StaticMotionTiming = StaticMotionTiming(),
    open_hand: np.ndarray = OPEN_HAND,
    source: str = "",
    metadata: dict[str, str] | None = None,
    hand: str = DEFAULT_HAND_MODEL,
) -> ReferenceMotion:
    """Open hand -> smooth transition -> hold `shape` -> smooth return -> open hand, for hand model
    `hand` (its joints; another hand than paper15 needs its own `open_hand`)."""
    shape = np.asarray(shape, dtype=np.float64)
    open_hand = np.asarray(open_hand, dtype=np.float64)
    spec = hand_model(hand)
    n = spec.num_joints
    if shape.shape != (n,) or open_hand.shape != (n,):
        raise ConfigError(f"{name}: handshape has shape {shape.shape}, expected ({n},)")
    if hand == DEFAULT_HAND_MODEL:
        shape = np.clip(shape, JOINT_LOWER, JOINT_UPPER)
    else:
        shape = np.clip(shape, spec.lower, spec.upper)
    fd = timing.frame_duration
    t1 = timing.open_s
    t2 = t1 + timing.transition_s
    t3 = t2 + timing.hold_s
    t4 = t3 + timing.release_s
    total = t4 + timing.rest_s
    n = max(2, int(round(total / fd)) + 1)
    times = np.arange(n) * fd
    # Weight of the shape at each frame: 0 (open) -> 1 (shape) -> 0 (open).
    w = np.zeros(n)
    if timing.transition_s > 0:
        w = np.where(times >= t1, _smoothstep((times - t1) / timing.transition_s), 0.0)
    else:
        w = np.where(times >= t1, 1.0, 0.0)
    if timing.release_s > 0:
        w = np.where(times >= t3, 1.0 - _smoothstep((times - t3) / timing.release_s), w)
    else:
        w = np.where(times >= t3, 0.0, w)
    w[-1] = 0.0  # end exactly on the open hand: the loop wraps onto frame 0
    angles = open_hand[None, :] + w[:, None] * (shape - open_hand)[None, :]
    return ReferenceMotion(name, angles, fd, True, source, dict(metadata or {}), hand)


def letter_motion(letter: str, timing: StaticMotionTiming = StaticMotionTiming()) -> ReferenceMotion:
    """SiLa's reference motion for one ASL letter A-F."""
    key = letter.upper()
    if key not in HANDSHAPES:
        raise ConfigError(f"letter {letter!r} has no SiLa handshape, expected one of {', '.join(LETTERS)}")
    return static_shape_motion(
        HANDSHAPES[key],
        name=key,
        timing=timing,
        source=f"sila_core.motion.letters (ASL handshape: {DESCRIPTIONS[key]})",
        metadata={
            "generator": "sila_core.motion.letters.letter_motion",
            "handshape": DESCRIPTIONS[key],
            "shape_angles": " ".join(f"{v:.3f}" for v in HANDSHAPES[key]),
            "timing": (
                f"open {timing.open_s}s, transition {timing.transition_s}s, hold {timing.hold_s}s, "
                f"release {timing.release_s}s, rest {timing.rest_s}s"
            ),
        },
    )


def write_letter_motions(directory: Path = SHIPPED_MOTION_DIR) -> list[Path]:
    directory.mkdir(parents=True, exist_ok=True)
    return [letter_motion(letter).save(directory / f"{letter}.parquet") for letter in LETTERS]


# ---- comparison with other captures of the same letters --------------------------------------
def held_pose(motion: ReferenceMotion, window: int = 5) -> np.ndarray:
    """The pose a letter motion holds: median of the `window` frames around peak total flexion.

    The peak is where the hand is furthest from open; the median over a few frames damps
    single-frame jitter in captured motions.
    """
    angles = motion.angles
    peak = int(np.argmax(angles.sum(axis=1)))
    lo = max(0, peak - window // 2)
    return np.median(angles[lo : lo + window], axis=0)


def distance_matrix(ours: dict[str, np.ndarray], theirs: dict[str, np.ndarray]) -> np.ndarray:
    """Mean absolute joint-angle distance (rad), rows = ours, columns = theirs."""
    a = np.array([ours[k] for k in ours])
    b = np.array([theirs[k] for k in theirs])
    return np.abs(a[:, None, :] - b[None, :, :]).mean(axis=2)


def nearest_neighbour_confusion(ours: dict[str, np.ndarray], theirs: dict[str, np.ndarray]) -> np.ndarray:
    """Confusion counts: row = our letter, column = their letter nearest to it (one 1 per row)."""
    d = distance_matrix(ours, theirs)
    out = np.zeros_like(d, dtype=np.int64)
    out[np.arange(d.shape[0]), d.argmin(axis=1)] = 1
    return out


def main() -> None:
    for path in write_letter_motions():
        print(path)


if __name__ == "__main__":
    main()
