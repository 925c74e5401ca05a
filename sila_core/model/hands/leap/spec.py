"""`leap`: the LEAP Hand (right), from the kinematics Google DeepMind's MuJoCo Menagerie publishes
for it (`leap_hand/right_hand.xml`, Apache-2.0; see this folder's README): its joint axes, body
offsets and limits; SiLa's own capsules for contact, sized to the links.

The menagerie's bodies are copied as they are (`BODIES`: position and quaternion in the parent
body, each joint about its body's -z); at every angle 0 each joint's axis and a point on it are
found in the palm's frame, and SiLa's links are laid between those points, each along its own +z
(a joint's point may slide along its axis: the kinematics are the same). The fingertips are the
farthest vertices of the menagerie's `tip` and `thumb_tip` meshes.

Frame, at every angle 0: SiLa's (fingers up +z, the palm facing -y, the thumb on the +x side; the
menagerie's palm x is SiLa's z, its y SiLa's x, its z SiLa's y), the origin at the wrist end of the
palm, fixed. The hand has no wrist and no little finger: the four little-finger landmarks are one
placeholder point on the palm's ulnar edge (`HandSpec.absent_fingers`). Joint names are the
menagerie's (if_mcp -> `index_mcp`), signs its own: each finger's `mcp` flexes, `rot` spreads.
"""

from __future__ import annotations

import numpy as np

from sila_core.model.spec import HandSpec, Joint, Link

# (body, parent body, position (m), quaternion w x y z) from right_hand.xml.
_BS_QUAT = (0.500003, 0.5, 0.5, -0.499997)
_PX_QUAT = (0.500003, -0.5, -0.499997, 0.5)
_MD_QUAT = (0.500003, 0.5, -0.5, 0.499997)
BODIES: dict[str, tuple[str, tuple[float, float, float], tuple[float, float, float, float]]] = {
    "if_bs": ("palm", (-0.007, 0.023, -0.0187), _BS_QUAT),
    "if_px": ("if_bs", (-0.0122, 0.0381, 0.0145), _PX_QUAT),
    "if_md": ("if_px", (0.015, 0.0143, -0.013), _MD_QUAT),
    "if_ds": ("if_md", (0.0, -0.0361, 0.0002), (1.0, 0.0, 0.0, 0.0)),
    "mf_bs": ("palm", (-0.0071, -0.0224, -0.0187), _BS_QUAT),
    "mf_px": ("mf_bs", (-0.0122, 0.0381, 0.0145), _PX_QUAT),
    "mf_md": ("mf_px", (0.015, 0.0143, -0.013), _MD_QUAT),
    "mf_ds": ("mf_md", (0.0, -0.0361, 0.0002), (1.0, 0.0, 0.0, 0.0)),
    "rf_bs": ("palm", (-0.00709, -0.0678, -0.0187), _BS_QUAT),
    "rf_px": ("rf_bs", (-0.0122, 0.0381, 0.0145), _PX_QUAT),
    "rf_md": ("rf_px", (0.015, 0.0143, -0.013), _MD_QUAT),
    "rf_ds": ("rf_md", (0.0, -0.03609, 0.0002), (1.0, 0.0, 0.0, 0.0)),
    "th_mp": ("palm", (-0.0693, -0.0012, -0.0216), (0.707109, 0.0, 0.707105, 0.0)),
    "th_bs": ("th_mp", (0.0, 0.0143, -0.013), _MD_QUAT),
    "th_px": ("th_bs", (0.0, 0.0145, -0.017), (0.707109, -0.707105, 0.0, 0.0)),
    "th_ds": ("th_px", (0.0, 0.0466, 0.0002), (1.32679e-06, 0.0, 0.0, 1.0)),
}
TIP_IN_DISTAL_M = {"finger": (0.0, -0.050, 0.0145), "thumb": (0.0, -0.062, -0.0145)}  # the tip meshes' far ends
# Joint ranges (radians) of the menagerie's classes.
RANGES: dict[str, tuple[float, float]] = {
    "mcp": (-0.314, 2.23), "rot": (-1.047, 1.047), "pip": (-0.506, 1.885), "dip": (-0.366, 2.042),
    "cmc": (-0.349, 2.094), "axl": (-0.349, 2.094), "thumb_mcp": (-0.47, 2.443), "ipl": (-1.34, 1.88),
}
FINGERS = {"index": "if", "middle": "mf", "ring": "rf"}
RADIUS_M = 0.011  # the fingers' 22 mm thickness (its phalanx boxes)
# The palm's collision boxes span menagerie x -0.100 to 0.002, y -0.095 to 0.021, z -0.0345 to
# 0.0115; SiLa's box stops short of the finger joints (x -0.012).
PALM_LOW = np.array([-0.095, -0.0345, -0.100])  # SiLa x, y, z (menagerie y, z, x)
PALM_SIZE_M = (0.116, 0.046, 0.088)
# menagerie (x, y, z) -> SiLa: x = y, y = z, z = x.
_TO_SILA = np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [1.0, 0.0, 0.0]])


def _quat(w: float, x: float, y: float, z: float) -> np.ndarray:
    n = np.sqrt(w * w + x * x + y * y + z * z)
    w, x, y, z = w / n, x / n, y / n, z / n
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ])


def _bodies() -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """Each body's rotation and origin in SiLa's palm frame (origin at PALM_LOW's centre) at angle 0."""
    centre = PALM_LOW + np.array([PALM_SIZE_M[0] / 2, PALM_SIZE_M[1] / 2, 0.0])
    out = {"palm": (_TO_SILA, -centre)}
    for name, (parent, pos, quat) in BODIES.items():
        r, o = out[parent]
        # Every quaternion of the file is a right-angle turn up to its rounding (0.500003, 1.32679e-06).
        turn = np.round(_quat(*quat), 3)
        out[name] = (r @ turn, o + r @ np.array(pos))
    return out


def _rpy(m: np.ndarray) -> tuple[float, float, float]:
    """URDF's roll, pitch, yaw of a rotation R = Rz(yaw) Ry(pitch) Rx(roll)."""
    pitch = float(np.arcsin(-np.clip(m[2, 0], -1.0, 1.0)))
    return float(np.arctan2(m[2, 1], m[2, 2])), pitch, float(np.arctan2(m[1, 0], m[0, 0]))


def _frame(z: np.ndarray, x_hint: np.ndarray) -> np.ndarray:
    z = z / np.linalg.norm(z)
    x = x_hint - np.dot(x_hint, z) * z
    x /= np.linalg.norm(x)
    return np.column_stack([x, np.cross(z, x), z])


def _on_axis(body: tuple[np.ndarray, np.ndarray], near: np.ndarray) -> np.ndarray:
    """The point of a body's joint axis (its -z through its origin) nearest to `near`."""
    r, o = body
    a = r[:, 2]
    return o + np.dot(near - o, a) * a


def _r(v: np.ndarray) -> tuple[float, float, float]:
    return tuple(round(float(c), 6) for c in v)  # type: ignore[return-value]


def _chain(joints: list[Joint], links: list[Link], names: list[tuple[str, str, str]],
           points: list[np.ndarray], axes: list[np.ndarray], tip: np.ndarray, flex: np.ndarray) -> None:
    """SiLa joints along a chain of joint points: link k from points[k] to the next point (or the
    tip), its +z along it (a knuckle, of no length, along the next link), its x along the flexion
    axis `flex`; names[k] = (joint, child link, range)."""
    parent, parent_r, parent_o = "palm", np.eye(3), np.zeros(3)
    ends = [*points[1:], tip]
    for k, ((joint, child, kind), start, axis) in enumerate(zip(names, points, axes, strict=True)):
        toward = next(e for e in ends[k:] if np.linalg.norm(e - start) > 1e-9)
        r = _frame(toward - start, flex)
        links.append(_link(child, float(np.linalg.norm(ends[k] - start))))
        lo, hi = RANGES[kind]
        joints.append(Joint(joint, parent, child, _r(parent_r.T @ (start - parent_o)), _r(_rpy(parent_r.T @ r)),
                            _unit(r.T @ axis), lo, hi, 0.0))
        parent, parent_r, parent_o = child, r, start
    finger = names[0][1].split("_")[0]
    links.append(Link(f"{finger}_tip", "tip", radius=RADIUS_M * 0.8, material="nail"))
    joints.append(Joint(f"{finger}_tip_joint", parent, f"{finger}_tip", _r(parent_r.T @ (tip - parent_o)), fixed=True))


def _unit(v: np.ndarray) -> tuple[float, float, float]:
    v = np.where(np.abs(v) < 1e-9, 0.0, v)
    return tuple(float(c) for c in v / np.linalg.norm(v))  # type: ignore[return-value]


def _link(name: str, length: float) -> Link:
    if name.endswith("_knuckle"):
        return Link(name, "knuckle", radius=RADIUS_M * 0.5)
    return Link(name, "segment", length=round(length, 6), radius=RADIUS_M, distal=name.endswith("_distal"))


def leap_spec() -> HandSpec:
    b = _bodies()
    links = [Link("palm", "box", size=PALM_SIZE_M, mass=0.237, inertia=(0.000407, 0.000305, 0.000181),
                  com_z=PALM_SIZE_M[2] / 2, material="palm")]
    joints: list[Joint] = []
    landmarks: list[tuple[str, tuple[float, float, float]]] = [("palm", (0.0, 0.0, 0.0))]
    # The thumb: cmc and axl axes meet (a universal joint; a knuckle link between them), then mcp, ipl.
    mp, bs, px, ds = (b[f"th_{s}"] for s in ("mp", "bs", "px", "ds"))
    tip = ds[1] + ds[0] @ np.array(TIP_IN_DISTAL_M["thumb"])
    base = _on_axis(mp, bs[1])
    points = [base, base, _on_axis(px, base), _on_axis(ds, base)]
    axes = [-mp[0][:, 2], -bs[0][:, 2], -px[0][:, 2], -ds[0][:, 2]]
    # The thumb's frames have x along its mcp's axis (its flexion).
    _chain(joints, links, [("thumb_cmc", "thumb_knuckle", "cmc"), ("thumb_axl", "thumb_metacarpal", "axl"),
                           ("thumb_mcp", "thumb_proximal", "thumb_mcp"), ("thumb_ipl", "thumb_distal", "ipl")],
           points, axes, tip, axes[2])
    landmarks += [("thumb_metacarpal", (0.0, 0.0, 0.0)), ("thumb_proximal", (0.0, 0.0, 0.0)),
                  ("thumb_distal", (0.0, 0.0, 0.0)), ("thumb_tip", (0.0, 0.0, 0.0))]
    apart = [("palm", "thumb_metacarpal"), ("palm", "thumb_proximal")]
    for finger, short in FINGERS.items():
        bs, px, md, ds = (b[f"{short}_{s}"] for s in ("bs", "px", "md", "ds"))
        tip = ds[1] + ds[0] @ np.array(TIP_IN_DISTAL_M["finger"])
        # The flexion axis' point level with the spread axis, then the spread axis' point level with
        # that (the two axes' common perpendicular), the pip's and dip's in the same plane.
        mcp = _on_axis(bs, px[1])
        rot = _on_axis(px, mcp)
        points = [mcp, rot, _on_axis(md, rot), _on_axis(ds, rot)]
        axes = [-bs[0][:, 2], -px[0][:, 2], -md[0][:, 2], -ds[0][:, 2]]
        _chain(joints, links, [(f"{finger}_mcp", f"{finger}_base", "mcp"), (f"{finger}_rot", f"{finger}_proximal", "rot"),
                               (f"{finger}_pip", f"{finger}_middle", "pip"), (f"{finger}_dip", f"{finger}_distal", "dip")],
               points, axes, tip, axes[0])
        landmarks += [(f"{finger}_base", (0.0, 0.0, 0.0)), (f"{finger}_middle", (0.0, 0.0, 0.0)),
                      (f"{finger}_distal", (0.0, 0.0, 0.0)), (f"{finger}_tip", (0.0, 0.0, 0.0))]
        # The spread joint's link is 15 mm long, less than two radii: the capsules on either side
        # of it overlap at every angle, as the parts of one knuckle.
        apart += [("palm", f"{finger}_base"), (f"{finger}_base", f"{finger}_middle")]
    # No little finger: one placeholder point, fixed on the palm's ulnar edge at the knuckles' height.
    ring_base = next(j for j in joints if j.name == "ring_mcp").xyz
    links.append(Link("pinky_tip", "tip", radius=RADIUS_M * 0.5, material="palm"))
    joints.append(Joint("pinky_tip_joint", "palm", "pinky_tip", (-PALM_SIZE_M[0] / 2, 0.0, ring_base[2]), fixed=True))
    landmarks += [("pinky_tip", (0.0, 0.0, 0.0))] * 4
    return HandSpec(
        name="leap", robot_name="leap_hand_right", root="palm", links=tuple(links), joints=tuple(joints),
        landmarks=tuple(landmarks), kp=0.22, kd=0.87, max_force=100.0, never_touching=tuple(apart),
        absent_fingers=("pinky",),
        description="The LEAP Hand: 16 joints, three fingers (flexion, then spread, at the knuckle) and a thumb; "
                    "no wrist and no little finger.",
    )
