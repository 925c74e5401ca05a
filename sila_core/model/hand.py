"""The SiLa hand: 5 fingers x 3 single-axis revolute joints (15 DoF), fixed palm.

This module is the one canonical source of the model. `generate_urdf()` writes
`assets/sila_hand/sila_hand.urdf`; a test checks the committed file equals its output.

Frame: right hand, palm facing -y, fingers along +z, thumb on the +x side.
Flexion is positive rotation about each joint's local x axis, which bends the finger
toward the palm (-y). 0 rad = straight, 2 rad = fully bent.

Segment lengths are the proportions of hand length from Buchholz, Armstrong & Goldstein
(1992), "Anthropometric data for describing the kinematics of the human hand",
Ergonomics 35(3):261-273, scaled to a hand length of 0.19 m (adult mean).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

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


def _fmt(values: tuple[float, ...]) -> str:
    return " ".join(f"{v:.5g}" for v in values)


def _cylinder_inertial(length: float, radius: float) -> str:
    mass = SEGMENT_DENSITY_KG_M3 * math.pi * radius**2 * length
    ixx = mass * (3 * radius**2 + length**2) / 12.0
    izz = mass * radius**2 / 2.0
    return (
        f'    <inertial>\n      <origin xyz="0 0 {length / 2:.5g}" rpy="0 0 0"/>\n'
        f'      <mass value="{mass:.5g}"/>\n'
        f'      <inertia ixx="{ixx:.5g}" ixy="0" ixz="0" iyy="{ixx:.5g}" iyz="0" izz="{izz:.5g}"/>\n'
        f"    </inertial>\n"
    )


def _capsule_collision(length: float, radius: float, distal: bool) -> str:
    # A capsule: PyBullet's capsule contacts are exact (its margin is the radius), where a
    # cylinder's convex margin reports about a millimetre of false overlap. A proximal or middle
    # capsule runs joint to joint, its round ends overlapping the neighbour it is excluded from
    # colliding with; a distal capsule's round end stops at the fingertip.
    core = length - radius if distal else length
    return (
        f'    <collision>\n      <origin xyz="0 0 {core / 2:.5g}" rpy="0 0 0"/>\n'
        f'      <geometry><capsule radius="{radius:.5g}" length="{core:.5g}"/></geometry>\n    </collision>\n'
    )


def _segment_link(name: str, length: float, radius: float, material: str, distal: bool) -> str:
    # Each segment is a cylinder from the joint along +z, with a sphere at the knuckle.
    geom = f'<cylinder radius="{radius:.5g}" length="{length:.5g}"/>'
    origin = f'<origin xyz="0 0 {length / 2:.5g}" rpy="0 0 0"/>'
    return (
        f'  <link name="{name}">\n'
        f"    <visual>\n      {origin}\n      <geometry>{geom}</geometry>\n"
        f'      <material name="{material}"/>\n    </visual>\n'
        f'    <visual>\n      <origin xyz="0 0 0" rpy="0 0 0"/>\n'
        f'      <geometry><sphere radius="{radius:.5g}"/></geometry>\n'
        f'      <material name="{material}"/>\n    </visual>\n'
        f"{_capsule_collision(length, radius, distal)}"
        f"{_cylinder_inertial(length, radius)}"
        f"  </link>\n"
    )


def generate_urdf() -> str:
    """Return the URDF text of the SiLa hand."""
    px, py, pz = PALM_SIZE_M
    parts = [
        '<?xml version="1.0"?>\n',
        "<!-- Generated by sila_core.model.hand.generate_urdf(); do not edit by hand. -->\n",
        '<robot name="sila_hand">\n',
        '  <material name="skin"><color rgba="0.93 0.76 0.64 1"/></material>\n',
        '  <material name="nail"><color rgba="0.98 0.86 0.82 1"/></material>\n',
        '  <material name="palm"><color rgba="0.88 0.70 0.58 1"/></material>\n',
        '  <link name="palm">\n',
        f'    <visual>\n      <origin xyz="0 0 {pz / 2:.5g}" rpy="0 0 0"/>\n'
        f'      <geometry><box size="{px:.5g} {py:.5g} {pz:.5g}"/></geometry>\n'
        f'      <material name="palm"/>\n    </visual>\n',
        f'    <collision>\n      <origin xyz="0 0 {pz / 2:.5g}" rpy="0 0 0"/>\n'
        f'      <geometry><box size="{px:.5g} {py:.5g} {pz:.5g}"/></geometry>\n    </collision>\n',
        '    <inertial>\n      <origin xyz="0 0 0.0425" rpy="0 0 0"/>\n      <mass value="0.4"/>\n'
        '      <inertia ixx="0.00026" ixy="0" ixz="0" iyy="0.00045" iyz="0" izz="0.00023"/>\n'
        "    </inertial>\n",
        "  </link>\n",
    ]
    for fg in finger_geometry():
        parent = "palm"
        origin_xyz, origin_rpy = fg.base_xyz, fg.base_rpy
        for kind, segment, length in zip(JOINT_KINDS, ("proximal", "middle", "distal"), fg.lengths, strict=False):
            link = f"{fg.name}_{segment}"
            parts.append(_segment_link(link, length, fg.radius, "skin", segment == "distal"))
            parts.append(
                f'  <joint name="{fg.name}_{kind}" type="revolute">\n'
                f'    <parent link="{parent}"/>\n    <child link="{link}"/>\n'
                f'    <origin xyz="{_fmt(origin_xyz)}" rpy="{_fmt(origin_rpy)}"/>\n'
                f'    <axis xyz="1 0 0"/>\n'
                f'    <limit lower="{JOINT_LOWER:g}" upper="{JOINT_UPPER:g}" effort="100" velocity="20"/>\n'
                f'    <dynamics damping="0" friction="0"/>\n'
                f"  </joint>\n"
            )
            parent, origin_xyz, origin_rpy = link, (0.0, 0.0, length), (0.0, 0.0, 0.0)
        tip = f"{fg.name}_tip"
        parts.append(
            f'  <link name="{tip}">\n'
            f'    <visual>\n      <origin xyz="0 0 0" rpy="0 0 0"/>\n'
            f'      <geometry><sphere radius="{fg.radius * 0.8:.5g}"/></geometry>\n'
            f'      <material name="nail"/>\n    </visual>\n'
            f'    <inertial>\n      <origin xyz="0 0 0" rpy="0 0 0"/>\n      <mass value="0.0001"/>\n'
            f'      <inertia ixx="1e-9" ixy="0" ixz="0" iyy="1e-9" iyz="0" izz="1e-9"/>\n'
            f"    </inertial>\n  </link>\n"
            f'  <joint name="{fg.name}_tip_joint" type="fixed">\n'
            f'    <parent link="{parent}"/>\n    <child link="{tip}"/>\n'
            f'    <origin xyz="0 0 {fg.lengths[2]:.5g}" rpy="0 0 0"/>\n  </joint>\n'
        )
    parts.append("</robot>\n")
    return "".join(parts)


ASSET_DIR = Path(__file__).resolve().parent / "assets" / "sila_hand"
URDF_PATH = ASSET_DIR / "sila_hand.urdf"


def write_urdf(path: Path = URDF_PATH) -> Path:
    path.write_text(generate_urdf())
    return path


if __name__ == "__main__":
    print(write_urdf())
