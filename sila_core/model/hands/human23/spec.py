"""`human23`: a right hand with a human range of motion, built from the same anthropometry as
`paper15` (`sila_core.model.hand`) and the active ranges of motion in this folder's README.

Frame, at every angle 0: the forearm upright along +z from the elbow (the base, fixed) to the
wrist, the palm facing the viewer (-y), fingers up, thumb on the +x side; so a signer faces a
camera on -y. Joint signs: flexion bends toward the palm (positive about the local x axis, as on
`paper15`); wrist deviation and finger abduction are positive toward the thumb (radial); the
forearm's rotation is positive when the palm turns toward the thumb side.
"""

from __future__ import annotations

import math

from sila_core.model.hand import (
    FINGERS,
    HAND_LENGTH_M,
    MCP_X_M,
    METACARPAL_FRACTIONS,
    PALM_SIZE_M,
    SEGMENT_FRACTIONS,
    SEGMENT_RADIUS_M,
    THUMB_BASE_RPY,
    THUMB_CMC_XYZ_M,
)
from sila_core.model.spec import HandSpec, Joint, Link

FOREARM_LENGTH_M = 0.25  # elbow to wrist, an adult's
FOREARM_RADIUS_M = 0.028


def _deg(a: float) -> float:
    return math.radians(a)


# Active ranges (degrees), lower then upper, in this model's sign convention; sources in README.md.
RANGES_DEG: dict[str, tuple[float, float]] = {
    "forearm_rot": (-90.0, 90.0),  # pronation 80 + supination 80 (AAOS), centred on palm-out, +10 shoulder each way
    "wrist_flex": (-70.0, 80.0),  # extension 70, flexion 80 (AAOS)
    "wrist_dev": (-30.0, 20.0),  # ulnar 30, radial 20 (AAOS)
    "mcp_abd": (-20.0, 20.0),  # finger abduction/adduction about 20 each way
    "mcp": (-45.0, 90.0),  # hyperextension 45, flexion 90 (AAOS)
    "pip": (0.0, 100.0),  # flexion 100 (AAOS)
    "dip": (-10.0, 90.0),  # hyperextension 10, flexion 90 (AAOS)
    "thumb_cmc_abd": (-20.0, 70.0),  # abduction 70 (AAOS), 20 of adduction past the rest
    "thumb_cmc_flex": (-20.0, 115.0),  # extension 20 (AAOS); flexion to opposition (see README)
    "thumb_mcp": (-10.0, 50.0),  # flexion 50 (AAOS)
    "thumb_ip": (-20.0, 80.0),  # hyperextension 20, flexion 80 (AAOS)
}


def _joint(name: str, parent: str, child: str, kind: str, axis: tuple[float, float, float],
           xyz: tuple[float, float, float] = (0.0, 0.0, 0.0),
           rpy: tuple[float, float, float] = (0.0, 0.0, 0.0)) -> Joint:
    lo, hi = RANGES_DEG[kind]
    return Joint(name, parent, child, xyz, rpy, axis, _deg(lo), _deg(hi), 0.0)


X, Y, Z = (1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0)


def human23_spec() -> HandSpec:
    px, py, pz = PALM_SIZE_M
    links = [
        Link("elbow", "knuckle", radius=FOREARM_RADIUS_M * 0.5),
        Link("forearm", "segment", length=FOREARM_LENGTH_M, radius=FOREARM_RADIUS_M, collides=False),
        Link("carpus", "knuckle", radius=0.012),
        Link("palm", "box", size=PALM_SIZE_M, mass=0.4, inertia=(0.00026, 0.00045, 0.00023), com_z=pz / 2,
             material="palm"),
    ]
    joints = [
        _joint("forearm_rot", "elbow", "forearm", "forearm_rot", Z),
        _joint("wrist_flex", "forearm", "carpus", "wrist_flex", X, (0.0, 0.0, FOREARM_LENGTH_M)),
        _joint("wrist_dev", "carpus", "palm", "wrist_dev", Y),
    ]
    landmarks: list[tuple[str, tuple[float, float, float]]] = [("palm", (0.0, 0.0, 0.0))]
    no_contact: list[tuple[str, str]] = []
    for finger in FINGERS:
        lengths = [round(HAND_LENGTH_M * f, 5) for f in SEGMENT_FRACTIONS[finger]]
        radius = SEGMENT_RADIUS_M[finger]
        knuckle = f"{finger}_knuckle"
        links.append(Link(knuckle, "knuckle", radius=radius * 0.5))
        if finger == "thumb":
            segments = ("metacarpal", "proximal", "distal")
            kinds = ("thumb_cmc_flex", "thumb_mcp", "thumb_ip")
            names = ("thumb_cmc_flex", "thumb_mcp", "thumb_ip")
            joints.append(_joint("thumb_cmc_abd", "palm", knuckle, "thumb_cmc_abd", Y, THUMB_CMC_XYZ_M, THUMB_BASE_RPY))
        else:
            segments = ("proximal", "middle", "distal")
            kinds = ("mcp", "pip", "dip")
            names = (f"{finger}_mcp", f"{finger}_pip", f"{finger}_dip")
            base = (MCP_X_M[finger], 0.0, round(HAND_LENGTH_M * METACARPAL_FRACTIONS[finger], 5))
            joints.append(_joint(f"{finger}_mcp_abd", "palm", knuckle, "mcp_abd", Y, base))
        parent, origin = knuckle, (0.0, 0.0, 0.0)
        for segment, kind, name, length in zip(segments, kinds, names, lengths, strict=True):
            link = f"{finger}_{segment}"
            links.append(Link(link, "segment", length=length, radius=radius, distal=segment == "distal"))
            joints.append(_joint(name, parent, link, kind, X, origin))
            landmarks.append((link, (0.0, 0.0, 0.0)))
            parent, origin = link, (0.0, 0.0, length)
        # The first segment meets the palm at its knuckle, as it does on `paper15` where it is the
        # palm's child; here a knuckle link sits between them, so the pair is excluded by name.
        no_contact.append(("palm", f"{finger}_{segments[0]}"))
        tip = f"{finger}_tip"
        links.append(Link(tip, "tip", radius=radius * 0.8, material="nail"))
        joints.append(Joint(f"{finger}_tip_joint", parent, tip, origin, fixed=True))
        landmarks.append((tip, (0.0, 0.0, 0.0)))
    return HandSpec(
        name="human23", robot_name="human23", root="elbow", links=tuple(links), joints=tuple(joints),
        landmarks=tuple(landmarks), kp=0.22, kd=0.87, max_force=100.0, never_touching=tuple(no_contact),
        description="A human range of motion: finger abduction, thumb opposition, a two-axis wrist and forearm rotation.",
    )
