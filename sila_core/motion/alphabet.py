"""The ASL manual alphabet A–Z and the digits 0–9 on the SiLa hand, in one table: the library of
the handshape read-out (`sila_core.motion.readout`) for spelling and for extracted motions.

Each `Handshape` has its 15 angles (`JOINT_NAMES` order, radians), its ASL description, a source,
the fingertip contact it requires (checked by forward kinematics in the tests) and the class it is
read as. The hand has a fixed palm, no finger abduction and one axis per joint, so shapes that
differ only by wrist orientation, palm direction, movement, finger spread or crossing are the same
on it: they are *twins*, with identical angles, and the read-out treats each twin group as one
class (named after its first member in `CLASSES`). J and Z are movements of the hand in ASL; SiLa
signs their handshapes (I and D) without the movement, so they are twins of I and D.

A–F are SiLa's shipped letters (`sila_core.motion.letters`). The thumb and the fingers of each
contact shape were found by least squares over the model's forward kinematics so that the two
fingertips meet, then rounded to 0.05 rad. The shapes of 1, U (2), W (6), 7 and 8 were then
moved, within those contacts, to the ASL number handshapes as real photos of the digits read them:
the ring and pinky of 7 and 6 bent low at the knuckle, the middle of 8 bent over, the thumb of 1
and 2 folded onto the palm (sila_core/extraction/README.md, the digit photos).
Last, every shape went through the contact projection (`sila_core.sim.contact`) and was rounded
to 1e-3 rad: the contact shapes had their fingertips meeting inside each other (up to 12 mm deep
on the collision capsules), and now touch at the surface; W's thumb cannot reach the pinky on this
hand (its thumb has no opposition axis): it stays as designed, 7.6 mm short. docs/presets.md
lists how far each shape moved; a test checks every shape is feasible and keeps its contact.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from sila_core.errors import ConfigError
from sila_core.model.hand import NUM_JOINTS
from sila_core.motion.handshapes import ASL_SOURCE, TIP_NAMES, lookup  # noqa: F401 (this module's names as before)
from sila_core.motion.letters import DESCRIPTIONS, HANDSHAPES

_FIST = (1.5, 1.7, 0.9)
_UP = (0.0, 0.0, 0.0)
_FOLD = (1.2, 1.4, 0.8)
_THUMB_ACROSS = (1.0, 0.6, 0.5)  # the thumb folded across the curled fingers
_THUMB_FOLDED = (1.2, 0.6, 0.4)  # folded onto the palm beside raised fingers (B's thumb)


def _angles(thumb: tuple[float, float, float], *fingers: tuple[float, float, float]) -> np.ndarray:
    out = np.array([thumb, *fingers], dtype=np.float64).reshape(NUM_JOINTS)
    out.setflags(write=False)
    return out


@dataclass(frozen=True)
class Handshape:
    name: str
    angles: np.ndarray
    description: str
    contact: tuple[int, int] | None = None  # fingertips that touch (0 thumb .. 4 pinky)
    twin_of: str | None = None  # the shape it is identical to on this hand
    twin_reason: str = ""

    @property
    def reads_as(self) -> str:
        return self.twin_of or self.name


# name: (angles or the twin's name, description, contact, twin reason)
_TABLE: dict[str, tuple] = {
    "A": (HANDSHAPES["A"], DESCRIPTIONS["A"], None, ""),
    "B": (HANDSHAPES["B"], DESCRIPTIONS["B"], None, ""),
    "C": (HANDSHAPES["C"], DESCRIPTIONS["C"], None, ""),
    "D": (HANDSHAPES["D"], DESCRIPTIONS["D"], (0, 2), ""),
    "E": (HANDSHAPES["E"], DESCRIPTIONS["E"], None, ""),
    "F": (HANDSHAPES["F"], DESCRIPTIONS["F"], (0, 1), ""),
    "G": (_angles((0.5, 0.3, 0.0), _UP, _FIST, _FIST, _FIST), "index pointing, thumb parallel to it", None, ""),
    "H": ("U", "index and middle together, pointing sideways", None, "the same shape as U, turned sideways"),
    "I": (_angles(_THUMB_ACROSS, _FIST, _FIST, _FIST, _UP), "pinky up, thumb across the fingers", None, ""),
    "J": ("I", "I traced as a J", None, "a movement of the hand: SiLa signs the I shape without it"),
    "K": (_angles((0.316, 0.803, 0.975), _UP, (1.744, 0.495, 0.247), _FIST, _FIST),
          "index up, middle forward, thumb tip on the middle finger", (0, 2), ""),
    "L": (_angles(_UP, _UP, _FIST, _FIST, _FIST), "index up, thumb out", None, ""),
    "M": (_angles((0.539, 1.207, 1.23), _FOLD, _FOLD, (2.0, 0.657, 0.8), _FIST),
          "three fingers folded over the thumb, its tip under the ring finger", (0, 3), ""),
    "N": (_angles((0.088, 1.11, 1.194), _FOLD, (1.577, 0.813, 0.801), _FIST, _FIST),
          "two fingers folded over the thumb, its tip under the middle finger", (0, 2), ""),
    "O": (_angles((0.0, 0.88, 1.132), (1.702, 0.672, 0.6), (0.8, 1.1, 0.6), (0.8, 1.1, 0.6), (0.8, 1.1, 0.6)),
          "fingers curved to meet the thumb in a circle", (0, 1), ""),
    "P": ("K", "K pointing down", None, "the same shape as K, the palm turned down"),
    "Q": ("G", "G pointing down", None, "the same shape as G, the palm turned down"),
    "R": ("U", "index and middle crossed", None, "crossing needs finger abduction, which this hand lacks"),
    "S": (_angles((0.9, 0.5, 0.5), _FIST, _FIST, _FIST, _FIST), "fist, thumb across the front of the fingers", None, ""),
    "T": (_angles((0.0, 0.869, 1.382), (1.738, 0.784, 0.8), _FIST, _FIST, _FIST),
          "fist, thumb tip tucked under the index", (0, 1), ""),
    "U": (_angles(_THUMB_FOLDED, _UP, _UP, _FIST, _FIST), "index and middle up together, thumb across", None, ""),
    "V": ("U", "index and middle up, spread", None, "spreading needs finger abduction, which this hand lacks"),
    "W": (_angles((1.1, 0.8, 1.7), _UP, _UP, _UP, (2.0, 0.6, 0.3)),
          "index, middle and ring up, thumb holding the pinky", (0, 4), ""),
    "X": (_angles((0.045, 1.206, 1.312), (0.3, 1.4, 1.2), (1.609, 0.849, 0.899), _FIST, _FIST),
          "index hooked, thumb on the middle finger", (0, 2), ""),
    "Y": (_angles(_UP, _FIST, _FIST, _FIST, _UP), "thumb and pinky out", None, ""),
    "Z": ("D", "index traces a Z", None, "a movement of the hand: SiLa signs the D shape without it"),
    "0": ("O", "fingers and thumb in a circle", None, "the same handshape as O in ASL"),
    "1": (_angles(_THUMB_FOLDED, _UP, _FIST, _FIST, _FIST), "index up, thumb across the fingers", None, ""),
    "2": ("U", "index and middle up, spread", None, "V's handshape; spreading needs abduction"),
    "3": (_angles(_UP, _UP, _UP, _FIST, _FIST), "thumb, index and middle up", None, ""),
    "4": ("B", "four fingers up, spread, thumb across the palm", None, "B spread apart; spreading needs abduction"),
    "5": (_angles(_UP, _UP, _UP, _UP, _UP), "all five open", None, ""),
    "6": ("W", "thumb touches the pinky, three fingers up", None, "the same handshape as W in ASL"),
    "7": (_angles((0.449, 1.459, 1.195), _UP, _UP, (1.628, 1.244, 0.613), _UP), "thumb touches the ring finger", (0, 3), ""),
    "8": (_angles((0.127, 1.208, 1.396), _UP, (1.246, 1.299, 0.794), _UP, _UP), "thumb touches the middle finger", (0, 2), ""),
    "9": ("F", "thumb touches the index, three fingers up", None, "the same handshape as F in ASL"),
}


def _build() -> dict[str, Handshape]:
    out: dict[str, Handshape] = {}
    for name, (angles, description, contact, reason) in _TABLE.items():
        if isinstance(angles, str):
            twin = _TABLE[angles]
            out[name] = Handshape(name, twin[0], description, twin[2], angles, reason)
        else:
            out[name] = Handshape(name, angles, description, contact)
    return out


ALPHABET: dict[str, Handshape] = _build()
LETTERS = tuple(ALPHABET)
# One read-out class per distinct shape, named after the first member of its twin group.
CLASSES: tuple[str, ...] = tuple(n for n, s in ALPHABET.items() if s.twin_of is None)


def handshape(char: str) -> Handshape:
    return lookup(ALPHABET, char)


# The hand models with a manual alphabet: the robot hands' are human23's retargeted
# (`sila_core.motion.alphabet_robots`, committed files).
ALPHABET_HANDS = ("paper15", "human23", "shadow", "leap")


def alphabet(hand_model: str = "paper15") -> dict:
    """The manual alphabet of a hand model: this module's `ALPHABET` on `paper15`, the table of
    `sila_core.motion.alphabet_human23` on `human23`, the committed retargeted tables of
    `sila_core.motion.alphabet_robots` on `shadow` and `leap`."""
    from sila_core.model.hands import check_hand_model

    if check_hand_model(hand_model) == "paper15":
        return ALPHABET
    if hand_model not in ALPHABET_HANDS:
        raise ConfigError(f"hand_model {hand_model}: has no manual alphabet yet, expected one of {', '.join(ALPHABET_HANDS)}")
    if hand_model != "human23":
        from sila_core.motion.alphabet_robots import load

        return load(hand_model)
    from sila_core.motion.alphabet_human23 import ALPHABET as HUMAN23

    return HUMAN23
