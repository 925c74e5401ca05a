"""Words as reference motions: text -> a fingerspelled `ReferenceMotion`.

Each character takes 1 / rate seconds: a minimum-jerk transition from the previous shape, then a
hold of `hold_fraction` of the slot (a move that brings links into contact stops short of it and
closes it early in the hold: `TransitionConfig.standoff`, `approach`). The hand starts and ends open. A repeated letter is a brief
release toward the open hand and back within its transition; a space is one slot at the open hand.
On a hand that can make them (`human23`, `shadow`), the movement letters J and Z move during their hold:
the wrist (and forearm) pass through the letter's key poses, a minimum-jerk stroke each.
The motion's metadata lists each letter's hold interval, which the legibility read-out uses.

The composed word is then followed by the PD alone (retargeting: its target the reference; the
authors' gains, contact on), the follower that lags most; a move during or after which that hand
presses into itself deeper than `TransitionConfig.follow_tolerance` is planned again with the next
of `follow_margins`, and the word composed again (at most once per margin).
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, replace
from functools import cache

import numpy as np

from sila_core.errors import ConfigError, shown
from sila_core.model.hand import NUM_JOINTS
from sila_core.model.hands import DEFAULT_HAND_MODEL, hand_model
from sila_core.motion.alphabet import alphabet
from sila_core.motion.reference import ReferenceMotion
from sila_core.motion.transitions import (  # noqa: F401 (min_jerk: this module's name as before)
    Move,
    Transition,
    TransitionConfig,
    min_jerk,
    plan_transition,
    standoff_point,
)

# Letters per second: 0.2 s a letter, the fast rate of a fingerspelling legibility study (README),
# and about its slow, teaching rate (0.67 s a letter).
FLUENT_RATE = 5.0
TEACHING_RATE = 1.5
OPEN = np.zeros(NUM_JOINTS)  # paper15's open hand; a hand's own is its spec's default pose
# Characters a text may have: each is a slot of motion, and the motion is simulated step by step
# (500 letters at the fluent rate are 100 s, 24,000 control steps).
MAX_TEXT = 500


@dataclass(frozen=True)
class SpellingConfig:
    rate: float = FLUENT_RATE  # letters per second
    hold_fraction: float = 0.5  # of each letter's slot, spent holding its shape
    release: float = 0.5  # how far toward the open hand a repeated letter releases (0..1)
    edge_s: float = 0.25  # the open hand held before the first and after the last letter
    frame_duration: float = 1.0 / 240.0  # the control rate: transitions at 8 letters/s are 30 ms
    transitions: TransitionConfig = TransitionConfig()  # how moves between shapes keep the hand clear

    def __post_init__(self) -> None:
        checks = (("rate", 0.1, 20.0), ("hold_fraction", 0.0, 0.9), ("release", 0.0, 1.0), ("edge_s", 0.0, 10.0),
                  ("frame_duration", 1e-4, 0.1))
        for name, low, high in checks:
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not (math.isfinite(v) and low <= v <= high):
                raise ConfigError(f"spelling {name}: {v!r}, expected a number in [{low:g}, {high:g}]")


@dataclass(frozen=True)
class LetterHold:
    char: str
    start: float  # seconds
    end: float


def compose(text: str, config: SpellingConfig = SpellingConfig(), hand: str = DEFAULT_HAND_MODEL) -> ReferenceMotion:
    """The reference motion that fingerspells `text` (letters, digits and spaces) on a hand model."""
    spec = hand_model(hand)
    table = alphabet(hand)
    open_hand = np.array(spec.default, dtype=np.float64)
    if not isinstance(text, str) or not text.strip():
        raise ConfigError(f"text: {shown(text)}, expected letters A-Z, digits 0-9 and spaces")
    if len(text) > MAX_TEXT:
        raise ConfigError(f"text: {len(text)} characters, expected at most {MAX_TEXT} (a word or a sentence)")
    chars = text.upper()
    for c in chars:
        if c != " " and c not in table:
            raise ConfigError(f"character {c!r} in {shown(text)} has no handshape, expected letters A-Z, digits 0-9 and spaces")
    slot = 1.0 / config.rate
    hold = config.hold_fraction * slot
    move = slot - hold
    # Keyframes: (time, pose, whether the segment that ends here is a move the planner chooses).
    keys: list[tuple[float, np.ndarray, bool]] = [(0.0, open_hand, False), (config.edge_s, open_hand, False)]
    holds: list[LetterHold] = []
    labels: list[str] = []
    t = config.edge_s
    previous: str | None = None
    for c in chars.strip():
        shape = None if c == " " else table[c]
        pose = open_hand if shape is None else np.asarray(shape.angles, dtype=np.float64)
        if c != " " and c == previous:
            release = keys[-1][1] + config.release * (open_hand - keys[-1][1])
            keys.append((t + move / 2, release, True))
            labels.append(f"{c}>release")
        keys.append((t + move, pose, True))
        labels.append(f"{previous or 'open'}>{c}".replace(" ", "open"))
        movement = getattr(shape, "movement", None)
        if movement is None:
            keys.append((t + slot, pose, False))
        else:  # the wrist (and forearm) through the movement's key poses, in equal parts of the hold
            waypoints = movement.key_poses(pose)[1:]
            for k, waypoint in enumerate(waypoints, 1):
                keys.append((t + move + hold * k / len(waypoints), waypoint, False))
        if c != " ":
            holds.append(LetterHold(c, t + move, t + slot))
        previous = c
        t += slot
    keys.append((t + move, open_hand, True))
    labels.append(f"{previous}>open")
    keys.append((t + move + config.edge_s, open_hand, False))
    n = int(math.floor(keys[-1][0] / config.frame_duration)) + 1
    grid = np.arange(n) * config.frame_duration
    tc = config.transitions
    widened: dict[int, float] = {}
    frames, moves = _segments(hand, keys, labels, grid, tc, widened)
    _refuse_stuck(text, moves, tc)
    if tc.check and tc.follow_margins:
        # The reference followed by the plain PD (retargeting, the laggiest follower) with contact
        # on: a move after which that hand presses into itself is planned again, wider.
        for _ in tc.follow_margins:
            late = [k for k in _pressed(hand, frames, config.frame_duration, moves, tc.follow_tolerance)
                    if widened.get(k, tc.margin) < tc.follow_margins[-1]]
            if not late:
                break
            for k in late:
                widened[k] = next(m for m in tc.follow_margins if m > widened.get(k, tc.margin))
            frames, moves = _segments(hand, keys, labels, grid, tc, widened)
    metadata = {
        "text": text,
        "rate": f"{config.rate:g}",
        "hold_fraction": f"{config.hold_fraction:g}",
        "letters": json.dumps([[h.char, round(h.start, 6), round(h.end, 6)] for h in holds]),
    }
    if moves:
        # What the composer planned: each move, its start and end (s; the end of its approach where
        # it closes a contact), whether it detours, its deepest overlap and its clearance (mm), and
        # the margin it was planned with (mm; wider where the following PD pressed into the hand).
        metadata["moves"] = json.dumps([[name, round(t_a, 6), round(t_b, 6), m.kind,
                                         round(1e3 * m.overlap, 4), round(1e3 * min(m.clearance, 1.0), 4),
                                         round(1e3 * widened.get(k, tc.margin), 4)]
                                        for name, m, t_a, t_b, k in moves])
        metadata["deepest_overlap_mm"] = f"{1e3 * max(m.overlap for _, m, _, _, _ in moves):.4f}"
    where = "" if hand == DEFAULT_HAND_MODEL else f" on {hand}"
    return ReferenceMotion(chars.strip().replace(" ", "_"), frames, config.frame_duration, False,
                           f"sila_core.motion.words ({text!r} at {config.rate:g} letters/s{where})", metadata,
                           hand_model=hand)


def _refuse_stuck(text: str, moves: list, tc: TransitionConfig) -> None:
    stuck = [(name, m) for name, m, _, _, _ in moves if not m.cleared]
    if stuck:
        name, worst = max(stuck, key=lambda nm: (nm[1].overlap, -nm[1].clearance))
        raise ConfigError(
            f"text {shown(text)}: found no move from {name.replace('>', ' to ')} that keeps the hand clear of itself "
            f"(overlap {1e3 * worst.overlap:.2f} mm, clearance {1e3 * worst.clearance:.2f} mm; expected no overlap and "
            f"{1e3 * tc.margin:g} mm between links not in contact)"
        )


def _segments(hand: str, keys: list[tuple[float, np.ndarray, bool]], labels: list[str], grid: np.ndarray,
              tc: TransitionConfig, widened: dict[int, float]) -> tuple[np.ndarray, list]:
    """The frames on `grid` through the keyframes (within the limits), each planned move planned
    (with the margin in `widened` for the keyframe index that ends it, where it clears with it), and
    the moves: (label, transition, start, end of its approach, keyframe index)."""
    spec = hand_model(hand)
    lower, upper = np.array(spec.lower), np.array(spec.upper)
    times = np.array([k[0] for k in keys])
    seg = np.clip(np.searchsorted(times, grid, side="right") - 1, 0, len(times) - 2)
    span = times[seg + 1] - times[seg]
    u = np.where(span > 0, (grid - times[seg]) / np.where(span > 0, span, 1.0), 1.0)
    frames = np.empty((len(grid), spec.num_joints))
    moves: list[tuple[str, Transition, float, float, int]] = []
    label = iter(labels)
    approaches: list[tuple[Transition, float, float, float, float]] = []
    for k, ((t_a, pose_a, _), (t_b, pose_b, planned)) in enumerate(zip(keys[:-1], keys[1:], strict=True)):
        rows = seg == k
        if planned and tc.check and not np.array_equal(pose_a, pose_b):
            move = plan_transition(hand, pose_a, pose_b, tc)
            if k in widened:
                wide = plan_transition(hand, pose_a, pose_b, replace(tc, margin=widened[k], follow_margins=()))
                # Not through the open hand where one move cleared: two moves in one slot are
                # faster than the lag they would leave room for.
                move = wide if wide.cleared and len(wide.moves) == len(move.moves) else move
            t_end = t_b
            held = k + 2 < len(keys) and not keys[k + 2][2] and np.array_equal(keys[k + 2][1], pose_b)
            s_star = standoff_point(hand, move, tc) if tc.approach > 0 and held else None
            if s_star is not None:
                t_end = t_b + min(tc.approach * (keys[k + 2][0] - t_b), tc.approach_max_s)
                approaches.append((move, s_star, t_a, t_b, t_end))
            moves.append((next(label), move, t_a, t_end, k))
            if s_star is not None:
                continue  # its frames, and the hold's first ones, are written after that hold's
        else:
            if planned:
                next(label)
            move = Transition((Move(pose_a, pose_b, np.zeros((2, spec.num_joints)), 0.0, 0.0, True),))
        frames[rows] = move.poses(u[rows], lower, upper)
    for move, s_star, t_a, t_b, t_c in approaches:
        rows = (grid >= t_a) & (grid <= t_c)
        frames[rows] = move.poses(_approach(grid[rows], s_star, t_a, t_b, t_c), lower, upper)
    # Convex combinations of in-range poses (detours are clipped to the limits); the clip only
    # removes float rounding at the limits.
    return np.clip(frames, lower, upper), moves


@cache
def _follower(hand: str):  # noqa: ANN202 (a HandSim, imported here: the simulator sits above motions)
    from sila_core.sim import HandSim, SimConfig

    return HandSim(SimConfig(hand_model=hand))


def _pressed(hand: str, frames: np.ndarray, frame_duration: float, moves: list, tolerance: float) -> list[int]:
    """The keyframe indices of the moves during or after which the hand, its PD targets the frames
    (the authors' gains, contact on), presses into itself deeper than `tolerance` (m)."""
    sim = _follower(hand)
    reference = ReferenceMotion("follower", frames, frame_duration, False, "sila_core.motion.words", hand_model=hand)
    dt = sim.config.control_dt
    sim.reset(frames[0])
    late: list[int] = []
    starts = np.array([m[2] for m in moves])
    for k in range(1, int(math.floor(reference.duration / dt)) + 1):
        time = k * dt
        sim.step(reference.pose(time))  # the env's retargeting target: the reference at the step's end
        if sim.penetration() > tolerance:
            j = int(np.searchsorted(starts, time, side="right")) - 1
            if j >= 0 and moves[j][4] not in late:
                late.append(moves[j][4])
    return late


_MJ_S = np.linspace(0.0, 1.0, 4001)
_MJ = min_jerk(_MJ_S)


def _approach(t: np.ndarray, s_star: float, t_a: float, t_b: float, t_c: float) -> np.ndarray:
    """A move's u at times t: its progress minimum-jerk to the standoff s_star by t_b (where the
    hold was to start), then minimum-jerk on to its end by t_c; progress counted as the straight
    move counts it (min_jerk(u)), so the path is the planned one, only timed again."""
    m_star = float(min_jerk(np.array([s_star]))[0])
    first = t <= t_b
    m = np.where(first, m_star * min_jerk((t - t_a) / (t_b - t_a)),
                 m_star + (1.0 - m_star) * min_jerk((t - t_b) / (t_c - t_b)))
    return np.interp(m, _MJ, _MJ_S)


def letter_holds(motion: ReferenceMotion) -> list[LetterHold]:
    """The hold intervals a composed word's metadata lists (empty for other motions)."""
    raw = motion.metadata.get("letters")
    if not raw:
        return []
    try:
        return [LetterHold(str(c), float(a), float(b)) for c, a, b in json.loads(raw)]
    except (ValueError, TypeError):
        raise ConfigError(f"{motion.name}: its 'letters' metadata is not a list of [char, start, end]") from None
