"""`shadow`: the Shadow Dexterous Hand (right), from the kinematics Google DeepMind's MuJoCo
Menagerie publishes for it (`shadow_hand/right_hand.xml`, Apache-2.0; see this folder's README):
its joint axes, body offsets and limits; SiLa's own capsules for contact, sized to the links.

Frame, at every angle 0: the menagerie's wrist and palm frames, which are SiLa's (fingers up +z,
the palm facing -y, the thumb on the +x side); the root is the forearm, fixed, the wrist 0.213 m up
it. Joint names are the maker's (rh_FFJ3 -> `index_j3`, rh_WRJ1 -> `wrist_j1`), signs its own.

Each finger's distal joint J1 is coupled to its middle joint J2 (`mimic`, multiplier 1): one
tendon drives both in the real hand (the menagerie's fixed tendon J0 = J1 + J2), so the joint
vector has J2 and not J1, and the simulator drives J1 to J2's target.
"""

from __future__ import annotations

import math

from sila_core.model.spec import HandSpec, Joint, Link

# Menagerie's joint classes (radians): lower, upper.
RANGES: dict[str, tuple[float, float]] = {
    "wrist_y": (-0.523599, 0.174533),  # rh_WRJ2
    "wrist_x": (-0.698132, 0.488692),  # rh_WRJ1
    "thbase": (-1.0472, 1.0472),  # rh_THJ5
    "thproximal": (0.0, 1.22173),  # rh_THJ4
    "thhub": (-0.20944, 0.20944),  # rh_THJ3
    "thmiddle": (-0.698132, 0.698132),  # rh_THJ2
    "thdistal": (-0.261799, 1.5708),  # rh_THJ1
    "metacarpal": (0.0, 0.785398),  # rh_LFJ5
    "knuckle": (-0.349066, 0.349066),  # rh_*J4
    "proximal": (-0.261799, 1.5708),  # rh_*J3
    "middle_distal": (0.0, 1.5708),  # rh_*J2 and rh_*J1
}
FOREARM_XYZ_M = (0.0, -0.01, 0.21301)  # rh_wrist in rh_forearm, turned to the wrist's axes
WRIST_TO_PALM_M = 0.034
KNUCKLE_XYZ_M: dict[str, tuple[float, float, float]] = {  # rh_{ff,mf,rf}knuckle in rh_palm
    "index": (0.033, 0.0, 0.095), "middle": (0.011, 0.0, 0.099), "ring": (-0.011, 0.0, 0.095),
}
ABDUCTION_AXIS = {"index": (0.0, -1.0, 0.0), "middle": (0.0, -1.0, 0.0), "ring": (0.0, 1.0, 0.0), "pinky": (0.0, 1.0, 0.0)}
METACARPAL_XYZ_M = (-0.033, 0.0, 0.02071)  # rh_lfmetacarpal in rh_palm
METACARPAL_AXIS = (math.sin(math.radians(35.0)), 0.0, math.cos(math.radians(35.0)))  # the file's 0.573576 0 0.819152
METACARPAL_LENGTH_M = 0.06579
PROXIMAL_M, MIDDLE_M = 0.045, 0.025
# The distal phalanges' length to the fingertip: Shadow's published 26 mm (fingers) and 27.5 mm
# (thumb); the menagerie gives their meshes and centres of mass (13.1 mm and 14.6 mm out), no tip.
DISTAL_M, THUMB_DISTAL_M = 0.026, 0.0275
THUMB_BASE_XYZ_M = (0.034, -0.00858, 0.029)  # rh_thbase in rh_palm, turned 45 degrees about y
THUMB_PROXIMAL_M, THUMB_MIDDLE_M = 0.038, 0.032
FINGER_RADIUS_M = 0.009  # the menagerie's finger capsules
THUMB_RADIUS_M = 0.0105  # its thumb proximal capsule
PALM_SIZE_M = (0.084, 0.024, 0.088)  # across, thick, wrist-to-knuckle: its palm boxes' extent

X, Y = (1.0, 0.0, 0.0), (0.0, 1.0, 0.0)


def _joint(name: str, parent: str, child: str, kind: str, axis: tuple[float, float, float],
           xyz: tuple[float, float, float] = (0.0, 0.0, 0.0), rpy: tuple[float, float, float] = (0.0, 0.0, 0.0),
           mimic: tuple[str, float] | None = None) -> Joint:
    lo, hi = RANGES[kind]
    return Joint(name, parent, child, xyz, rpy, axis, lo, hi, 0.0, mimic=mimic)


def shadow_spec() -> HandSpec:
    links = [
        Link("forearm", "segment", length=FOREARM_XYZ_M[2], radius=0.03, collides=False),
        Link("carpus", "knuckle", radius=0.0135),
        # The menagerie's palm inertia, its principal axes turned 90 degrees about z into this frame.
        Link("palm", "box", size=PALM_SIZE_M, mass=0.3, inertia=(0.0003581, 0.0005287, 0.000191),
             com_z=0.035, material="palm"),
    ]
    joints = [
        _joint("wrist_j2", "forearm", "carpus", "wrist_y", Y, FOREARM_XYZ_M),
        _joint("wrist_j1", "carpus", "palm", "wrist_x", X, (0.0, 0.0, WRIST_TO_PALM_M)),
    ]
    landmarks: list[tuple[str, tuple[float, float, float]]] = [("palm", (0.0, 0.0, 0.0))]
    apart: list[tuple[str, str]] = []

    # The thumb: base rotation (J5) and abduction (J4) at the base, the hub (J3) and middle (J2)
    # joints, the distal (J1), turned -90 degrees about its z.
    links += [Link("thumb_base", "knuckle", radius=0.0065),
              Link("thumb_proximal", "segment", length=THUMB_PROXIMAL_M, radius=THUMB_RADIUS_M),
              Link("thumb_hub", "knuckle", radius=0.0055),
              Link("thumb_middle", "segment", length=THUMB_MIDDLE_M, radius=FINGER_RADIUS_M),
              Link("thumb_distal", "segment", length=THUMB_DISTAL_M, radius=FINGER_RADIUS_M, distal=True),
              Link("thumb_tip", "tip", radius=FINGER_RADIUS_M * 0.8, material="nail")]
    joints += [
        _joint("thumb_j5", "palm", "thumb_base", "thbase", (0.0, 0.0, -1.0), THUMB_BASE_XYZ_M, (0.0, math.pi / 4, 0.0)),
        _joint("thumb_j4", "thumb_base", "thumb_proximal", "thproximal", X),
        _joint("thumb_j3", "thumb_proximal", "thumb_hub", "thhub", X, (0.0, 0.0, THUMB_PROXIMAL_M)),
        _joint("thumb_j2", "thumb_hub", "thumb_middle", "thmiddle", (0.0, -1.0, 0.0)),
        _joint("thumb_j1", "thumb_middle", "thumb_distal", "thdistal", X, (0.0, 0.0, THUMB_MIDDLE_M),
               (0.0, 0.0, -math.pi / 2)),
        Joint("thumb_tip_joint", "thumb_distal", "thumb_tip", (0.0, 0.0, THUMB_DISTAL_M), fixed=True),
    ]
    landmarks += [("thumb_proximal", (0.0, 0.0, 0.0)), ("thumb_middle", (0.0, 0.0, 0.0)),
                  ("thumb_distal", (0.0, 0.0, 0.0)), ("thumb_tip", (0.0, 0.0, 0.0))]
    # The hub joint sits between the proximal and middle capsules, which overlap there (the
    # menagerie excludes that pair too); the proximal capsule starts inside the palm's edge.
    apart += [("thumb_proximal", "thumb_middle"), ("palm", "thumb_proximal")]

    for finger in ("index", "middle", "ring", "pinky"):
        knuckle = f"{finger}_knuckle"
        if finger == "pinky":
            # The little finger's metacarpal (LFJ5) cups the palm; it is part of the palm's shape,
            # without a contact shape of its own.
            links.append(Link("pinky_metacarpal", "segment", length=METACARPAL_LENGTH_M, radius=0.011, collides=False))
            joints.append(_joint("pinky_j5", "palm", "pinky_metacarpal", "metacarpal", METACARPAL_AXIS,
                                 METACARPAL_XYZ_M))
            parent, base = "pinky_metacarpal", (0.0, 0.0, METACARPAL_LENGTH_M)
        else:
            parent, base = "palm", KNUCKLE_XYZ_M[finger]
        links += [Link(knuckle, "knuckle", radius=FINGER_RADIUS_M * 0.5),
                  Link(f"{finger}_proximal", "segment", length=PROXIMAL_M, radius=FINGER_RADIUS_M),
                  Link(f"{finger}_middle", "segment", length=MIDDLE_M, radius=FINGER_RADIUS_M),
                  Link(f"{finger}_distal", "segment", length=DISTAL_M, radius=FINGER_RADIUS_M, distal=True),
                  Link(f"{finger}_tip", "tip", radius=FINGER_RADIUS_M * 0.8, material="nail")]
        joints += [
            _joint(f"{finger}_j4", parent, knuckle, "knuckle", ABDUCTION_AXIS[finger], base),
            _joint(f"{finger}_j3", knuckle, f"{finger}_proximal", "proximal", X),
            _joint(f"{finger}_j2", f"{finger}_proximal", f"{finger}_middle", "middle_distal", X, (0.0, 0.0, PROXIMAL_M)),
            _joint(f"{finger}_j1", f"{finger}_middle", f"{finger}_distal", "middle_distal", X, (0.0, 0.0, MIDDLE_M),
                   mimic=(f"{finger}_j2", 1.0)),
            Joint(f"{finger}_tip_joint", f"{finger}_distal", f"{finger}_tip", (0.0, 0.0, DISTAL_M), fixed=True),
        ]
        landmarks += [(f"{finger}_proximal", (0.0, 0.0, 0.0)), (f"{finger}_middle", (0.0, 0.0, 0.0)),
                      (f"{finger}_distal", (0.0, 0.0, 0.0)), (f"{finger}_tip", (0.0, 0.0, 0.0))]
        # The first segment meets the palm at its knuckle (a knuckle link between them).
        apart.append(("palm", f"{finger}_proximal"))
    return HandSpec(
        name="shadow", robot_name="shadow_hand_right", root="forearm", links=tuple(links), joints=tuple(joints),
        landmarks=tuple(landmarks), kp=0.22, kd=0.87, max_force=100.0, never_touching=tuple(apart),
        description="The Shadow Dexterous Hand: 24 joints (a 2-axis wrist, a 5-joint thumb, the little finger's "
                    "metacarpal), each finger's J1 coupled to its J2: 20 in the joint vector.",
    )
