"""Handshape read-out: which shapes of the manual alphabet a hand holds, and how sure the reading is.

The library is `sila_core.motion.alphabet.ALPHABET` (A-Z, 0-9), or part of it (`LIBRARIES`:
letters, digits, all). Twins (identical angles on this hand) are one class, named as the alphabet
names it (`reads_as`: F for F and 9) where the library holds that shape, else after the group's
first member there: with the digits alone 9 is read as "9", with the letters too as "F". For a pose the read-out names the nearest
class and the runner-up; for a motion (extracted, simulated or hand-made) it finds its holds
(`holds.hold_runs`, on the angles alone) and reads each hold's median pose.

Two distances (`ReadoutConfig.distance`):

- "angles" (the default, for real footage): the weighted mean absolute joint-angle difference
  (rad), each joint weighted by the inverse of how far real readings of a known shape stray from
  it on that joint (`calibrate_weights`). The shipped `READOUT_WEIGHTS` were calibrated on real
  photos: the even-numbered half (in sorted file order) of ../shared/data/images/asl_digits,
  angles by the default method (the fit); the odd half is kept for scoring (tests/test_readout.py).
  The thumb's joints, read worst, weigh least; the index's PIP and DIP, read best, most.
- "fingertips": the RMS over the five fingertips of their position difference (mm), through the
  hand's own forward kinematics in the palm frame. It weighs each joint by how far it moves a
  fingertip; the alphabet's classes are at least 20 mm apart by it (tests/test_alphabet.py).

Neither needs MediaPipe: the spelling legibility reads the simulated hand with this module.

On another hand than `paper15` (`ReadoutConfig.hand_model`), the library is that hand's alphabet
(`sila_core.motion.alphabet.alphabet`), read by "fingertips". On a hand with a wrist the distance
has two parts, the handshape and the palm's orientation, kept apart: the fingertips' RMS in the
palm frame (mm) and the angle between the two palms' rotations in the hand's root frame (the
elbow on `human23`), as sqrt(shape^2 + (ORIENTATION_MM_PER_DEG * angle)^2). A lean of the whole
hand, which real signers' wrists show, then adds the same to every class held the same way and
leaves their order alone; it decides between classes of one handshape held differently (G
against Q). Through the root frame instead, 0.1 rad at the wrist moves the fingertips about
19 mm, more than some handshapes differ. A movement letter's template is its path's last
quarter, as a hold is read over its last quarter.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from dataclasses import dataclass, field
from functools import cache

import numpy as np

from sila_core.errors import ConfigError
from sila_core.model.hand import JOINT_NAMES, NUM_JOINTS
from sila_core.model.hands import DEFAULT_HAND_MODEL
from sila_core.model.kinematics import HandKinematics
from sila_core.motion import ReferenceMotion
from sila_core.motion.alphabet import ALPHABET, alphabet
from sila_core.motion.handshapes import key_path
from sila_core.motion.holds import HoldConfig, hold_runs

LIBRARIES: dict[str, tuple[str, ...]] = {
    "letters": tuple(n for n in ALPHABET if n.isalpha()),
    "digits": tuple(n for n in ALPHABET if n.isdigit()),
    "all": tuple(ALPHABET),
}
DISTANCES = ("angles", "fingertips")
_UNITS = {"angles": "rad", "fingertips": "mm"}
_DESCRIBED = {
    "angles": "weighted mean absolute joint-angle difference (rad)",
    "fingertips": "RMS fingertip position difference, palm frame (mm)",
}

# Inverse mean absolute deviation per joint (thumb..pinky x MCP, PIP, DIP), normalised to mean 1.
READOUT_WEIGHTS: np.ndarray = np.array(
    [0.54, 0.46, 0.32, 0.44, 2.26, 3.39, 0.60, 1.73, 1.50, 0.53, 0.84, 0.63, 0.68, 0.45, 0.63]
)
READOUT_WEIGHTS.setflags(write=False)
# A joint read this well or better does not get a larger weight (no division by ~0).
MIN_DEVIATION_RAD = 0.05
# Consecutive holds this close (frames) that read as the same shape are one held shape.
MERGE_GAP_FRAMES = 2
# The alphabet tells classes apart by 20 mm of fingertip RMS or by 45 degrees of palm
# orientation (tests/test_alphabet_human23.py), so the read-out weighs one as much as the other.
ORIENTATION_MM_PER_DEG = 20.0 / 45.0


def calibrate_weights(readings: np.ndarray, truths: np.ndarray) -> np.ndarray:
    """Per-joint weights from readings (N, 15) of shapes whose angles are truths (N, 15):
    1 / mean |reading - truth| (at least MIN_DEVIATION_RAD), normalised to mean 1."""
    dev = np.maximum(np.abs(np.asarray(readings) - np.asarray(truths)).mean(axis=0), MIN_DEVIATION_RAD)
    w = 1.0 / dev
    return w / w.mean()


def reads_as(name: str, hand: str = DEFAULT_HAND_MODEL) -> str:
    """The alphabet class a shape belongs to (its twin group's first member)."""
    return alphabet(hand)[name].reads_as


@dataclass(frozen=True)
class ReadoutConfig:
    """names: the alphabet entries to choose from (None: all of them); distance: "angles" or
    "fingertips"; weights: per-joint (15,), for the angle distance."""

    names: tuple[str, ...] | None = None
    distance: str = "angles"
    weights: tuple[float, ...] = tuple(float(v) for v in READOUT_WEIGHTS)
    holds: HoldConfig = field(default_factory=HoldConfig)
    hand_model: str = DEFAULT_HAND_MODEL

    def __post_init__(self) -> None:
        table = alphabet(self.hand_model)
        if self.names is not None:
            unknown = [n for n in self.names if n not in table]
            if unknown or len({reads_as(n, self.hand_model) for n in self.names}) < 2:
                raise ConfigError(
                    f"ReadoutConfig.names = {self.names!r}, expected at least two distinct shapes of "
                    f"{''.join(table)}"
                )
        if self.distance not in DISTANCES:
            raise ConfigError(f"ReadoutConfig.distance = {self.distance!r}, expected one of {', '.join(DISTANCES)}")
        if self.hand_model != DEFAULT_HAND_MODEL and self.distance != "fingertips":
            raise ConfigError(f"ReadoutConfig.distance = {self.distance!r} on hand model {self.hand_model!r}, expected "
                              "'fingertips' (the angle weights are paper15's, calibrated on its fits)")
        w = np.asarray(self.weights, dtype=np.float64)
        if w.shape != (NUM_JOINTS,) or not np.all(np.isfinite(w)) or np.any(w < 0) or w.sum() <= 0:
            raise ConfigError(f"ReadoutConfig.weights: expected {NUM_JOINTS} finite weights >= 0, not all 0")

    @property
    def library(self) -> tuple[str, ...]:
        """The classes read: one per twin group of `names`, named as the alphabet names it
        (`reads_as`) where that is in `names`, else after the group's first member there."""
        if self.names is not None:
            return _classes(self.names, self.hand_model)
        return _classes(LIBRARIES["all"] if self.hand_model == DEFAULT_HAND_MODEL else tuple(alphabet(self.hand_model)),
                        self.hand_model)

    @property
    def unit(self) -> str:
        return _UNITS[self.distance]


@cache
def _classes(names: tuple[str, ...], hand: str = DEFAULT_HAND_MODEL) -> tuple[str, ...]:
    label: dict[str, str] = {}
    for n in names:
        if reads_as(n, hand) not in label or n == reads_as(n, hand):
            label[reads_as(n, hand)] = n
    return tuple(sorted(label.values(), key=names.index))


@cache
def _kinematics(hand: str = DEFAULT_HAND_MODEL) -> HandKinematics:
    return HandKinematics(hand=hand)


def _palm_frame(angles: np.ndarray, hand: str = DEFAULT_HAND_MODEL) -> tuple[np.ndarray, np.ndarray]:
    """(..., 5, 3) fingertip positions (m) in the palm frame and (..., 3, 3) the palm's rotation in
    the root frame, of (..., n) angles (the root is the palm on a hand without a wrist)."""
    kin = _kinematics(hand)
    flat = np.asarray(angles, dtype=np.float64).reshape(-1, kin.hand.num_joints)
    tips, rots = zip(*(kin.fingertips_in(a, "palm") for a in flat), strict=True)
    lead = np.shape(angles)[:-1]
    return np.array(tips).reshape(*lead, 5, 3), np.array(rots).reshape(*lead, 3, 3)


def _mean_rotation(rots: np.ndarray) -> np.ndarray:
    """The rotation nearest the mean of (N, 3, 3) rotations (the chordal mean)."""
    u, _, vt = np.linalg.svd(rots.mean(axis=0))
    return u @ np.diag([1.0, 1.0, np.linalg.det(u @ vt)]) @ vt


@cache
def _library_frames(library: tuple[str, ...], hand: str = DEFAULT_HAND_MODEL) -> tuple[np.ndarray, np.ndarray]:
    table = alphabet(hand)
    tips, rots = [], []
    for n in library:
        if getattr(table[n], "movement", None) is None:
            t, r = _palm_frame(table[n].angles, hand)
        else:  # a movement letter: its path's last quarter, as a hold's last quarter is read
            path = key_path(table[n].movement.key_poses(table[n].angles), 60)
            t, r = _palm_frame(path[-15:], hand)
            t, r = t.mean(axis=0), _mean_rotation(r)
        tips.append(t)
        rots.append(r)
    return np.array(tips), np.array(rots)


def distances(angles: np.ndarray, config: ReadoutConfig = ReadoutConfig()) -> np.ndarray:
    """(..., K) distance from (..., n) angles to each class of the library, in `config.unit`."""
    a = np.asarray(angles, dtype=np.float64)
    if config.distance == "fingertips":
        tips, rots = _palm_frame(a, config.hand_model)
        lib_tips, lib_rots = _library_frames(config.library, config.hand_model)
        diff = tips[..., None, :, :] - lib_tips
        shape = 1000.0 * np.sqrt((diff**2).sum(axis=-1).mean(axis=-1))
        if not _kinematics(config.hand_model).hand.wrist_joints:
            return shape
        # trace(R_a^T R_k) = sum of the elementwise product; the angle of the rotation between them.
        cos = (np.einsum("...ij,kij->...k", rots, lib_rots) - 1.0) / 2.0
        turn = np.degrees(np.arccos(np.clip(cos, -1.0, 1.0)))
        return np.sqrt(shape**2 + (ORIENTATION_MM_PER_DEG * turn) ** 2)
    lib = np.array([ALPHABET[n].angles for n in config.library])
    w = np.asarray(config.weights) / np.sum(config.weights)
    return np.sum(np.abs(a[..., None, :] - lib) * w, axis=-1)


@dataclass(frozen=True)
class Reading:
    """The nearest class, its distance and the runner-up (in the config's unit)."""

    nearest: str
    distance: float
    runner_up: str
    runner_up_distance: float


def classify(angles: np.ndarray, config: ReadoutConfig = ReadoutConfig()) -> list[Reading]:
    """The nearest and second-nearest class for each of (N, 15) poses."""
    d = np.atleast_2d(distances(angles, config))
    names = config.library
    out = []
    for row in d:
        first, second = np.argsort(row, kind="stable")[:2]
        out.append(Reading(names[first], float(row[first]), names[second], float(row[second])))
    return out


@dataclass(frozen=True)
class HeldShape:
    start_s: float
    end_s: float
    angles: np.ndarray
    reading: Reading

    def as_dict(self) -> dict[str, object]:
        r = self.reading
        return {
            "start_s": round(self.start_s, 3),
            "end_s": round(self.end_s, 3),
            "nearest": r.nearest,
            "distance": round(r.distance, 4),
            "runner_up": r.runner_up,
            "runner_up_distance": round(r.runner_up_distance, 4),
            "angles": [round(float(v), 3) for v in self.angles],
        }


def read_motion(motion: ReferenceMotion, config: ReadoutConfig = ReadoutConfig()) -> list[HeldShape]:
    """The motion's held shapes, in time order, each with its reading.

    Holds that follow one another within `MERGE_GAP_FRAMES` and read as the same shape are one
    held shape (a slow drift inside a long hold can outgrow one band and start the next).
    """
    runs = hold_runs(motion.angles, motion.fps, config.holds)
    merged: list[tuple[int, int]] = []
    last = None
    for a, b in runs:
        name = classify(np.median(motion.angles[a:b], axis=0)[None], config)[0].nearest
        if merged and last == name and a - merged[-1][1] <= MERGE_GAP_FRAMES:
            merged[-1] = (merged[-1][0], b)
        else:
            merged.append((a, b))
        last = name
    if not merged:
        return []
    poses = np.array([np.median(motion.angles[a:b], axis=0) for a, b in merged])
    dt = motion.frame_duration
    return [
        HeldShape(a * dt, (b - 1) * dt, pose, reading)
        for (a, b), pose, reading in zip(merged, poses, classify(poses, config), strict=True)
    ]


def format_readout(name: str, held: Sequence[HeldShape], config: ReadoutConfig = ReadoutConfig()) -> str:
    """Human-readable lines: one per held shape."""
    if not held:
        return f"read-out of {name}: no held shape (no run where every joint stays steady)"
    lines = [f"read-out of {name}: {len(held)} held shape(s); distance = {_described(config)}"]
    for h in held:
        r = h.reading
        lines.append(
            f"  {h.start_s:6.2f}-{h.end_s:6.2f} s  {r.nearest:>2} ({alphabet(config.hand_model)[r.nearest].description}"
            f"{_twins(r.nearest, config)}) "
            f"distance {r.distance:.3f}; runner-up {r.runner_up} {r.runner_up_distance:.3f}"
        )
    return "\n".join(lines)


def _described(config: ReadoutConfig) -> str:
    if config.hand_model == DEFAULT_HAND_MODEL:
        return _DESCRIBED[config.distance]
    if not _kinematics(config.hand_model).hand.wrist_joints:
        return _DESCRIBED["fingertips"]
    return (f"RMS fingertip position difference, palm frame (mm), with {ORIENTATION_MM_PER_DEG:.2f} mm per "
            "degree between the palms' orientations")


def _twins(name: str, config: ReadoutConfig) -> str:
    hand = config.hand_model
    names = config.names if config.names is not None else tuple(alphabet(hand))
    others = [n for n in names if n != name and reads_as(n, hand) == reads_as(name, hand)]
    return f"; the same shape as {', '.join(others)}" if others else ""


def readout_json(held: Sequence[HeldShape], config: ReadoutConfig = ReadoutConfig()) -> str:
    """The read-out as JSON for a motion's metadata."""
    return json.dumps(
        {
            "library": list(config.library),
            "distance": _described(config),
            "hand_model": config.hand_model,
            "weights": dict(zip(JOINT_NAMES, (round(float(v), 3) for v in config.weights), strict=True)),
            "holds": config.holds.describe(),
            "held_shapes": [h.as_dict() for h in held],
        },
        separators=(",", ":"),
    )
