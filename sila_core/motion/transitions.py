"""Moves between two handshapes that keep the hand clear of itself.

A straight minimum-jerk move in joint space from one shape to the next can pass a finger through
the thumb (K to M on `paper15`: the thumb travels from between two raised fingers to under three
curled ones, 11 mm through the middle finger). Each move here is the straight one plus a smooth
detour: two bumps per joint, u^3 (1-u)^3 and its odd twin, which vanish with their first two
derivatives at both ends, so the move still starts and ends at rest and keeps the slot's timing.
Where the straight move clears, the detour is zero and the move is the composer's straight one,
bit for bit. Otherwise the detour is the smallest (least squares) that clears, found by
scipy.optimize.least_squares over the joints of the links that come close.

Where no detour clears (6 of `human23`'s 465 pairs of shapes, N to T among them: the thumb
cannot pass from under two fingers to between them without going through one), the hand opens
between the two shapes: two moves, each in half the slot, through the open hand.

A move clears when, at every sample along it, by the simulator's own collision shapes
(`sila_core.sim.contact.ContactModel`):

- every pair of links at least `margin` apart at both ends stays `margin` apart;
- a pair closer than that at an end (a contact the shape makes) never overlaps deeper than it does
  at its deeper end.

The margin is for the PD's lag. The simulated hand follows the reference tens of milliseconds
late, and not equally on every joint (a finger curling 1.7 rad saturates its motor while the thumb
does not), so it leaves the reference's path by up to a few millimetres at 8 letters/s. A path that
only just clears would be entered by the hand that follows it. Where it still is, the word composer
plans that move again with a wider margin (`TransitionConfig.follow_margins`,
`sila_core.motion.words`): it follows each word with the PD alone and watches the contacts.
"""

from __future__ import annotations

import concurrent.futures
import json
import math
import multiprocessing
from dataclasses import dataclass
from functools import cache
from pathlib import Path

import numpy as np
from scipy.optimize import least_squares

from sila_core.errors import ConfigError
from sila_core.motion.handshapes import min_jerk


def bumps(u: np.ndarray) -> np.ndarray:
    """(len(u), 2): the detour's two shapes, 64 u^3 (1-u)^3 (1 at the middle) and its odd twin."""
    u = np.clip(u, 0.0, 1.0)
    even = 64.0 * (u * (1.0 - u)) ** 3
    return np.stack([even, even * (1.0 - 2.0 * u) * 2.6], axis=1)


SLACK = 1e-5  # m: how far a move may fall short of its bounds and still clear (the solver's slack)
# rad: the most any joint moves between two of the samples a move is checked at. A large detour can
# swing the thumb through a finger between evenly spaced samples (Shadow's O>Y: 6.8 mm deep at the
# middle of the move, clear at every one of 96 samples).
MAX_STEP = 0.05


@dataclass(frozen=True)
class TransitionConfig:
    # m: where both ends are this far apart the move keeps it. The hand following the reference
    # at 8 letters/s leaves its path by 1-4 mm (docs/results.md); 2 mm keeps most of that clear
    # without detours that cost the score.
    margin: float = 2.0e-3
    samples: int = 24  # points along a move where it is checked (and optimised)
    check: bool = True  # False: every move straight and unchecked, as the composer was before planning
    # A move that closes a contact stops `standoff` (m) short of it and closes it over the first
    # `approach` of the hold (0: at full speed by the hold's start): a hand that lags its reference
    # then arrives slowly instead of overshooting into the contact (docs/presets.md).
    standoff: float = 3.0e-3
    approach: float = 0.9
    # s: the approach lasts at most this (0.9 of the hold at 6 letters/s), so that a slower letter
    # keeps most of its hold still: a word read by its stillness (`read`) finds every hold.
    approach_max_s: float = 0.075
    # m: a move during or after which the plain PD following the word (retargeting: its target the
    # reference; contact on) presses deeper than `follow_tolerance` into the hand is planned again
    # with the next of these margins (docs/presets.md); () keeps every move at `margin`.
    follow_margins: tuple[float, ...] = (4.0e-3, 6.0e-3)
    follow_tolerance: float = 0.5e-3

    def __post_init__(self) -> None:
        v = self.margin
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not (math.isfinite(v) and 0 <= v <= 0.02):
            raise ConfigError(f"transitions.margin: {v!r}, expected metres in [0, 0.02]")
        if isinstance(self.samples, bool) or not isinstance(self.samples, int) or not (4 <= self.samples <= 200):
            raise ConfigError(f"transitions.samples: {self.samples!r}, expected an integer in [4, 200]")
        if not isinstance(self.check, bool):
            raise ConfigError(f"transitions.check: {self.check!r}, expected true or false")
        fm = self.follow_margins
        if (not isinstance(fm, tuple) or any(isinstance(v, bool) or not isinstance(v, (int, float)) for v in fm)
                or not all(self.margin < v <= 0.02 and math.isfinite(v) for v in fm) or list(fm) != sorted(set(fm))):
            raise ConfigError(f"transitions.follow_margins: {fm!r}, expected increasing metres in (margin, 0.02]")
        for name, high in (("standoff", 0.02), ("approach", 0.9), ("approach_max_s", 10.0), ("follow_tolerance", 0.02)):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not (math.isfinite(v) and 0 <= v <= high):
                raise ConfigError(f"transitions.{name}: {v!r}, expected a number in [0, {high:g}]")


@dataclass(frozen=True)
class Move:
    """A planned move from pose `a` to pose `b`: `detour` (2, joints) weights of the two bumps."""

    a: np.ndarray
    b: np.ndarray
    detour: np.ndarray
    overlap: float  # m: the deepest overlap of two links along it (0 where none)
    clearance: float  # m: the least distance of a pair not in contact at either end (the margin's test)
    cleared: bool

    @property
    def straight(self) -> bool:
        return not np.any(self.detour)

    def poses(self, u: np.ndarray, lower: np.ndarray, upper: np.ndarray) -> np.ndarray:
        straight = self.a + min_jerk(u)[:, None] * (self.b - self.a)
        if self.straight:
            return straight  # the composer's straight move, bit for bit
        return np.clip(straight + bumps(u) @ self.detour, lower, upper)


class _Checker:
    def __init__(self, hand: str) -> None:
        from sila_core.model.hands import hand_model
        from sila_core.sim.contact import ContactModel

        self.spec = hand_model(hand)
        self.model = ContactModel(hand)
        self.lower, self.upper = np.array(self.spec.lower), np.array(self.spec.upper)
        # Which joints move each link: the chain from the root (for the joints a detour may use).
        parent = {j.child: j for j in self.spec.joints}
        index = {name: k for k, name in enumerate(self.spec.joint_names)}
        self.chain: dict[str, set[int]] = {}
        for link in self.model.links:
            joints, at = set(), link
            while at in parent:
                j = parent[at]
                if j.name in index:
                    joints.add(index[j.name])
                at = j.parent
            self.chain[link] = joints


@cache
def _checker(hand: str) -> _Checker:
    return _Checker(hand)


def _detour(ck: _Checker, a: np.ndarray, b: np.ndarray, u: np.ndarray, start: np.ndarray,
            watched: tuple[tuple[str, str], ...], need: np.ndarray) -> np.ndarray:
    """The smallest detour (least squares) keeping the watched pairs at their needed distances."""
    # A joint above both links of a pair moves them together and cannot part them.
    free = sorted(set().union(*(ck.chain[x] ^ ck.chain[y] for x, y in watched)))
    base = start.copy()

    def residuals(x: np.ndarray) -> np.ndarray:
        trial = base.copy()
        trial[:, free] = x.reshape(2, len(free))
        frames = Move(a, b, trial, 0.0, 0.0, False).poses(u, ck.lower, ck.upper)
        dist = np.array([ck.model.distances(q, watched) for q in frames])
        # 100 per metre of violation against 0.03 per radian of detour: clearing comes first.
        # Aim 0.1 mm inside the bounds, so that the solver's slack stays within them.
        return np.concatenate([100.0 * np.maximum(0.0, need + 1e-4 - dist).ravel(), 0.03 * x])

    result = least_squares(residuals, base[:, free].ravel(), method="trf", diff_step=1e-3, max_nfev=40)
    out = base.copy()
    out[:, free] = result.x.reshape(2, len(free))
    return out


def plan_move(hand: str, a: np.ndarray, b: np.ndarray, config: TransitionConfig = TransitionConfig()) -> Move:
    """The move from a to b: straight where that clears, else the smallest detour that does."""
    key = (hand, np.asarray(a, np.float64).tobytes(), np.asarray(b, np.float64).tobytes(), config.margin, config.samples)
    return _plan_move(*key)


@cache
def _plan_move(hand: str, a_bytes: bytes, b_bytes: bytes, margin: float, samples: int, use_table: bool = True) -> Move:
    a, b = np.frombuffer(a_bytes), np.frombuffer(b_bytes)
    ck = _checker(hand)
    model, pairs = ck.model, ck.model.pairs
    n = len(a)
    u = np.linspace(0.0, 1.0, samples + 2)[1:-1]
    # Checked four times as densely as it is optimised: a detour can dip between the samples.
    dense = np.linspace(0.0, 1.0, 4 * samples + 2)[1:-1]
    ends = np.minimum(model.distances(a, pairs), model.distances(b, pairs))
    contact = ends < margin
    need = np.where(contact, np.minimum(ends, 0.0), margin)

    def check(detour: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        move = Move(a, b, detour, 0.0, 0.0, False)
        frames = move.poses(dense, ck.lower, ck.upper)
        step = float(np.abs(np.diff(frames, axis=0)).max()) if len(frames) > 1 else 0.0
        if step > MAX_STEP:  # a large detour: sampled finer, so that no joint jumps a gap between samples
            fine = np.linspace(0.0, 1.0, int(math.ceil(step / MAX_STEP * len(dense))) + 2)[1:-1]
            frames = move.poses(fine, ck.lower, ck.upper)
        return frames, np.array([model.distances(q, pairs) for q in frames])

    zero = np.zeros((2, n))
    # The table's detour first (the straight move did not clear when it was made); the table's
    # verdict on a move it could not clear is not tried again.
    stored = _stored(hand, a_bytes, b_bytes, margin, samples) if use_table else None
    known_stuck = stored is not None and _stored_stuck(hand, a_bytes, b_bytes)
    d = None
    if stored is not None:
        _, d_stored = check(stored)
        if np.all(d_stored >= need - SLACK) or known_stuck:
            detour, d = stored, d_stored
    if d is None:
        detour = zero
        _, d = check(zero)
    if not np.all(d >= need - SLACK) and not known_stuck:
        # Only pairs that come near, and only the joints that move them apart; pairs the detour
        # brings near join the problem and it is solved again.
        watch: list[int] = []
        detour, at = zero, u
        for _ in range(3):
            watch += [k for k in np.flatnonzero(d.min(axis=0) < need + 3e-3) if k not in watch]
            detour = _detour(ck, a, b, at, detour, tuple(pairs[k] for k in watch), need[watch])
            _, d = check(detour)
            if np.all(d >= need - SLACK):
                break
            at = dense  # it dipped between the samples: optimise where it is checked
    cleared = bool(np.all(d >= need - SLACK))
    free_pairs = ~contact
    clearance = float(d[:, free_pairs].min()) if np.any(free_pairs) else float("inf")
    return Move(a, b, detour, max(0.0, -float(d.min())), clearance, cleared)


# ---- the committed table of detours between the alphabet's shapes ------------------------------
TABLE_DIR = Path(__file__).resolve().parent / "moves"


def table_path(hand: str) -> Path:
    return TABLE_DIR / f"{hand}.json"


@cache
def _table(hand: str) -> dict:
    path = table_path(hand)
    if not path.is_file():
        return {}
    raw = json.loads(path.read_text())
    return raw


@cache  # read by every planned move's table lookup
def _shape_names(hand: str) -> dict[bytes, str]:
    from sila_core.model.hands import hand_model
    from sila_core.motion.alphabet import alphabet

    names = {np.array(hand_model(hand).default, np.float64).tobytes(): "open"}
    for name, shape in alphabet(hand).items():
        names.setdefault(np.asarray(shape.angles, np.float64).tobytes(), name)
    return names


def _stored(hand: str, a_bytes: bytes, b_bytes: bytes, margin: float, samples: int) -> np.ndarray | None:
    """The committed detour between two alphabet shapes, if the table has one for this margin."""
    table = _table(hand)
    if not table or table.get("margin") != margin or table.get("samples") != samples:
        return None
    names = _shape_names(hand)
    a, b = names.get(a_bytes), names.get(b_bytes)
    if a is None or b is None:
        return None
    # A move back is the move forth at 1 - u: the even bump keeps its sign, the odd one flips.
    entry, sign = (table["detours"].get(f"{a}>{b}"), 1.0) if f"{a}>{b}" in table["detours"] else (table["detours"].get(f"{b}>{a}"), -1.0)
    if entry is None:
        return None
    detour = np.array(entry, dtype=np.float64)
    detour[1] *= sign
    return detour


def _stored_stuck(hand: str, a_bytes: bytes, b_bytes: bytes) -> bool:
    """Whether the table records this move as one the planner could not clear (not tried again)."""
    names = _shape_names(hand)
    a, b = names.get(a_bytes), names.get(b_bytes)
    stuck = set(_table(hand).get("not_cleared", ()))
    return f"{a}>{b}" in stuck or f"{b}>{a}" in stuck


@dataclass(frozen=True)
class Transition:
    """How the composer goes from one shape to the next: one move, or, where no single move
    clears, two through the open hand (each half of the slot)."""

    moves: tuple[Move, ...]

    @property
    def kind(self) -> str:
        if len(self.moves) == 2:
            return "via open"
        return "straight" if self.moves[0].straight else "detour"

    @property
    def cleared(self) -> bool:
        return all(m.cleared for m in self.moves)

    @property
    def overlap(self) -> float:
        return max(m.overlap for m in self.moves)

    @property
    def clearance(self) -> float:
        return min(m.clearance for m in self.moves)

    def poses(self, u: np.ndarray, lower: np.ndarray, upper: np.ndarray) -> np.ndarray:
        if len(self.moves) == 1:
            return self.moves[0].poses(u, lower, upper)
        first = u < 0.5
        out = np.empty((len(u), len(self.moves[0].a)))
        out[first] = self.moves[0].poses(2.0 * u[first], lower, upper)
        out[~first] = self.moves[1].poses(2.0 * u[~first] - 1.0, lower, upper)
        return out


def standoff_point(hand: str, transition: Transition, config: TransitionConfig = TransitionConfig()) -> float | None:
    """Where along a one-move transition (its u in [0, 1]) the pairs it brings into contact (apart
    at its start, within the margin at its end) are last `config.standoff` apart; None where it
    closes no contact (or goes through the open hand)."""
    if len(transition.moves) != 1:
        return None
    m = transition.moves[0]
    return _standoff_point(hand, m.a.tobytes(), m.b.tobytes(), m.detour.tobytes(), m.detour.shape,
                           config.standoff, config.margin, config.samples)


@cache
def _standoff_point(hand: str, a_bytes: bytes, b_bytes: bytes, detour_bytes: bytes, shape: tuple[int, int],
                    standoff: float, margin: float, samples: int) -> float | None:
    move = Move(np.frombuffer(a_bytes), np.frombuffer(b_bytes), np.frombuffer(detour_bytes).reshape(shape), 0.0, 0.0,
                False)
    ck = _checker(hand)
    pairs = ck.model.pairs
    d_a, d_b = ck.model.distances(move.a, pairs), ck.model.distances(move.b, pairs)
    closing = [pairs[k] for k in np.flatnonzero((d_b < margin) & (d_a > d_b + standoff))]
    if not closing:
        return None
    u = np.linspace(0.0, 1.0, 4 * samples + 2)
    d = np.array([ck.model.distances(q, tuple(closing)) for q in move.poses(u, ck.lower, ck.upper)]).min(axis=1)
    near = np.flatnonzero(d < standoff)
    return float(u[max(0, near[0] - 1)]) if len(near) else None


def plan_transition(hand: str, a: np.ndarray, b: np.ndarray, config: TransitionConfig = TransitionConfig()) -> Transition:
    """The move from a to b (`plan_move`); where it cannot clear and neither end is the open hand,
    the two moves a -> open -> b if both clear (the hand opens between the two shapes)."""
    move = plan_move(hand, a, b, config)
    if move.cleared:
        return Transition((move,))
    from sila_core.model.hands import hand_model

    open_hand = np.array(hand_model(hand).default, dtype=np.float64)
    if np.array_equal(a, open_hand) or np.array_equal(b, open_hand):
        return Transition((move,))
    via = (plan_move(hand, a, open_hand, config), plan_move(hand, open_hand, b, config))
    return Transition(via) if all(m.cleared for m in via) else Transition((move,))


def _plan_fresh(job: tuple) -> Move:
    return _plan_move(*job, use_table=False)


def write_table(hand: str, config: TransitionConfig = TransitionConfig(), progress: bool = False,
                workers: int = 1) -> tuple[Path, int, int]:
    """Plan the move between every two shapes of the hand's alphabet (and the open hand) and write
    the detours; returns the file, the number of pairs and how many detour."""
    names = _shape_names(hand)
    poses = {name: np.frombuffer(key) for key, name in names.items()}
    order = list(poses)
    detours: dict[str, list] = {}
    stuck: list[str] = []
    pairs = [(order[i], order[j]) for i in range(len(order)) for j in range(i + 1, len(order))]
    jobs = [(hand, poses[a].tobytes(), poses[b].tobytes(), config.margin, config.samples) for a, b in pairs]
    ctx = multiprocessing.get_context("spawn")
    with concurrent.futures.ProcessPoolExecutor(max_workers=workers, mp_context=ctx) as pool:
        for k, ((a, b), move) in enumerate(zip(pairs, pool.map(_plan_fresh, jobs), strict=True)):
            if not move.straight:
                detours[f"{a}>{b}"] = [[round(float(v), 6) for v in row] for row in move.detour]
            if not move.cleared:
                stuck.append(f"{a}>{b}")
            if progress:
                print(f"{k + 1}/{len(pairs)} {a}>{b}: {'straight' if move.straight else 'detour'}"
                      f"{'' if move.cleared else ' NOT CLEARED'}", flush=True)
    TABLE_DIR.mkdir(exist_ok=True)
    path = table_path(hand)
    body = {"hand_model": hand, "margin": config.margin, "samples": config.samples,
            "command": f"python -m sila_core.motion.transitions {hand}", "not_cleared": stuck, "detours": detours}
    path.write_text(json.dumps(body, indent=0) + "\n")
    _table.cache_clear()
    return path, len(pairs), len(detours)


def main() -> None:
    import argparse

    from sila_core.motion.alphabet import ALPHABET_HANDS

    ap = argparse.ArgumentParser(description="Plan the moves between every two alphabet shapes of a hand and "
                                 "write sila_core/motion/moves/<hand>.json")
    ap.add_argument("hands", nargs="*", default=list(ALPHABET_HANDS))
    ap.add_argument("--workers", type=int, default=2, help="processes (default 2)")
    args = ap.parse_args()
    for hand in args.hands:
        path, n, d = write_table(hand, progress=True, workers=args.workers)
        print(f"wrote {path}: {n} pairs, {d} detour")


if __name__ == "__main__":
    main()
