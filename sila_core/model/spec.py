"""A hand as data: its kinematic tree, link geometry, PD gains and named landmarks, and the URDF
written from them.

Every hand model SiLa simulates is a `HandSpec` (`sila_core.model.hands`). The URDF of each is
generated from its spec (`HandSpec.urdf()`), and a test checks each committed file equals that
output, so the spec is the one source of the model.

Links are capsule-shaped segments along their own +z (a cylinder with a sphere at the joint for
the eye, a capsule for contacts), boxes (a palm), small spheres (fingertips, knuckles between two
joint axes). Landmarks are MediaPipe Hands' 21 points, each a link origin plus an offset in that
link's frame, so any hand that has them can be read by a reader of human hands.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from sila_core.errors import ConfigError

# MediaPipe Hands' 21 landmarks, in its order.
LANDMARK_NAMES: tuple[str, ...] = (
    "wrist",
    "thumb_cmc", "thumb_mcp", "thumb_ip", "thumb_tip",
    "index_mcp", "index_pip", "index_dip", "index_tip",
    "middle_mcp", "middle_pip", "middle_dip", "middle_tip",
    "ring_mcp", "ring_pip", "ring_dip", "ring_tip",
    "pinky_mcp", "pinky_pip", "pinky_dip", "pinky_tip",
)  # fmt: skip
FINGERS: tuple[str, ...] = ("thumb", "index", "middle", "ring", "pinky")
LINK_SHAPES: tuple[str, ...] = ("segment", "box", "tip", "knuckle")
DENSITY_KG_M3 = 1100.0  # soft tissue and bone, roughly


@dataclass(frozen=True)
class Link:
    """One rigid body. `segment`: length along +z from its joint, radius, a capsule for contacts
    when `collides`; `box`: `size` (x, y, z) from z = 0 up, with an explicit mass and inertia;
    `tip`: a marker sphere of `radius`, negligible mass; `knuckle`: a sphere of `radius` that
    joins two joint axes, with mass but no contact shape."""

    name: str
    shape: str
    length: float = 0.0
    radius: float = 0.0
    size: tuple[float, float, float] = (0.0, 0.0, 0.0)
    mass: float = 0.0  # box only; other shapes take theirs from DENSITY_KG_M3
    inertia: tuple[float, float, float] = (0.0, 0.0, 0.0)  # box only: ixx, iyy, izz
    com_z: float = 0.0  # box only
    material: str = "skin"
    collides: bool = True
    distal: bool = False  # a segment whose capsule's round end stops at its tip

    def __post_init__(self) -> None:
        if self.shape not in LINK_SHAPES:
            raise ConfigError(f"link {self.name}: shape {self.shape!r}, expected one of {', '.join(LINK_SHAPES)}")
        if self.shape == "segment" and not (self.length > 0 and self.radius > 0):
            raise ConfigError(f"link {self.name}: a segment needs length > 0 and radius > 0")
        if self.shape == "box" and not (min(self.size) > 0 and self.mass > 0):
            raise ConfigError(f"link {self.name}: a box needs a positive size and mass")


@dataclass(frozen=True)
class Joint:
    """A revolute joint about `axis` in its child's frame (or a fixed one), with its origin in the
    parent's frame, limits in radians and the pose a motion starts from (`default`).

    `mimic` = (master, multiplier): a coupled joint, not in the joint vector, whose angle is
    multiplier x its master's (a revolute, uncoupled joint of the same hand); the simulator drives
    it from its master's target (URDF: `<mimic>`)."""

    name: str
    parent: str
    child: str
    xyz: tuple[float, float, float] = (0.0, 0.0, 0.0)
    rpy: tuple[float, float, float] = (0.0, 0.0, 0.0)
    axis: tuple[float, float, float] = (1.0, 0.0, 0.0)
    lower: float = 0.0
    upper: float = 0.0
    default: float = 0.0
    fixed: bool = False
    mimic: tuple[str, float] | None = None

    def __post_init__(self) -> None:
        if self.mimic is not None:
            if self.fixed:
                raise ConfigError(f"joint {self.name}: a fixed joint cannot follow another (mimic)")
            master, ratio = self.mimic if isinstance(self.mimic, tuple) and len(self.mimic) == 2 else (None, None)
            if not isinstance(master, str) or isinstance(ratio, bool) or not isinstance(ratio, (int, float)) \
                    or not math.isfinite(ratio) or ratio == 0:
                raise ConfigError(f"joint {self.name}: mimic {self.mimic!r}, expected (master joint, multiplier != 0)")
        if not self.fixed:
            if not (self.lower < self.upper):
                raise ConfigError(f"joint {self.name}: limits [{self.lower}, {self.upper}], expected lower < upper")
            if not (self.lower <= self.default <= self.upper):
                raise ConfigError(f"joint {self.name}: default {self.default} outside [{self.lower}, {self.upper}]")
            if abs(math.hypot(*self.axis) - 1.0) > 1e-9:
                raise ConfigError(f"joint {self.name}: axis {self.axis} is not a unit vector")


@dataclass(frozen=True)
class HandSpec:
    """A whole hand. `joints` are in URDF order (parent before child); the revolute ones, in that
    order, are the hand's joint vector everywhere (motions, actions, observations)."""

    name: str
    robot_name: str
    root: str
    links: tuple[Link, ...]
    joints: tuple[Joint, ...]
    landmarks: tuple[tuple[str, tuple[float, float, float]], ...]  # (link, offset), MediaPipe's order
    kp: float = 0.22
    kd: float = 0.87
    max_force: float = 100.0
    description: str = ""
    # Pairs of links that cannot touch in any pose; the simulation skips them.
    never_touching: tuple[tuple[str, str], ...] = ()
    # Fingers the hand does not have (not the thumb): their four landmarks are placeholders, all at
    # one point on the palm (`landmark_present` says which landmarks are real).
    absent_fingers: tuple[str, ...] = ()
    links_by_name: dict[str, Link] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        by_name = {link.name: link for link in self.links}
        if len(by_name) != len(self.links):
            raise ConfigError(f"hand {self.name}: link names repeat")
        object.__setattr__(self, "links_by_name", by_name)
        if self.root not in by_name:
            raise ConfigError(f"hand {self.name}: root link {self.root!r} is not one of its links")
        seen = {self.root}
        for j in self.joints:
            if j.parent not in seen:
                raise ConfigError(f"hand {self.name}: joint {j.name}'s parent {j.parent!r} comes after it or is unknown")
            if j.child not in by_name or j.child in seen:
                raise ConfigError(f"hand {self.name}: joint {j.name}'s child {j.child!r} is unknown or has two parents")
            seen.add(j.child)
        if seen != set(by_name):
            raise ConfigError(f"hand {self.name}: links {sorted(set(by_name) - seen)} hang from no joint")
        if len(self.landmarks) != len(LANDMARK_NAMES):
            raise ConfigError(f"hand {self.name}: {len(self.landmarks)} landmarks, expected {len(LANDMARK_NAMES)}")
        for link, _ in self.landmarks:
            if link not in by_name:
                raise ConfigError(f"hand {self.name}: landmark on unknown link {link!r}")
        names = [j.name for j in self.joints]
        if len(set(names)) != len(names):
            raise ConfigError(f"hand {self.name}: joint names repeat")
        by_joint = {j.name: j for j in self.joints}
        for j in self.joints:
            if j.mimic is None:
                continue
            master = by_joint.get(j.mimic[0])
            if master is None or master.fixed or master.mimic is not None or names.index(master.name) > names.index(j.name):
                raise ConfigError(f"hand {self.name}: joint {j.name} follows {j.mimic[0]!r}, expected an earlier "
                                  "revolute joint that follows none")
            ends = sorted((j.mimic[1] * master.lower, j.mimic[1] * master.upper))
            if ends[0] < j.lower - 1e-12 or ends[1] > j.upper + 1e-12:
                raise ConfigError(f"hand {self.name}: joint {j.name} follows {master.name} to [{ends[0]:.4g}, "
                                  f"{ends[1]:.4g}], outside its limits [{j.lower:.4g}, {j.upper:.4g}]")
        for finger in self.absent_fingers:
            if finger not in FINGERS[1:] or self.absent_fingers.count(finger) > 1:
                raise ConfigError(f"hand {self.name}: absent finger {finger!r}, expected one of {', '.join(FINGERS[1:])}")
            marks = self.landmarks[LANDMARK_NAMES.index(f"{finger}_mcp"):LANDMARK_NAMES.index(f"{finger}_tip") + 1]
            if len(set(marks)) != 1:
                raise ConfigError(f"hand {self.name}: the absent {finger}'s four landmarks must be one placeholder point")

    # ---- the joint vector -------------------------------------------------------------------
    @property
    def actuated(self) -> tuple[Joint, ...]:
        """The joints of the joint vector: revolute and coupled to none."""
        return tuple(j for j in self.joints if not j.fixed and j.mimic is None)

    @property
    def coupled(self) -> tuple[tuple[Joint, int, float], ...]:
        """Each coupled joint with its master's index in the joint vector and its multiplier."""
        index = {name: i for i, name in enumerate(self.joint_names)}
        return tuple((j, index[j.mimic[0]], float(j.mimic[1])) for j in self.joints if j.mimic is not None)

    def full_angles(self, angles: tuple[float, ...] | list[float]) -> dict[str, float]:
        """Every revolute joint's angle (coupled ones from their masters) by name."""
        out = dict(zip(self.joint_names, (float(a) for a in angles), strict=True))
        for j, master, ratio in self.coupled:
            out[j.name] = ratio * float(angles[master])
        return out

    @property
    def landmark_present(self) -> tuple[bool, ...]:
        """Per MediaPipe landmark: False for the placeholders of an absent finger."""
        return tuple(not any(n.startswith(f + "_") for f in self.absent_fingers) for n in LANDMARK_NAMES)

    @property
    def joint_names(self) -> tuple[str, ...]:
        return tuple(j.name for j in self.actuated)

    @property
    def num_joints(self) -> int:
        return len(self.actuated)

    @property
    def wrist_joints(self) -> tuple[int, ...]:
        """Indices in the joint vector of the wrist and forearm joints (none on a fixed palm)."""
        return tuple(i for i, n in enumerate(self.joint_names) if n.startswith(("wrist", "forearm")))

    @property
    def lower(self) -> tuple[float, ...]:
        return tuple(j.lower for j in self.actuated)

    @property
    def upper(self) -> tuple[float, ...]:
        return tuple(j.upper for j in self.actuated)

    @property
    def default(self) -> tuple[float, ...]:
        return tuple(j.default for j in self.actuated)

    @property
    def tip_links(self) -> tuple[str, ...]:
        """The five fingertip links (MediaPipe's landmarks 4, 8, 12, 16, 20), thumb first."""
        return tuple(self.landmarks[i][0] for i in (4, 8, 12, 16, 20))

    @property
    def segment_links(self) -> tuple[str, ...]:
        """Links with a contact shape or a segment, in joint order (the simulator reports their poses)."""
        return tuple(j.child for j in self.joints if self.links_by_name[j.child].shape == "segment")

    # ---- URDF -------------------------------------------------------------------------------
    def urdf(self) -> str:
        parts = [
            '<?xml version="1.0"?>\n',
            f"<!-- Generated from hand model {self.name!r} (sila_core.model.hands); do not edit by hand. -->\n"
            if self.name != "paper15" else
            "<!-- Generated by sila_core.model.hand.generate_urdf(); do not edit by hand. -->\n",
            f'<robot name="{self.robot_name}">\n',
            '  <material name="skin"><color rgba="0.93 0.76 0.64 1"/></material>\n',
            '  <material name="nail"><color rgba="0.98 0.86 0.82 1"/></material>\n',
            '  <material name="palm"><color rgba="0.88 0.70 0.58 1"/></material>\n',
            _link_urdf(self.links_by_name[self.root]),
        ]
        for j in self.joints:
            parts.append(_link_urdf(self.links_by_name[j.child]))
            parts.append(_joint_urdf(j))
        parts.append("</robot>\n")
        return "".join(parts)


def _fmt(values: tuple[float, ...]) -> str:
    return " ".join(f"{v:.5g}" for v in values)


def _cylinder_inertial(length: float, radius: float) -> str:
    mass = DENSITY_KG_M3 * math.pi * radius**2 * length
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


def _link_urdf(link: Link) -> str:
    if link.shape == "segment":
        # A cylinder from the joint along +z, with a sphere at the knuckle.
        geom = f'<cylinder radius="{link.radius:.5g}" length="{link.length:.5g}"/>'
        origin = f'<origin xyz="0 0 {link.length / 2:.5g}" rpy="0 0 0"/>'
        return (
            f'  <link name="{link.name}">\n'
            f"    <visual>\n      {origin}\n      <geometry>{geom}</geometry>\n"
            f'      <material name="{link.material}"/>\n    </visual>\n'
            f'    <visual>\n      <origin xyz="0 0 0" rpy="0 0 0"/>\n'
            f'      <geometry><sphere radius="{link.radius:.5g}"/></geometry>\n'
            f'      <material name="{link.material}"/>\n    </visual>\n'
            f"{_capsule_collision(link.length, link.radius, link.distal) if link.collides else ''}"
            f"{_cylinder_inertial(link.length, link.radius)}"
            f"  </link>\n"
        )
    if link.shape == "box":
        px, py, pz = link.size
        box = f'<geometry><box size="{px:.5g} {py:.5g} {pz:.5g}"/></geometry>'
        ixx, iyy, izz = link.inertia
        return (
            f'  <link name="{link.name}">\n'
            f'    <visual>\n      <origin xyz="0 0 {pz / 2:.5g}" rpy="0 0 0"/>\n'
            f'      {box}\n      <material name="{link.material}"/>\n    </visual>\n'
            + (f'    <collision>\n      <origin xyz="0 0 {pz / 2:.5g}" rpy="0 0 0"/>\n      {box}\n    </collision>\n'
               if link.collides else "")
            + f'    <inertial>\n      <origin xyz="0 0 {link.com_z:.5g}" rpy="0 0 0"/>\n      <mass value="{link.mass:.5g}"/>\n'
            f'      <inertia ixx="{ixx:.5g}" ixy="0" ixz="0" iyy="{iyy:.5g}" iyz="0" izz="{izz:.5g}"/>\n'
            "    </inertial>\n  </link>\n"
        )
    if link.shape == "tip":
        return (
            f'  <link name="{link.name}">\n'
            f'    <visual>\n      <origin xyz="0 0 0" rpy="0 0 0"/>\n'
            f'      <geometry><sphere radius="{link.radius:.5g}"/></geometry>\n'
            f'      <material name="{link.material}"/>\n    </visual>\n'
            f'    <inertial>\n      <origin xyz="0 0 0" rpy="0 0 0"/>\n      <mass value="0.0001"/>\n'
            f'      <inertia ixx="1e-9" ixy="0" ixz="0" iyy="1e-9" iyz="0" izz="1e-9"/>\n'
            f"    </inertial>\n  </link>\n"
        )
    # knuckle: a sphere's mass and inertia, so that two joint axes one after the other are stable.
    mass = DENSITY_KG_M3 * 4.0 / 3.0 * math.pi * link.radius**3
    i = 0.4 * mass * link.radius**2
    return (
        f'  <link name="{link.name}">\n'
        f'    <visual>\n      <origin xyz="0 0 0" rpy="0 0 0"/>\n'
        f'      <geometry><sphere radius="{link.radius:.5g}"/></geometry>\n'
        f'      <material name="{link.material}"/>\n    </visual>\n'
        f'    <inertial>\n      <origin xyz="0 0 0" rpy="0 0 0"/>\n      <mass value="{mass:.5g}"/>\n'
        f'      <inertia ixx="{i:.5g}" ixy="0" ixz="0" iyy="{i:.5g}" iyz="0" izz="{i:.5g}"/>\n'
        f"    </inertial>\n  </link>\n"
    )


def _joint_urdf(j: Joint) -> str:
    head = (
        f'  <joint name="{j.name}" type="{"fixed" if j.fixed else "revolute"}">\n'
        f'    <parent link="{j.parent}"/>\n    <child link="{j.child}"/>\n'
        f'    <origin xyz="{_fmt(j.xyz)}" rpy="{_fmt(j.rpy)}"/>\n'
    )
    if j.fixed:
        return head + "  </joint>\n"
    mimic = "" if j.mimic is None else f'    <mimic joint="{j.mimic[0]}" multiplier="{j.mimic[1]:.9g}" offset="0"/>\n'
    return (
        head + f'    <axis xyz="{_fmt(j.axis)}"/>\n'
        f'    <limit lower="{j.lower:.9g}" upper="{j.upper:.9g}" effort="100" velocity="20"/>\n'
        f'    <dynamics damping="0" friction="0"/>\n'
        f"{mimic}  </joint>\n"
    )
