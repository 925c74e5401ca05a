"""The SiLa hand: 5 fingers x 3 single-axis revolute joints (15 DoF), fixed palm.

This module is the one canonical source of the model. `generate_urdf()` writes
`hands/paper15/paper15.urdf` through `paper15_spec()`; a test checks the committed file equals its output.

Frame: right hand, palm facing -y, fingers along +z, thumb on the +x side.
Flexion is positive rotation about each joint's local x axis, which bends the finger
toward the palm (-y). 0 rad = straight, 2 rad = fully bent.

Segment lengths are the proportions of hand length from Buchholz, Armstrong & Goldstein
(1992), "Anthropometric data for describing the kinematics of the human hand",
Ergonomics 35(3):261-273, scaled to a hand length of 0.19 m (adult mean).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from sila_core.model.spec import HandSpec, Joint, Link

FINGERS: tuple[str, ...] = ("thumb", "index", "middle", "ring", "pinky")
JOINT_KINDS: tuple[str, ...] = ("mcp", "pip", "dip")
# The order of the 15 angles everywhere (also the order of the authors' motion files).
JOINT_NAMES: tuple[str, ...] = tuple(f"{f}_{j}" for f in FINGERS for j in JOINT_KINDS)
NUM_JOINTS = len(JOINT_NAMES)
JOINT_LOWER = 0.0
JOINT_UPPER = 2.0
# Segment links in joint order, then the five fingertip links.
SEGMENT_LINKS: tuple[str, ...] = tuple(
    f"{f}_{s}" for f in FINGERS for s in ("proximal", "middle", "distal")
)
TIP_LINKS: tuple[str, ...] = tuple(f"{f}_tip" for f in FINGERS)

HAND_LENGTH_M = 0.19
# Buchholz et al. (1992) segment lengths as fractions of hand length.
# For the thumb the chain is metacarpal (CMC->MCP), proximal (MCP->IP), distal (IP->tip).
SEGMENT_FRACTIONS: dict[str, tuple[float, float, float]] = {
    "thumb": (0.251, 0.196, 0.158),
    "index": (0.245, 0.143, 0.097),
    "middle": (0.266, 0.170, 0.108),
    "ring": (0.244, 0.165, 0.107),
    "pinky": (0.204, 0.117, 0.093),
}
# Metacarpal lengths (wrist -> MCP) as fractions of hand length, same source.
METACARPAL_FRACTIONS: dict[str, float] = {
    "index": 0.463,
    "middle": 0.446,
    "ring": 0.421,
    "pinky": 0.414,
}
# Lateral MCP positions across a 0.08 m palm; the thumb's CMC sits low on the radial side.
MCP_X_M: dict[str, float] = {"index": 0.027, "middle": 0.009, "ring": -0.009, "pinky": -0.027}
THUMB_CMC_XYZ_M = (0.030, -0.012, 0.025)
# Thumb base: tilted 0.8 rad outward about y and turned -0.6 rad about z, so that its
# flexion sweeps across the palm rather than straight toward it.
THUMB_BASE_RPY = (0.0, 0.8, -0.6)
PALM_SIZE_M = (0.08, 0.024, 0.085)
SEGMENT_RADIUS_M = {"thumb": 0.0105, "index": 0.0085, "middle": 0.0088, "ring": 0.0083, "pinky": 0.0075}
SEGMENT_DENSITY_KG_M3 = 1100.0  # soft tissue and bone, roughly


@dataclass(frozen=True)
class FingerGeometry:
    name: str
    base_xyz: tuple[float, float, float]
    base_rpy: tuple[float, float, float]
    lengths: tuple[float, float, float]
    radius: float


def finger_geometry() -> list[FingerGeometry]:
    out = []
    for finger in FINGERS:
        lengths = tuple(round(HAND_LENGTH_M * f, 5) for f in SEGMENT_FRACTIONS[finger])
        if finger == "thumb":
            xyz, rpy = THUMB_CMC_XYZ_M, THUMB_BASE_RPY
        else:
            xyz = (MCP_X_M[finger], 0.0, round(HAND_LENGTH_M * METACARPAL_FRACTIONS[finger], 5))
            rpy = (0.0, 0.0, 0.0)
        out.append(FingerGeometry(finger, xyz, rpy, lengths, SEGMENT_RADIUS_M[finger]))  # type: ignore[arg-type]
    return out


def never_touching_pairs() -> tuple[tuple[str, str], ...]:
    """Link pairs of two fingers that cannot touch in any pose: without abduction each of the four
    fingers flexes in its own plane x = const, and two planes farther apart than the two radii keep
    every pair of their segments apart. The simulation skips these pairs."""
    fingers = {g.name: g for g in finger_geometry() if g.name != "thumb"}
    segments = ("proximal", "middle", "distal")
    out = []
    for a, b in ((a, b) for i, a in enumerate(fingers) for b in list(fingers)[i + 1 :]):
        if abs(fingers[a].base_xyz[0] - fingers[b].base_xyz[0]) > fingers[a].radius + fingers[b].radius:
            out += [(f"{a}_{s}", f"{b}_{t}") for s in segments for t in segments]
    return tuple(out)


def paper15_spec() -> HandSpec:
    """This hand as a `HandSpec`: the palm box, then each finger's three segments and its tip."""
    px, py, pz = PALM_SIZE_M
    links = [Link("palm", "box", size=PALM_SIZE_M, mass=0.4, inertia=(0.00026, 0.00045, 0.00023), com_z=pz / 2,
                  material="palm")]
    joints = []
    landmarks: list[tuple[str, tuple[float, float, float]]] = [("palm", (0.0, 0.0, 0.0))]
    for fg in finger_geometry():
        parent = "palm"
        origin_xyz, origin_rpy = fg.base_xyz, fg.base_rpy
        for kind, segment, length in zip(JOINT_KINDS, ("proximal", "middle", "distal"), fg.lengths, strict=True):
            link = f"{fg.name}_{segment}"
            links.append(Link(link, "segment", length=length, radius=fg.radius, distal=segment == "distal"))
            joints.append(Joint(f"{fg.name}_{kind}", parent, link, origin_xyz, origin_rpy, (1.0, 0.0, 0.0),
                                JOINT_LOWER, JOINT_UPPER))
            landmarks.append((link, (0.0, 0.0, 0.0)))
            parent, origin_xyz, origin_rpy = link, (0.0, 0.0, length), (0.0, 0.0, 0.0)
        tip = f"{fg.name}_tip"
        links.append(Link(tip, "tip", radius=fg.radius * 0.8, material="nail"))
        joints.append(Joint(f"{fg.name}_tip_joint", parent, tip, origin_xyz, (0.0, 0.0, 0.0), fixed=True))
        landmarks.append((tip, (0.0, 0.0, 0.0)))
    return HandSpec(
        name="paper15", robot_name="sila_hand", root="palm", links=tuple(links), joints=tuple(joints),
        landmarks=tuple(landmarks), kp=0.22, kd=0.87, max_force=100.0, never_touching=never_touching_pairs(),
        description="The paper's hand: 5 fingers x 3 flexion joints in [0, 2] rad, a fixed palm.",
    )


def generate_urdf() -> str:
    """Return the URDF text of the SiLa hand."""
    return paper15_spec().urdf()


ASSET_DIR = Path(__file__).resolve().parent / "hands" / "paper15"
URDF_PATH = ASSET_DIR / "paper15.urdf"


def write_urdf(path: Path = URDF_PATH) -> Path:
    path.write_text(generate_urdf())
    return path


if __name__ == "__main__":
    print(write_urdf())
