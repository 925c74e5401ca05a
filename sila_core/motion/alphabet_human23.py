"""The ASL manual alphabet A–Z and the digits 0–9 on the `human23` hand (23 joints: finger
abduction, thumb opposition, a two-axis wrist and forearm rotation), beside `paper15`'s table in
`sila_core.motion.alphabet` (which this module leaves as it is).

Each `Human23Shape` has its 23 angles (radians, `JOINT_NAMES` order; `by_joint` gives them by
name), its ASL description and source, the link pairs it requires in contact, its orientation
and its class. Shapes are judged in two parts: the handshape by the fingertips in the palm link's
frame (`fingertips_in_palm`), the orientation by the palm link's rotation in the elbow (viewer)
frame (`palm_rotation`); the forearm and wrist joints change only the second.

How the angles were made (`python benchmarks/alphabet_human23.py --design` reruns it and prints
the table below): a seed per shape from the ASL description (`paper15`'s finger flexions where
they carry over, within `human23`'s ranges), then least squares over the contact model's
distances (`sila_core.sim.contact`, PyBullet's, between the collision capsules and the palm box):
each required contact at 0.25 mm, no other pair closer than 0.5 mm, a few thumb-tip targets in
the palm frame (A, S, T, M, N, K, G, L: where the thumb lies; A's and G's thumb along the index),
and a pull toward the seed; then
`ContactModel(hand="human23").project` with the required contacts, and rounding to 1e-3 rad
(`tests/test_alphabet_human23.py` re-checks the rounded angles).

Orientation. The forearm is upright and fixed at the elbow, so the palm's direction comes from
forearm rotation (±90°) and the wrist (flexion 80°, extension 70°, deviation 20°/30°) only. G
and H point the fingers sideways, to the signer's left (+x, across the body): forearm rotated 90°
toward the thumb, wrist flexed 80°; the palm then faces down, where ASL's G and H face the signer:
with an upright forearm, fingers level means a palm facing down (the wrist bends the palm's
normal with the fingers). P and Q are K and G with the wrist flexed 80°: the hand points at the
viewer, the palm down; the palm's finger axis stays 10° above level (the wrist's limit), so
"down" is carried by the fingers that leave the palm: P's middle finger points about 60° below
level (`benchmarks/alphabet_human23.py` prints each), Q's index and thumb only level.

Twins only where ASL shares the handshape: V/2, W/6, O/0, F/9 (same angles, one class, named
after the letter). J and Z are movements (`MOVEMENTS`, `movement_path`): J is I's handshape whose
pinky draws a J (the wrist flexes the hand down toward the viewer, then the forearm turns it
toward the thumb side, a hook), Z is 1's handshape whose index draws a Z (wrist deviation across,
wrist flexion down); each is its own class, told from I and 1 by the movement.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache

import numpy as np

from sila_core.errors import ConfigError
from sila_core.model.hands import hand_model
from sila_core.motion.handshapes import ASL_SOURCE, TIP_NAMES, key_path, key_poses, lookup  # noqa: F401 (TIP_NAMES: the tracers' names)

HAND = "human23"
JOINT_NAMES: tuple[str, ...] = hand_model(HAND).joint_names
NUM_JOINTS = len(JOINT_NAMES)
WRIST_JOINTS = ("forearm_rot", "wrist_flex", "wrist_dev")

# (forearm_rot, wrist_flex, wrist_dev) and what the viewer sees.
ORIENTATIONS: dict[str, tuple[tuple[float, float, float], str]] = {
    "up": ((0.0, 0.0, 0.0), "palm toward the viewer, fingers up"),
    "sideways": ((1.57, 1.396, 0.0), "fingers level to the signer's left (+x), palm down"),
    "down": ((0.0, 1.396, 0.0), "pointing at the viewer, palm down, the wrist flexed 80°"),
}

# The hand's 20 joints per designed shape: thumb (cmc_abd, cmc_flex, mcp, ip), then index, middle,
# ring, pinky (mcp_abd, mcp, pip, dip). Written by `benchmarks/alphabet_human23.py --design`.
_HANDS: dict[str, tuple[tuple[float, ...], ...]] = {
    # design table begin
    "A": ((-0.349, -0.349, 0.872, 0.087), (0.0, 1.5, 1.7, 0.9), (0.0, 1.5, 1.7, 0.9), (0.0, 1.5, 1.7, 0.9), (0.0, 1.5, 1.7, 0.9)),
    "B": ((0.59, 2.003, 0.861, 0.818), (0.0, 0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 0.0)),
    "C": ((0.5, 0.6, 0.3, 0.3), (0.0, 0.6, 0.8, 0.5), (0.0, 0.6, 0.8, 0.5), (0.0, 0.6, 0.8, 0.5), (0.0, 0.6, 0.8, 0.5)),
    "D": ((-0.273, 0.633, 0.355, 0.584), (-0.0, -0.0, 0.0, -0.0), (0.002, 0.94, 1.015, 0.602), (0.0, 0.9, 1.0, 0.6), (0.0, 0.9, 1.0, 0.6)),
    "E": ((1.221, 1.621, 0.872, 1.396), (-0.0, 1.4, 1.745, 1.3), (0.142, 1.57, 1.419, 1.04), (0.264, 1.52, 1.636, 1.218), (0.087, 1.395, 1.745, 1.304)),
    "F": ((-0.133, 0.477, 0.382, 0.6), (0.001, 0.996, 1.06, 0.784), (0.0, 0.0, 0.0, 0.0), (-0.15, 0.0, 0.0, 0.0), (-0.3, 0.0, 0.0, 0.0)),
    "G": ((-0.349, -0.349, 0.833, -0.349), (0.0, 0.0, 0.0, 0.0), (0.0, 1.5, 1.7, 0.9), (0.0, 1.5, 1.7, 0.9), (0.0, 1.5, 1.7, 0.9)),
    "H": ((1.221, 1.398, 0.872, 1.396), (-0.0, -0.0, 0.0, -0.0), (-0.0, -0.0, 0.0, 0.0), (0.231, 1.57, 1.631, 0.948), (0.053, 1.512, 1.738, 0.9)),
    "I": ((-0.061, 0.265, 0.872, 1.396), (-0.0, 1.473, 1.745, 0.906), (-0.153, 1.425, 1.393, 0.9), (0.0, 1.5, 1.7, 0.9), (0.0, 0.0, 0.0, 0.0)),
    "K": ((-0.349, -0.004, 0.813, 1.396), (0.2, -0.0, 0.0, 0.0), (-0.16, 1.415, 0.667, 0.1), (0.0, 1.5, 1.7, 0.9), (0.0, 1.5, 1.7, 0.9)),
    "L": ((0.526, -0.283, -0.174, -0.349), (0.0, 0.0, 0.0, 0.0), (0.0, 1.5, 1.7, 0.9), (0.0, 1.5, 1.7, 0.9), (0.0, 1.5, 1.7, 0.9)),
    "M": ((-0.349, 0.561, 0.872, 1.396), (-0.0, 1.424, 0.537, 0.484), (0.01, 1.437, 0.359, 0.353), (-0.017, 1.57, 0.34, 0.065), (0.0, 1.5, 1.7, 0.9)),
    "N": ((-0.349, 0.551, 0.872, 1.396), (-0.249, 1.547, 0.431, 0.38), (-0.024, 1.428, 0.367, 0.369), (0.0, 1.5, 1.7, 0.9), (0.0, 1.5, 1.7, 0.9)),
    "O": ((-0.253, 0.566, 0.28, 0.483), (0.0, 0.952, 0.92, 0.603), (0.005, 0.944, 0.913, 0.6), (-0.0, 0.9, 0.9, 0.6), (0.0, 0.9, 0.9, 0.6)),
    "R": ((1.221, 1.393, 0.872, 1.396), (-0.202, 0.523, 0.1, 0.0), (0.105, -0.406, 0.0, 0.0), (0.232, 1.57, 1.629, 0.926), (0.039, 1.509, 1.728, 0.9)),
    "S": ((-0.079, 0.472, 0.872, 1.396), (0.13, 1.346, 1.745, 0.914), (-0.072, 1.447, 1.364, 0.9), (0.0, 1.5, 1.7, 0.9), (0.0, 1.5, 1.7, 0.9)),
    "T": ((-0.186, 0.175, 0.705, 1.358), (0.119, 1.57, 1.143, 0.502), (-0.056, 1.268, 1.15, 0.851), (0.0, 1.5, 1.7, 0.9), (0.0, 1.5, 1.7, 0.9)),
    "U": ((1.221, 1.398, 0.872, 1.396), (-0.0, -0.0, 0.0, -0.0), (-0.0, -0.0, 0.0, 0.0), (0.231, 1.57, 1.631, 0.948), (0.053, 1.512, 1.738, 0.9)),
    "V": ((1.221, 1.398, 0.872, 1.396), (0.349, -0.0, 0.0, 0.0), (-0.349, -0.0, 0.0, -0.0), (0.231, 1.57, 1.631, 0.948), (0.053, 1.512, 1.738, 0.9)),
    "W": ((1.221, 1.686, 0.778, 0.588), (0.3, 0.0, 0.0, -0.0), (0.0, -0.0, 0.0, -0.0), (-0.3, 0.0, 0.0, 0.0), (0.053, 1.386, 1.217, 0.598)),
    "X": ((-0.267, 0.36, 0.872, 0.892), (-0.0, 0.3, 1.4, 1.2), (-0.003, 1.319, 1.505, 0.9), (0.0, 1.5, 1.7, 0.9), (0.0, 1.5, 1.7, 0.9)),
    "Y": ((-0.3, -0.3, 0.0, 0.0), (0.0, 1.5, 1.7, 0.9), (0.0, 1.5, 1.7, 0.9), (0.0, 1.5, 1.7, 0.9), (-0.349, 0.0, 0.0, 0.0)),
    "1": ((-0.256, 0.37, 0.872, 0.902), (-0.0, -0.0, 0.0, 0.0), (-0.002, 1.324, 1.495, 0.9), (0.0, 1.5, 1.7, 0.9), (0.0, 1.5, 1.7, 0.9)),
    "3": ((-0.2, -0.2, 0.0, 0.0), (0.2, 0.0, 0.0, 0.0), (-0.1, 0.0, 0.0, 0.0), (0.0, 1.5, 1.7, 0.9), (0.0, 1.5, 1.7, 0.9)),
    "4": ((0.59, 2.003, 0.861, 0.818), (0.349, -0.0, 0.0, 0.0), (0.065, -0.0, 0.0, 0.0), (-0.2, 0.0, 0.0, 0.0), (-0.349, 0.0, 0.0, 0.0)),
    "5": ((-0.3, -0.3, 0.0, 0.0), (0.349, 0.0, 0.0, 0.0), (0.065, 0.0, 0.0, 0.0), (-0.2, 0.0, 0.0, 0.0), (-0.349, 0.0, 0.0, 0.0)),
    "7": ((1.221, 1.328, 0.872, 0.816), (0.3, 0.0, 0.0, -0.0), (0.0, 0.0, 0.0, -0.0), (0.159, 1.464, 1.178, 0.573), (-0.3, 0.0, 0.0, 0.0)),
    "8": ((0.011, 0.584, 0.709, 0.661), (0.3, -0.0, 0.0, 0.0), (0.007, 1.283, 1.109, 0.567), (-0.15, 0.0, 0.0, 0.0), (-0.3, 0.0, 0.0, 0.0)),
    # design table end
}


@dataclass(frozen=True)
class Movement:
    """A movement letter: its handshape held while the forearm and wrist pass through waypoints."""

    shape: str  # the letter whose hand it holds
    waypoints: tuple[tuple[float, float, float], ...]  # (forearm_rot, wrist_flex, wrist_dev), after the start
    tracer: str  # the fingertip that draws the letter
    description: str

    def key_poses(self, angles: np.ndarray) -> np.ndarray:
        """(K + 1, 23): the held pose `angles`, then each waypoint's, the hand held as it is."""
        return key_poses(angles, hand_model(HAND).wrist_joints, self.waypoints)


MOVEMENTS: dict[str, Movement] = {
    # Down (the wrist flexes the hand toward the viewer), then the hook: the forearm turns toward
    # the thumb side while the wrist eases back a little.
    "J": Movement("I", ((0.0, 0.5, 0.0), (0.0, 0.9, 0.0), (0.8, 0.9, 0.0), (1.3, 0.6, 0.0)), "pinky",
                  "I's hand; the pinky draws a J: down, then a hook toward the thumb side"),
    # Top stroke to the signer's right, the diagonal down to the left, the bottom stroke right.
    "Z": Movement("1", ((0.0, 0.3, 0.3), (0.0, 0.3, -0.45), (0.0, 0.9, 0.3), (0.0, 0.9, -0.45)), "index",
                  "1's hand; the index draws a Z: across, diagonally down and back, across"),
}


@dataclass(frozen=True)
class Human23Shape:
    name: str
    angles: np.ndarray  # (23,) JOINT_NAMES order, radians
    description: str
    contacts: tuple[tuple[str, str], ...] = ()  # link pairs that touch (within 0.5 mm)
    orientation: str = "up"  # a key of ORIENTATIONS
    twin_of: str | None = None  # the letter it shares its handshape with in ASL
    twin_reason: str = ""
    movement: Movement | None = None
    source: str = ASL_SOURCE

    @property
    def reads_as(self) -> str:
        """Its class: the twin's name for an ASL twin, else its own."""
        return self.twin_of or self.name

    @property
    def by_joint(self) -> dict[str, float]:
        return {n: float(v) for n, v in zip(JOINT_NAMES, self.angles, strict=True)}


def _contacts(*pairs: str) -> tuple[tuple[str, str], ...]:
    return tuple(tuple(p.split("+")) for p in pairs)  # type: ignore[misc]


RING_HELD = _contacts("thumb_distal+ring_middle")  # the thumb holding the ring and pinky down
ACROSS = _contacts("thumb_distal+middle_middle")  # the thumb across the curled fingers

# name: (hand, description, contacts, orientation); a movement letter names its Movement.
_TABLE: dict[str, tuple] = {
    "A": ("A", "fist, thumb up alongside the index", (), "up"),
    "B": ("B", "flat hand, fingers together, thumb folded across the palm", _contacts("thumb_distal+palm"), "up"),
    "C": ("C", "curved hand, the thumb opposite the fingers", (), "up"),
    "D": ("D", "index up, the other fingers curved to meet the thumb", _contacts("thumb_distal+middle_distal"), "up"),
    "E": ("E", "fingers bent, their tips resting on the thumb tucked across the palm",
          _contacts("middle_distal+thumb_proximal", "ring_distal+thumb_distal"), "up"),
    "F": ("F", "index and thumb in a circle, the other three up and spread", _contacts("thumb_distal+index_distal"), "up"),
    "G": ("G", "index pointing sideways, the thumb out along it", (), "sideways"),
    "H": ("H", "index and middle together, pointing sideways, thumb holding the ring", RING_HELD, "sideways"),
    "I": ("I", "pinky up, thumb across the fingers", ACROSS, "up"),
    "J": "J",
    "K": ("K", "index up, middle forward, thumb tip on the middle finger between them",
          _contacts("thumb_distal+middle_middle"), "up"),
    "L": ("L", "index up, thumb out to the side", (), "up"),
    "M": ("M", "index, middle and ring folded over the thumb, its tip between the ring and pinky",
          _contacts("thumb_distal+ring_middle", "thumb_proximal+middle_middle"), "up"),
    "N": ("N", "index and middle folded over the thumb, its tip between the middle and ring",
          _contacts("thumb_distal+middle_middle", "thumb_proximal+index_middle"), "up"),
    "O": ("O", "fingers curved to meet the thumb in a circle",
          _contacts("thumb_distal+index_distal", "thumb_distal+middle_distal"), "up"),
    "P": ("K", "K pointing down", _contacts("thumb_distal+middle_middle"), "down"),
    "Q": ("G", "G pointing down", (), "down"),
    "R": ("R", "index and middle crossed, thumb holding the ring",
          (*RING_HELD, ("index_proximal", "middle_proximal")), "up"),
    "S": ("S", "fist, thumb across the front of the fingers",
          _contacts("thumb_distal+middle_middle", "thumb_proximal+index_middle"), "up"),
    "T": ("T", "fist, thumb tip tucked between the index and middle, under the index",
          _contacts("thumb_distal+index_middle", "thumb_distal+middle_middle"), "up"),
    "U": ("U", "index and middle up together, thumb holding the ring", RING_HELD, "up"),
    "V": ("V", "index and middle up, spread, thumb holding the ring", RING_HELD, "up"),
    "W": ("W", "index, middle and ring up and spread, thumb holding the pinky", _contacts("thumb_distal+pinky_distal"), "up"),
    "X": ("X", "index hooked, thumb on the middle finger", ACROSS, "up"),
    "Y": ("Y", "thumb and pinky out", (), "up"),
    "Z": "Z",
    "0": "O",
    "1": ("1", "index up, thumb across the curled fingers", ACROSS, "up"),
    "2": "V",
    "3": ("3", "thumb, index and middle up", (), "up"),
    "4": ("4", "four fingers up and spread, thumb folded across the palm", _contacts("thumb_distal+palm"), "up"),
    "5": ("5", "all five open and spread", (), "up"),
    "6": "W",
    "7": ("7", "thumb touches the ring fingertip, the others up", _contacts("thumb_distal+ring_distal"), "up"),
    "8": ("8", "thumb touches the middle fingertip, the others up", _contacts("thumb_distal+middle_distal"), "up"),
    "9": "F",
}
TWIN_REASONS = {
    "0": "ASL signs 0 with O's handshape",
    "2": "ASL signs 2 with V's handshape",
    "6": "ASL signs 6 with W's handshape",
    "9": "ASL signs 9 with F's handshape",
}
TWIN_DESCRIPTIONS = {"0": "fingers and thumb in a circle", "2": "index and middle up, spread",
                     "6": "thumb touches the pinky, three fingers up", "9": "thumb touches the index, three fingers up"}


def _angles(hand: str, orientation: str) -> np.ndarray:
    thumb, *fingers = _HANDS[hand]
    out = np.array([*ORIENTATIONS[orientation][0], *thumb, *(v for f in fingers for v in f)], dtype=np.float64)
    out.setflags(write=False)
    return out


def _build() -> dict[str, Human23Shape]:
    out: dict[str, Human23Shape] = {}
    for name, row in _TABLE.items():
        if isinstance(row, str) and row in MOVEMENTS:
            move = MOVEMENTS[row]
            hand, _, contacts, orientation = _TABLE[move.shape]
            out[name] = Human23Shape(name, _angles(hand, orientation), move.description, contacts, orientation,
                                     movement=move)
        elif isinstance(row, str):
            twin = out[row]
            out[name] = Human23Shape(name, twin.angles, TWIN_DESCRIPTIONS[name], twin.contacts, twin.orientation,
                                     twin_of=row, twin_reason=TWIN_REASONS[name])
        else:
            hand, description, contacts, orientation = row
            out[name] = Human23Shape(name, _angles(hand, orientation), description, contacts, orientation)
    return out


ALPHABET: dict[str, Human23Shape] = _build()
LETTERS = tuple(ALPHABET)
CLASSES: tuple[str, ...] = tuple(n for n, s in ALPHABET.items() if s.twin_of is None)


def handshape(char: str) -> Human23Shape:
    return lookup(ALPHABET, char)


def movement_path(letter: str, frames: int = 60) -> np.ndarray:
    """(frames, 23) angles of a movement letter (J, Z): its handshape from the start pose through
    each waypoint of the forearm and wrist, a minimum-jerk stroke per segment, equal times."""
    shape = handshape(letter)
    if shape.movement is None:
        raise ConfigError(f"letter {letter!r} is not a movement, expected one of {', '.join(MOVEMENTS)}")
    return key_path(shape.movement.key_poses(shape.angles), frames)


@cache
def _kinematics():  # noqa: ANN202
    from sila_core.model.kinematics import HandKinematics

    return HandKinematics(hand=HAND)


def palm_rotation(angles: np.ndarray) -> np.ndarray:
    """(3, 3) the palm link's rotation in the elbow frame: column 2 the finger axis, -column 1 the
    palm's normal (toward the viewer at zero angles)."""
    return _kinematics().frame(np.asarray(angles, dtype=np.float64), "palm")[0]


def fingertips_in_palm(angles: np.ndarray) -> np.ndarray:
    """(5, 3) fingertips (m) in the palm link's frame: the handshape, whatever the wrist does."""
    return _kinematics().fingertips_in(np.asarray(angles, dtype=np.float64), "palm")[0]


def shape_distance_mm(a: np.ndarray, b: np.ndarray) -> float:
    """RMS over the five fingertips of their distance (mm) in the palm frame."""
    d = fingertips_in_palm(a) - fingertips_in_palm(b)
    return float(1e3 * np.sqrt((d**2).sum(axis=1).mean()))


def orientation_difference_deg(a: np.ndarray, b: np.ndarray) -> float:
    """The angle (degrees) of the rotation between the two palms' frames."""
    r = palm_rotation(a).T @ palm_rotation(b)
    return float(np.degrees(np.arccos(np.clip((np.trace(r) - 1.0) / 2.0, -1.0, 1.0))))
