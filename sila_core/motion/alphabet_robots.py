"""The ASL manual alphabet on the robot hands (`shadow`, `leap`), retargeted from `human23`'s.

Each of `human23`'s 36 entries (`sila_core.motion.alphabet_human23`) is taken to the robot by
`sila_core.model.retarget.Retargeter` (fingertip, knuckle and pinch vectors; from the robot's
default pose and from the middle of its joint ranges, the better fit kept: from the default alone
LEAP's thumb stays out to the side in B), then by `ContactModel(robot).project` to the nearest pose where no two links overlap
deeper than 0.5 mm and the letter's contact pairs touch, where the robot has both links, and
rounded to 1e-3 rad. The computation takes a minute or two per robot, so its result is a committed
file per robot, `sila_core/motion/robot_alphabets/<robot>.json`, which `alphabet("shadow")` and
`alphabet("leap")` load:

    python -m sila_core.motion.alphabet_robots            # rewrite both files
    python -m sila_core.motion.alphabet_robots shadow     # one robot

Links are matched by name, but for the thumb of a hand whose thumb links are proximal, middle and
distal (Shadow's, `paper15`'s): there human23's metacarpal is the proximal and its proximal the
middle (the segments between the same landmarks). A contact on a link the robot lacks (LEAP's
little finger) is not kept.

Each entry says whether the letter is legible on the robot and, where not, why, from what was
measured on its shape (`measure`):

- handshape: the robot's fingertips, in its palm frame from its wrist landmark and divided by the
  hands' size ratio (`Retargeter.scale`), against each of `human23`'s handshapes (the same
  fingers): a shape nearer another letter's handshape than its own is not legible; the reason
  names the finger furthest off and which of its joints sit at a limit (range), or that none do
  (a joint the robot lacks: Shadow's J1 follows its J2);
- contacts: each of the letter's contact pairs, made (surfaces within 0.5 mm) or not, or a link the
  robot lacks;
- orientation: the palm's rotation in the robot's root frame, nearest which of `human23`'s
  orientations (`ORIENTATIONS`): G, H (sideways) and P, Q (down) need a forearm rotation and a
  wrist flexion the robots lack;
- a missing finger: a finger the robot lacks that is straight in human23's shape (its tip at least
  `EXTENDED` of the finger's length from its knuckle), as I, Y, B or 5's little finger;
- movement: on a robot with a wrist (Shadow), J and Z move: the letter's handshape is held while the
  wrist passes through key poses fitted (`fit_movement`) so that the tracing fingertip (J's pinky,
  Z's index) draws human23's stroke relative to where it starts, as the viewer sees it (the root
  frame's x and z; depth weighs a fifth), within the wrist's limits. The movement is legible when
  that stroke is within `MOVEMENT_TOLERANCE` (RMS, human23's size) of human23's, the distance that
  keeps two handshapes apart. Without a wrist (LEAP) J and Z are held as I and 1 without it; the
  reason gives how far, retargeted frame by frame, the robot's palm misses the movement's
  orientations.

Twins: the ASL twins of human23 (0/O, 2/V, 6/W, 9/F) and, on a robot, entries whose angles come
out the same as an earlier letter's (G and Q on LEAP, which has no wrist; J and I): one class for
the template read-out (`sila_core.motion.readout`), as `paper15`'s twins.
"""

from __future__ import annotations

import hashlib
import json
import math
from dataclasses import dataclass, field
from functools import cache
from pathlib import Path

import numpy as np
from scipy.optimize import least_squares

from sila_core.errors import ConfigError
from sila_core.model.hands import hand_model, urdf_path
from sila_core.model.kinematics import HandKinematics
from sila_core.model.retarget import RetargetConfig, Retargeter
from sila_core.model.spec import FINGERS, LANDMARK_NAMES
from sila_core.motion import alphabet_human23 as h23
from sila_core.motion.handshapes import ASL_SOURCE, key_path, key_poses, lookup

ROBOTS = ("shadow", "leap")
SOURCE = h23.HAND
FORMAT = "sila-robot-alphabet"
VERSION = 2
TABLE_DIR = Path(__file__).resolve().parent / "robot_alphabets"
ROUND = 1e-3  # rad: the stored angles' resolution
CONTACT_GAP = 0.5e-3  # m: a contact is made when its surfaces are at most this far apart
MAX_OVERLAP = 0.5e-3  # m: the deepest overlap a stored shape may have
EXTENDED = 0.95  # a finger whose tip is this fraction of its length from its knuckle is straight, shown
# (on human23 the straight ones are at 1.0, the most open curved one, C's little finger, at 0.86)
MOVEMENT_FRAMES = 9  # frames of a movement path retargeted to measure it
MOVEMENT_SAMPLES = 8  # samples per stroke of a movement when its key poses are fitted
MOVEMENT_TOLERANCE = 20.0  # mm RMS, human23's size: the tracer's stroke against human23's
MOVEMENT_DEPTH_WEIGHT = 0.2  # the weight of the stroke's depth (toward the viewer) in the fit
MOVEMENT_REGULARISATION = 1e-3  # m per rad: keeps the wrist's key poses near zero where the stroke allows
TIP_INDEX = {f: LANDMARK_NAMES.index(f"{f}_tip") for f in FINGERS}
MCP_INDEX = {f: LANDMARK_NAMES.index(f"{f}_mcp") for f in FINGERS}


def table_path(robot: str) -> Path:
    return TABLE_DIR / f"{robot}.json"


def link_name(hand: str, link: str) -> str | None:
    """The hand's link for one of human23's links, or None where the hand lacks it."""
    spec = hand_model(hand)
    names = spec.links_by_name
    if "thumb_middle" in names and "thumb_metacarpal" not in names:
        link = {"thumb_metacarpal": "thumb_proximal", "thumb_proximal": "thumb_middle"}.get(link, link)
    finger = link.split("_")[0]
    if finger in spec.absent_fingers or link not in names:
        return None
    return link


@dataclass(frozen=True)
class RobotMovement:
    """A movement letter on a robot: its handshape held while `joints` (the wrist's) pass through
    `waypoints` after the shape's own values, a minimum-jerk stroke each."""

    shape: str  # the letter whose hand it holds
    joints: tuple[int, ...]  # indices into the robot's joint vector
    waypoints: np.ndarray  # (K, len(joints)) radians
    tracer: str  # the fingertip that draws the letter
    description: str

    def key_poses(self, angles: np.ndarray) -> np.ndarray:
        """(K + 1, n): the held pose `angles`, then each waypoint's, the hand held as it is."""
        return key_poses(angles, self.joints, self.waypoints)


@dataclass(frozen=True)
class RobotShape:
    """One letter on a robot hand: its angles, its contacts and whether (and why not) it is legible."""

    name: str
    angles: np.ndarray  # (n,) the robot's joint vector, radians
    description: str
    contacts: tuple[tuple[str, str], ...] = ()  # the robot's link pairs kept touching
    twin_of: str | None = None  # the letter it shares its shape with (ASL's twins, or the same angles here)
    twin_reason: str = ""
    legible: bool = True
    not_legible: tuple[str, ...] = ()  # why not, from `measured`
    measured: dict = field(default_factory=dict)
    movement: RobotMovement | None = None  # J and Z on a robot with a wrist
    source: str = ASL_SOURCE

    @property
    def reads_as(self) -> str:
        return self.twin_of or self.name


# ---- measurement -------------------------------------------------------------------------------

@cache
def _kin(hand: str) -> HandKinematics:
    return HandKinematics(hand=hand)


@cache
def hand_scale(hand: str) -> float:
    """The hand's size over human23's (wrist to middle fingertip at the default pose), as the
    retargeter scales."""
    if hand == SOURCE:
        return 1.0
    return Retargeter(RetargetConfig(robot=hand, source=SOURCE)).scale if hand in ROBOTS else _size(hand) / _size(SOURCE)


def _size(hand: str) -> float:
    marks = _kin(hand).landmarks(np.array(hand_model(hand).default))
    return float(np.linalg.norm(marks[TIP_INDEX["middle"]] - marks[0]))


def palm_rotation(hand: str, angles: np.ndarray) -> np.ndarray:
    return _kin(hand).frame(np.asarray(angles, dtype=np.float64), "palm")[0]


def shape_points(hand: str, angles: np.ndarray) -> np.ndarray:
    """(21, 3) landmarks in the palm frame from the wrist landmark, divided by the hand's scale
    (human23's size): the handshape, whatever the wrist does."""
    q = np.asarray(angles, dtype=np.float64)
    marks = _kin(hand).landmarks(q)
    return (marks - marks[0]) @ palm_rotation(hand, q) / hand_scale(hand)


def present_fingers(hand: str) -> tuple[str, ...]:
    return tuple(f for f in FINGERS if f not in hand_model(hand).absent_fingers)


def _angle_deg(a: np.ndarray, b: np.ndarray) -> float:
    r = a.T @ b
    return float(np.degrees(np.arccos(np.clip((np.trace(r) - 1.0) / 2.0, -1.0, 1.0))))


@cache
def _human_handshapes() -> dict[str, np.ndarray]:
    """human23's distinct handshapes (hand joints, the wrist apart): first letter -> (21, 3) points."""
    out: dict[str, np.ndarray] = {}
    seen: dict[bytes, str] = {}
    for name, s in h23.ALPHABET.items():
        key = np.round(s.angles[3:], 6).tobytes()
        if key not in seen:
            seen[key] = name
            out[name] = shape_points(SOURCE, s.angles)
    return out


def _own_handshape(letter: str) -> str:
    key = np.round(h23.ALPHABET[letter].angles[3:], 6).tobytes()
    return next(n for n in _human_handshapes() if np.round(h23.ALPHABET[n].angles[3:], 6).tobytes() == key)


@cache
def _orientation_rotations() -> dict[str, np.ndarray]:
    out = {}
    for name, (wrist, _) in h23.ORIENTATIONS.items():
        q = np.zeros(h23.NUM_JOINTS)
        q[:3] = wrist
        out[name] = palm_rotation(SOURCE, q)
    return out


def _extended(hand: str, finger: str, points: np.ndarray) -> bool:
    """Whether the finger's tip is at least EXTENDED of its length from its knuckle."""
    a, tip = MCP_INDEX[finger], TIP_INDEX[finger]
    chain = points[a:tip + 1]
    length = np.linalg.norm(np.diff(shape_points(hand, np.array(hand_model(hand).default))[a:tip + 1], axis=0), axis=1).sum()
    return bool(np.linalg.norm(chain[-1] - chain[0]) >= EXTENDED * length)


def _range_text(hand: str) -> str:
    spec = hand_model(hand)
    wrist = [spec.actuated[i] for i in spec.wrist_joints]
    if not wrist:
        return "the robot has no wrist or forearm joint"
    ranges = ", ".join(f"{j.name} {math.degrees(j.lower):.0f} to {math.degrees(j.upper):.0f} deg" for j in wrist)
    forearm = any(j.name.startswith("forearm") for j in wrist)
    return f"the robot's wrist: {ranges}{'' if forearm else ', no forearm rotation'}"


def measure(hand: str, letter: str, angles: np.ndarray, model) -> dict:  # noqa: ANN001 (a ContactModel of `hand`)
    """What decides a shape's legibility on a hand, against human23's shape of `letter`: the
    fingertip RMS (mm, palm frame, human23's size), the nearest human23 handshape, each of the
    letter's contacts (surface distance, mm, or None where the hand lacks a link), the palm's
    orientation and the deepest overlap (mm)."""
    human = h23.ALPHABET[letter]
    q = np.asarray(angles, dtype=np.float64)
    fingers = present_fingers(hand)
    tips = [TIP_INDEX[f] for f in fingers]
    pts = shape_points(hand, q)
    lib = _human_handshapes()
    own = _own_handshape(letter)
    dist = {n: float(1e3 * np.sqrt(((pts[tips] - p[tips]) ** 2).sum(axis=1).mean())) for n, p in lib.items()}
    nearest = min(dist, key=dist.get)
    per_finger = {f: float(1e3 * np.linalg.norm(pts[TIP_INDEX[f]] - lib[own][TIP_INDEX[f]])) for f in fingers}
    gaps: dict[str, float | None] = {}
    for a, b in human.contacts:
        la, lb = link_name(hand, a), link_name(hand, b)
        gaps[f"{a}+{b}"] = None if la is None or lb is None else round(1e3 * float(model.distances(q, ((la, lb),))[0]), 3)
    rot = palm_rotation(hand, q)
    orients = {n: _angle_deg(r, rot) for n, r in _orientation_rotations().items()}
    return {
        "tip_rms_mm": round(dist[own], 2),
        "tip_error_mm": {f: round(v, 2) for f, v in per_finger.items()},
        "nearest_handshape": nearest,
        "nearest_handshape_mm": round(dist[nearest], 2),
        "contact_gaps_mm": gaps,
        "orientation_deg": round(_angle_deg(h23.palm_rotation(human.angles), rot), 1),
        "nearest_orientation": min(orients, key=orients.get),
        "deepest_mm": round(1e3 * model.deepest(q), 3),
    }


def verdict(hand: str, letter: str, angles: np.ndarray, m: dict, movement_miss_deg: float | None = None,
            moves: bool = False) -> list[str]:
    """Why the shape is not legible on the hand (empty: legible), from `measure`'s facts; `moves`:
    the hand makes the letter's movement (human23's J and Z), else it is a reason."""
    from sila_core.sim.contact import _FAR  # the contact model's farthest reading
    human = h23.ALPHABET[letter]
    spec = hand_model(hand)
    q = np.asarray(angles, dtype=np.float64)
    reasons = []
    human_pts = shape_points(SOURCE, human.angles)
    for f in spec.absent_fingers:
        if _extended(SOURCE, f, human_pts):
            reasons.append(f"missing finger: the {f} is extended in human23's {letter}, and {hand} has no {f}")
    own = _own_handshape(letter)
    if m["nearest_handshape"] != own:
        worst = max(m["tip_error_mm"], key=m["tip_error_mm"].get)
        limited = [f"{j} at {'its lower' if abs(v - lo) < 1e-3 else 'its upper'} limit ({math.degrees(v):.0f} deg)"
                   for j, v, lo, hi in zip(spec.joint_names, q, spec.lower, spec.upper, strict=True)
                   if j.startswith(worst) and (abs(v - lo) < 1e-3 or abs(v - hi) < 1e-3)]
        why = ", ".join(limited) if limited else "none of its joints at a limit" + (
            " (its J1 follows its J2)" if spec.coupled and worst != "thumb" else "")
        fit = m.get("fit_tip_error_mm", {}).get(worst)
        before = "" if fit is None else f" ({fit:.0f} mm as retargeted, before the contact projection)"
        reasons.append(f"handshape: nearest human23's {m['nearest_handshape']} ({m['nearest_handshape_mm']:.1f} mm RMS) "
                       f"before its own {own} ({m['tip_rms_mm']:.1f} mm); the {worst} tip {m['tip_error_mm'][worst]:.0f} mm "
                       f"off{before}, {why}")
    for pair, gap in m["contact_gaps_mm"].items():
        if gap is None:
            reasons.append(f"contact {pair}: {hand} has no such link")
        elif gap > 1e3 * CONTACT_GAP:
            far = gap >= 1e3 * _FAR - 1e-6  # the contact model reads no closer than this as this
            reasons.append(f"contact {pair} not made: {'at least ' if far else ''}{gap:.1f} mm apart")
    if m["nearest_orientation"] != human.orientation:
        reasons.append(f"orientation: the palm {m['orientation_deg']:.0f} deg from human23's '{human.orientation}' "
                       f"({h23.ORIENTATIONS[human.orientation][1]}), nearest '{m['nearest_orientation']}'; {_range_text(hand)}")
    if moves and m.get("movement_stroke_mm", 0.0) > MOVEMENT_TOLERANCE:  # human23 draws its own strokes
        reasons.append(f"movement: the {human.movement.tracer} draws {letter} {m['movement_stroke_mm']:.0f} mm RMS "
                       f"from human23's stroke ({m['movement_extent_mm']:.0f} mm across) in the viewer's plane, "
                       f"more than {MOVEMENT_TOLERANCE:.0f} mm; {_range_text(hand)}")
    if human.movement is not None and not moves:
        miss = "" if movement_miss_deg is None else (
            f"; retargeted frame by frame, the palm misses the movement's by up to {movement_miss_deg:.0f} deg")
        reasons.append(f"movement: held as {human.movement.shape}'s handshape without its movement{miss}")
    return reasons


# ---- building ----------------------------------------------------------------------------------

def inputs_digest(robot: str) -> str:
    """sha256 of what a robot's table is made from: human23's alphabet, both URDFs, the settings."""
    h = hashlib.sha256()
    for name, s in h23.ALPHABET.items():
        h.update(f"{name}:{np.round(s.angles, 6).tolist()}:{s.contacts}:{s.orientation}:{s.twin_of}\n".encode())
    for hand in (SOURCE, robot):
        h.update(urdf_path(hand).read_bytes())
    h.update(repr((RetargetConfig(robot=robot, source=SOURCE), ROUND, CONTACT_GAP, MAX_OVERLAP, EXTENDED,
                   MOVEMENT_FRAMES, MOVEMENT_SAMPLES, MOVEMENT_TOLERANCE, MOVEMENT_DEPTH_WEIGHT,
                   MOVEMENT_REGULARISATION, VERSION)).encode())
    return h.hexdigest()


def _round_within(q: np.ndarray, lower: np.ndarray, upper: np.ndarray) -> np.ndarray:
    # Rounded inside the limits (a limit rounded outward would leave the range).
    return np.clip(np.round(q / ROUND) * ROUND, np.ceil(lower / ROUND - 1e-9) * ROUND, np.floor(upper / ROUND + 1e-9) * ROUND)


def retarget(retargeter: Retargeter, source_angles: np.ndarray) -> np.ndarray:
    """The robot's angles for a human23 pose: fitted from the robot's default pose and from the
    middle of its ranges, the lower `Retargeter.cost` kept (the default's on a tie)."""
    spec = retargeter.robot
    starts = (np.array(spec.default), (np.array(spec.lower) + np.array(spec.upper)) / 2)
    fits = [retargeter.from_pose(source_angles, start).angles for start in starts]
    costs = [retargeter.cost(source_angles, q) for q in fits]
    return fits[int(np.argmin(costs))]


def fit_shape(robot: str, letter: str, retargeter: Retargeter, model) -> tuple[np.ndarray, tuple, np.ndarray]:  # noqa: ANN001
    """One human23 letter on the robot: retargeted, projected with its contacts, rounded; the
    angles, the robot's contact pairs asked for and the retargeted angles before the projection."""
    human = h23.ALPHABET[letter]
    fitted = retarget(retargeter, human.angles)
    pairs = tuple((link_name(robot, a), link_name(robot, b)) for a, b in human.contacts)
    pairs = tuple(p for p in pairs if None not in p)
    spec = hand_model(robot)
    lower, upper = np.array(spec.lower), np.array(spec.upper)
    q = _round_within(model.project(fitted, pairs).angles, lower, upper)
    if model.deepest(q) > MAX_OVERLAP:  # the rounding went too deep: project the rounded pose again
        q = _round_within(model.project(q, pairs).angles, lower, upper)
    if model.deepest(q) > MAX_OVERLAP:
        raise ConfigError(f"{robot} {letter}: no rounded pose without overlap deeper than {1e3 * MAX_OVERLAP} mm")
    return q, pairs, fitted


def movement_miss_deg(robot: str, letter: str, retargeter: Retargeter) -> float:
    """The largest angle (deg) between the robot's palm and human23's along the letter's movement,
    retargeted frame by frame."""
    path = h23.movement_path(letter, MOVEMENT_FRAMES)
    robot_path = retargeter.motion(path)
    return max(_angle_deg(h23.palm_rotation(a), palm_rotation(robot, b)) for a, b in zip(path, robot_path, strict=True))


def _stroke(hand: str, path: np.ndarray, tracer: str) -> np.ndarray:
    """(F, 3) the tracer's tip along `path`, from where it starts, in the root frame, human23's size."""
    kin = _kin(hand)
    tip = np.array([kin.landmarks(q)[TIP_INDEX[tracer]] for q in path]) / hand_scale(hand)
    return tip - tip[0]


_VIEW = np.array([1.0, MOVEMENT_DEPTH_WEIGHT, 1.0])  # root frame: x thumb side, y toward -camera, z fingers up


def fit_movement(robot: str, letter: str, held: np.ndarray) -> tuple[RobotMovement, np.ndarray, dict] | None:
    """J or Z on the robot: the wrist's start and key poses (within its limits) whose stroke of the
    tracing fingertip best matches human23's, the fingers held at `held`; the movement, the start
    pose and what was measured (the stroke's RMS in the viewer's plane, human23's extent, mm).
    None on a robot without a wrist."""
    joints = hand_model(robot).wrist_joints
    if not joints:
        return None
    human = h23.ALPHABET[letter]
    mv = human.movement
    human_keys = mv.key_poses(human.angles)
    frames = (len(human_keys) - 1) * MOVEMENT_SAMPLES + 1
    target = _stroke(SOURCE, key_path(human_keys, frames), mv.tracer)
    spec = hand_model(robot)
    lo, hi = np.array(spec.lower)[list(joints)], np.array(spec.upper)[list(joints)]
    k, j = len(human_keys), len(joints)

    def keys_of(x: np.ndarray) -> np.ndarray:
        keys = np.repeat(np.asarray(held, dtype=np.float64)[None], k, axis=0)
        keys[:, list(joints)] = x.reshape(k, j)
        return keys

    def residuals(x: np.ndarray) -> np.ndarray:
        d = (_stroke(robot, key_path(keys_of(x), frames), mv.tracer) - target) * _VIEW
        return np.concatenate([d.ravel(), MOVEMENT_REGULARISATION * x])

    fits = [least_squares(residuals, np.tile(x0, k), bounds=(np.tile(lo, k), np.tile(hi, k)))
            for x0 in (np.clip(np.zeros(j), lo, hi), (lo + hi) / 2)]
    x = min(fits, key=lambda f: f.cost).x.reshape(k, j)
    x = _round_within(x, lo, hi)
    start = keys_of(x.ravel())[0]
    movement = RobotMovement(mv.shape, joints, x[1:], mv.tracer, mv.description)
    drawn = _stroke(robot, key_path(movement.key_poses(start), frames), mv.tracer)
    plane = [0, 2]
    rms = float(1e3 * np.sqrt(((drawn - target)[:, plane] ** 2).sum(axis=1).mean()))
    extent = float(1e3 * np.linalg.norm(target[:, plane], axis=1).max())
    return movement, start, {"movement_stroke_mm": round(rms, 1), "movement_extent_mm": round(extent, 1)}


def build(robot: str, letters: tuple[str, ...] | None = None, progress: bool = False) -> dict:
    """The robot's table (the file's content) for all of human23's letters, or for `letters`
    (with the letters their ASL twins need; a robot twin is found among the letters built)."""
    from sila_core.sim.contact import ContactModel

    if robot not in ROBOTS:
        raise ConfigError(f"robot {robot!r}: expected one of {', '.join(ROBOTS)}")
    names = list(h23.ALPHABET)
    if letters is not None:
        unknown = [c for c in letters if c not in h23.ALPHABET]
        if unknown:
            raise ConfigError(f"letters {unknown}: not in human23's alphabet ({''.join(names)})")
        need = set(letters) | {h23.ALPHABET[c].twin_of for c in letters if h23.ALPHABET[c].twin_of}
        names = [n for n in names if n in need]
    retargeter = Retargeter(RetargetConfig(robot=robot, source=SOURCE))
    entries: dict[str, dict] = {}
    by_angles: dict[bytes, str] = {}
    fits: dict[str, dict] = {}  # each fitted letter's fingertip errors before the projection
    # The movement letters last, so that the letter whose handshape they hold (Z's 1) names the class.
    order = [n for n in names if h23.ALPHABET[n].movement is None] + [n for n in names if h23.ALPHABET[n].movement]
    with ContactModel(robot) as model:
        for name in order:
            human = h23.ALPHABET[name]
            movement = None
            if human.twin_of is not None and human.twin_of in entries:
                q = np.array(entries[human.twin_of]["angles"])
                twin, reason = entries[human.twin_of]["twin_of"] or human.twin_of, human.twin_reason
            else:
                q, _, fitted = fit_shape(robot, name, retargeter, model)
                fits[name] = measure(robot, name, fitted, model)["tip_error_mm"]
                moving = fit_movement(robot, name, q) if human.movement is not None else None
                if moving is not None:
                    movement, q, stroke = moving
                twin = by_angles.get(q.tobytes())
                reason = f"the same angles as {twin} on {robot}" if twin else ""
            by_angles.setdefault(q.tobytes(), name)
            m = measure(robot, name, q, model)
            m["fit_tip_error_mm"] = fits[name] if name in fits else fits[human.twin_of]
            miss = movement_miss_deg(robot, name, retargeter) if human.movement is not None else None
            if miss is not None:
                m["movement_miss_deg"] = round(miss, 1)
            if movement is not None:
                path = key_path(movement.key_poses(q), MOVEMENT_SAMPLES * len(movement.waypoints) + 1)
                m.update(stroke, movement_deepest_mm=round(1e3 * max(model.deepest(p) for p in path), 3))
            reasons = verdict(robot, name, q, m, miss, moves=movement is not None)
            made = [pair for pair, gap in m["contact_gaps_mm"].items() if gap is not None and gap <= 1e3 * CONTACT_GAP]
            entries[name] = {
                "angles": [round(float(v), 3) for v in q],
                **({} if movement is None else {"movement": {
                    "shape": movement.shape, "tracer": movement.tracer,
                    "joints": [hand_model(robot).joint_names[i] for i in movement.joints],
                    "waypoints": [[round(float(v), 3) for v in w] for w in movement.waypoints]}}),
                "description": human.description,
                "contacts": [[link_name(robot, a), link_name(robot, b)] for a, b in (p.split("+") for p in made)],
                "twin_of": twin,
                "twin_reason": reason,
                "legible": not reasons,
                "not_legible": reasons,
                "measured": m,
            }
            if progress:
                print(f"{robot} {name}: {'legible' if not reasons else '; '.join(reasons)}", flush=True)
    return {
        "format": FORMAT,
        "version": VERSION,
        "hand_model": robot,
        "source_hand": SOURCE,
        "command": f"python -m sila_core.motion.alphabet_robots {robot}",
        "provenance": (f"human23's alphabet (sila_core/motion/alphabet_human23.py) retargeted onto {robot} by "
                       f"sila_core.model.retarget (RetargetConfig defaults, from the default pose), projected by "
                       f"sila_core.sim.contact.ContactModel('{robot}').project with each letter's contacts, rounded "
                       f"to {ROUND} rad; inputs_sha256 covers human23's table, both URDFs and these settings"),
        "inputs_sha256": inputs_digest(robot),
        "scale": round(hand_scale(robot), 6),
        "letters": {n: entries[n] for n in names},
    }


def dumps(table: dict) -> str:
    return json.dumps(table, indent=1, ensure_ascii=False) + "\n"


def write_table(robot: str, progress: bool = False) -> Path:
    path = table_path(robot)
    TABLE_DIR.mkdir(exist_ok=True)
    path.write_text(dumps(build(robot, progress=progress)))
    load.cache_clear()
    return path


# ---- loading -----------------------------------------------------------------------------------

def _bad(path: Path, what: str) -> ConfigError:
    return ConfigError(f"{path}: {what}; regenerate it with python -m sila_core.motion.alphabet_robots")


def parse(data: object, robot: str, where: Path) -> dict[str, RobotShape]:
    """A robot's alphabet from the file's content, checked."""
    spec = hand_model(robot)
    if not isinstance(data, dict) or data.get("format") != FORMAT or data.get("version") != VERSION:
        raise _bad(where, f"expected a {FORMAT} version {VERSION} JSON object")
    if data.get("hand_model") != robot:
        raise _bad(where, f"hand_model {data.get('hand_model')!r}, expected {robot!r}")
    letters = data.get("letters")
    if not isinstance(letters, dict) or list(letters) != list(h23.ALPHABET):
        raise _bad(where, f"letters: expected human23's {''.join(h23.ALPHABET)} in that order")
    lower, upper = np.array(spec.lower), np.array(spec.upper)
    links = set(spec.links_by_name)
    out: dict[str, RobotShape] = {}
    for name, e in letters.items():
        try:
            q = np.array(e["angles"], dtype=np.float64)
            contacts = tuple((str(a), str(b)) for a, b in e["contacts"])
            twin, legible, reasons = e["twin_of"], e["legible"], tuple(str(r) for r in e["not_legible"])
        except (KeyError, TypeError, ValueError):
            raise _bad(where, f"letter {name!r}: expected angles, contacts, twin_of, legible, not_legible") from None
        if q.shape != (spec.num_joints,) or not np.all(np.isfinite(q)) or np.any(q < lower - 1e-9) or np.any(q > upper + 1e-9):
            raise _bad(where, f"letter {name!r}: expected {spec.num_joints} angles within {robot}'s limits")
        if any(a not in links or b not in links for a, b in contacts):
            raise _bad(where, f"letter {name!r}: a contact names a link {robot} lacks")
        if (twin is not None and (twin not in letters or letters[twin].get("twin_of") is not None)) \
                or not isinstance(legible, bool) or legible == bool(reasons):
            raise _bad(where, f"letter {name!r}: twin_of must name a letter that is no twin, legible must be true "
                       "iff there is no reason")
        q.setflags(write=False)
        movement = None if "movement" not in e else _parse_movement(e["movement"], name, spec, where)
        out[name] = RobotShape(name, q, str(e.get("description", "")), contacts, twin, str(e.get("twin_reason", "")),
                               legible, reasons, dict(e.get("measured", {})), movement)
    return out


def _parse_movement(data: object, letter: str, spec, where: Path) -> RobotMovement:  # noqa: ANN001 (a HandSpec)
    human = h23.ALPHABET[letter].movement
    try:
        joints = tuple(spec.joint_names.index(str(n)) for n in data["joints"])
        waypoints = np.array(data["waypoints"], dtype=np.float64)
        ok = human is not None and data["shape"] == human.shape and data["tracer"] == human.tracer
    except (KeyError, TypeError, ValueError):
        ok = False
    lower, upper = np.array(spec.lower), np.array(spec.upper)
    if not ok or waypoints.shape != (len(human.waypoints), len(joints)) or not np.all(np.isfinite(waypoints)) \
            or np.any(waypoints < lower[list(joints)] - 1e-9) or np.any(waypoints > upper[list(joints)] + 1e-9):
        raise _bad(where, f"letter {letter!r}: movement: expected human23's shape and tracer, the robot's joint "
                   f"names and {0 if human is None else len(human.waypoints)} waypoints within their limits")
    waypoints.setflags(write=False)
    return RobotMovement(human.shape, joints, waypoints, human.tracer, human.description)


@cache
def load(robot: str) -> dict[str, RobotShape]:
    """The committed alphabet of a robot hand (`ROBOTS`)."""
    if robot not in ROBOTS:
        raise ConfigError(f"robot {robot!r}: expected one of {', '.join(ROBOTS)}")
    path = table_path(robot)
    try:
        data = json.loads(path.read_text())
    except OSError:
        raise _bad(path, "missing or unreadable") from None
    except json.JSONDecodeError as exc:
        raise _bad(path, f"not JSON ({exc.msg} at line {exc.lineno})") from None
    return parse(data, robot, path)


def handshape(robot: str, char: str) -> RobotShape:
    return lookup(load(robot), char)


def main(argv: list[str] | None = None) -> None:
    import argparse

    ap = argparse.ArgumentParser(description="Retarget human23's alphabet onto the robot hands and write "
                                 "sila_core/motion/robot_alphabets/<robot>.json")
    ap.add_argument("robots", nargs="*", help=f"robot hands (default all: {', '.join(ROBOTS)})")
    args = ap.parse_args(argv)
    unknown = [r for r in args.robots if r not in ROBOTS]
    if unknown:
        ap.error(f"robots {unknown}: expected some of {', '.join(ROBOTS)}")
    for robot in args.robots or ROBOTS:
        path = write_table(robot, progress=True)
        table = load(robot)
        print(f"wrote {path}: {sum(s.legible for s in table.values())} of {len(table)} legible")


if __name__ == "__main__":
    main()
