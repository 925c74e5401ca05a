"""The ASL alphabet on `human23`: how far apart its classes are, its contacts, its overlap, held
in the simulation; and (`--design`) the design that made its angles.

    python benchmarks/alphabet_human23.py            # the numbers, a table per letter
    python benchmarks/alphabet_human23.py --design   # rerun the design, rewrite the module's table

Measures (`sila_core.motion.alphabet_human23`): for every pair of classes the RMS fingertip
distance in the palm frame (mm) and the palms' orientation difference (degrees), the closest pairs
first; each shape's required contacts (surface distance on the contact model), its deepest overlap
on the contact model and, reset to the shape and PD-held for 1 s (240 steps), and closing into it
from the open hand (480 steps), in
`HandSim(SimConfig(self_collision=True, hand_model="human23"))`, the deepest penetration and how far
it drifts; how far P and Q point down; the fingertip paths of J and Z.

The design: each shape's seed below (from the ASL description; the fist is `paper15`'s), then
least squares over the contact model's distances (required contacts at 0.25 mm, every other pair
at least 0.5 mm apart, the thumb-tip targets, A's and G's thumb along the index, a pull toward the
seed), then
`ContactModel.project` with the required contacts, rounded to 1e-3 rad; the result replaces the
table between the markers in `sila_core/motion/alphabet_human23.py`.
"""

from __future__ import annotations

import argparse
import itertools
import re
import time
from pathlib import Path

import numpy as np
from scipy.optimize import least_squares

from sila_core.motion import alphabet_human23 as abc
from sila_core.sim import HandSim, SimConfig
from sila_core.sim.contact import ContactModel

FIST = (0.0, 1.5, 1.7, 0.9)
UP = (0.0, 0.0, 0.0, 0.0)
DRAPE = (0.0, 1.55, 0.6, 0.5)  # a finger folded over the thumb: knuckle bent, the rest open
CURVE = (0.0, 0.9, 1.0, 0.6)
SPREAD = {"index": (0.349, 0, 0, 0), "middle": (0.1, 0, 0, 0), "ring": (-0.2, 0, 0, 0), "pinky": (-0.349, 0, 0, 0)}
THUMB_OUT = (-0.3, -0.3, 0.0, 0.0)
TIPS = abc.TIP_NAMES

# hand: (thumb, index, middle, ring, pinky), thumb-tip target in the palm frame (mm) or None,
# weight of the pull toward the seed's fingers (rad scale; smaller holds them closer).
SEEDS: dict[str, tuple[tuple[tuple[float, ...], ...], tuple[float, float, float] | None, float]] = {
    "A": (((-0.34, -0.3, 0.31, 1.0), FIST, FIST, FIST, FIST), (45, -45, 105), 0.02),
    "B": (((0.6, 1.95, 0.8, 0.8), UP, UP, UP, UP), None, 0.1),
    "C": (((0.5, 0.6, 0.3, 0.3), (0, 0.6, 0.8, 0.5), (0, 0.6, 0.8, 0.5), (0, 0.6, 0.8, 0.5), (0, 0.6, 0.8, 0.5)), None, 0.1),
    "D": (((0.0, 0.8, 0.45, 0.6), UP, CURVE, CURVE, CURVE), None, 0.1),
    "E": (((1.2, 1.6, 0.8, 0.6), (0, 1.4, 1.745, 1.3), (0, 1.4, 1.745, 1.3), (0, 1.4, 1.745, 1.3), (0, 1.4, 1.745, 1.3)),
          None, 0.1),
    "F": (((0.5, 0.9, 0.5, 0.6), (0, 1.0, 1.1, 0.8), UP, (-0.15, 0, 0, 0), (-0.3, 0, 0, 0)), None, 0.1),
    "G": (((-0.2, 0.0, 0.0, 0.0), UP, FIST, FIST, FIST), (40, -25, 130), 0.1),
    "H": (((0.6, 1.5, 0.5, 0.5), UP, UP, FIST, FIST), None, 0.1),
    "I": (((0.6, 1.3, 0.5, 0.4), FIST, FIST, FIST, UP), None, 0.1),
    "K": (((-0.3, 0.0, 0.8, 1.3), (0.2, 0, 0, 0), (-0.15, 1.2, 0.6, 0.1), FIST, FIST), (18, -60, 80), 0.1),
    "L": ((THUMB_OUT, UP, FIST, FIST, FIST), (100, -20, 40), 0.1),
    "M": (((0.0, 0.8, 0.87, 0.7), DRAPE, DRAPE, DRAPE, FIST), (-18, -60, 45), 0.05),
    "N": (((0.0, 0.6, 0.87, 0.8), DRAPE, DRAPE, FIST, FIST), (0, -60, 50), 0.05),
    "O": (((0.5, 1.0, 0.5, 0.5), (0, 0.9, 0.9, 0.6), (0, 0.9, 0.9, 0.6), (0, 0.9, 0.9, 0.6), (0, 0.9, 0.9, 0.6)), None, 0.1),
    # Crossed: the index in front (toward the palm's side), the middle behind it, both abducted
    # to the limit toward each other.
    "R": (((1.22, 1.54, 0.87, 1.0), (-0.349, 0.45, 0.1, 0), (0.349, -0.3, 0, 0), FIST, FIST), None, 0.05),
    "S": (((0.4, 1.0, 0.6, 0.6), FIST, FIST, FIST, FIST), (-15, -70, 45), 0.03),
    "T": (((-0.2, 0.0, 0.8, 1.3), DRAPE, FIST, FIST, FIST), (20, -60, 70), 0.025),
    "U": (((0.6, 1.5, 0.5, 0.5), UP, UP, FIST, FIST), None, 0.1),
    "V": (((0.6, 1.5, 0.5, 0.5), (0.349, 0, 0, 0), (-0.349, 0, 0, 0), FIST, FIST), None, 0.1),
    "W": (((1.0, 1.8, 0.5, 0.5), (0.3, 0, 0, 0), UP, (-0.3, 0, 0, 0), (0, 1.3, 1.2, 0.6)), None, 0.1),
    "X": (((0.4, 1.2, 0.4, 0.4), (0, 0.3, 1.4, 1.2), FIST, FIST, FIST), None, 0.1),
    "Y": ((THUMB_OUT, FIST, FIST, FIST, (-0.349, 0, 0, 0)), None, 0.1),
    "1": (((0.6, 1.3, 0.5, 0.4), UP, FIST, FIST, FIST), None, 0.1),
    "3": (((-0.2, -0.2, 0, 0), (0.2, 0, 0, 0), (-0.1, 0, 0, 0), FIST, FIST), None, 0.1),
    "4": (((0.6, 1.95, 0.8, 0.8), *SPREAD.values()), None, 0.1),
    "5": ((THUMB_OUT, *SPREAD.values()), None, 0.1),
    "7": (((0.8, 1.5, 0.5, 0.5), (0.3, 0, 0, 0), UP, (0, 1.3, 1.2, 0.6), (-0.3, 0, 0, 0)), None, 0.1),
    "8": (((0.6, 1.2, 0.5, 0.5), (0.3, 0, 0, 0), (0, 1.3, 1.2, 0.6), (-0.15, 0, 0, 0), (-0.3, 0, 0, 0)), None, 0.1),
}

# The thumb's last segment along the index (the palm frame's +z) where ASL holds it so.
THUMB_ALONG = {"A": (0.0, 0.0, 1.0), "G": (0.0, 0.0, 1.0)}


def thumb_direction(q: np.ndarray) -> np.ndarray:
    """The unit direction of the thumb's distal segment (its last joint to its tip), palm frame."""
    kin = abc._kinematics()
    fw = kin.forward(q)
    rot, _ = kin.frame(q, "palm")
    d = (fw.position("thumb_tip") - fw.position("thumb_distal")) @ rot
    return d / np.linalg.norm(d)


def _contacts_of(hand: str) -> tuple[tuple[str, str], ...]:
    return abc._TABLE[hand][2]  # the letter the hand is named after


def design(model: ContactModel, only: list[str] | None = None) -> dict[str, tuple[tuple[float, ...], ...]]:
    lo, hi = np.array(model._lower), np.array(model._upper)
    out = dict(abc._HANDS)
    for name, (hand, target, finger_reg) in SEEDS.items():
        if only and name not in only:
            continue
        t0 = time.time()
        q0 = np.clip(np.array([0.0, 0.0, 0.0, *(v for f in hand for v in f)]), lo, hi)
        contacts = _contacts_of(name)
        free = np.arange(3, len(q0))
        weight = np.array([0.5 / (0.3 if abc.JOINT_NAMES[i].startswith("thumb") else finger_reg) for i in free])
        others = tuple(p for p in model.pairs if p not in contacts and p[::-1] not in contacts)

        def residuals(x: np.ndarray, q0: np.ndarray = q0, contacts=contacts, others=others, target=target,  # noqa: ANN001
                      weight=weight, free=free, along=THUMB_ALONG.get(name)) -> np.ndarray:
            q = q0.copy()
            q[free] = x
            d = model.distances(q, others)
            r = [np.where(d < 0.5e-3, (0.5e-3 - d) / 0.5e-3, 0.0), weight * (x - q0[free])]
            if contacts:
                r.append((model.distances(q, contacts) - 0.25e-3) / 0.5e-3)
            if target is not None:
                r.append((1e3 * abc.fingertips_in_palm(q)[0] - np.array(target)) / 5.0)
            if along is not None:
                r.append(5.0 * (thumb_direction(q) - along))
            return np.concatenate(r)

        sol = least_squares(residuals, q0[free], bounds=(lo[free], hi[free]), diff_step=1e-4, max_nfev=300)
        q = q0.copy()
        q[free] = sol.x
        # Rounded to 1e-3 rad inside the limits (a limit rounded outward would leave the range).
        q = np.clip(np.round(model.project(q, contacts).angles, 3), np.ceil(lo * 1e3) / 1e3, np.floor(hi * 1e3) / 1e3)
        gaps = model.distances(q, contacts) if contacts else np.zeros(0)
        print(f"{name}: deepest {1e3 * model.deepest(q):.2f} mm, contact gaps (mm) {np.round(1e3 * gaps, 2).tolist()}, "
              f"moved from the seed up to {np.abs(q - q0).max():.2f} rad ({time.time() - t0:.1f} s)", flush=True)
        out[name] = tuple(tuple(float(v) for v in q[i:i + 4]) for i in range(3, 23, 4))
    return out


def write_table(hands: dict[str, tuple[tuple[float, ...], ...]]) -> None:
    path = Path(abc.__file__)
    text = path.read_text()
    rows = "".join(f'    "{n}": ({", ".join(repr(f) for f in h)}),\n' for n, h in hands.items())
    new = re.sub(r"(    # design table begin\n).*?(    # design table end\n)", lambda m: m[1] + rows + m[2], text, flags=re.S)
    path.write_text(new)
    print(f"wrote {len(hands)} shapes into {path}")


def held(sim: HandSim, angles: np.ndarray, steps: int = 240, start: np.ndarray | None = None) -> tuple[float, float, float]:
    """Deepest penetration (m), largest joint error (rad) and fingertip drift (m) over a 1 s hold
    (from `start`, e.g. the open hand, the PD closing into the shape first)."""
    sim.reset(angles if start is None else start)
    deepest = 0.0
    for _ in range(steps):
        sim.step(angles)
        deepest = max(deepest, sim.penetration())
    q, _ = sim.joint_state()
    kin = abc._kinematics()
    return deepest, float(np.abs(q - angles).max()), float(np.abs(kin.fingertips(q) - kin.fingertips(angles)).max())


def elevation_deg(direction: np.ndarray) -> float:
    """Degrees above level (negative: below) of a direction in the elbow frame (z up)."""
    return float(np.degrees(np.arcsin(direction[2] / np.linalg.norm(direction))))


def pointing(angles: np.ndarray) -> dict[str, float]:
    """Elevation of the palm's finger axis and of each finger's last segment (tip minus its last joint)."""
    kin = abc._kinematics()
    fw = kin.forward(angles)
    out = {"palm": elevation_deg(abc.palm_rotation(angles)[:, 2])}
    for f in TIPS:
        out[f] = elevation_deg(fw.position(f"{f}_tip") - fw.position(f"{f}_distal"))
    return out


def report() -> None:
    shapes = abc.ALPHABET
    classes = abc.CLASSES
    print(f"{len(shapes)} entries, {len(classes)} classes; ASL twins: "
          + ", ".join(f"{n}={s.twin_of}" for n, s in shapes.items() if s.twin_of))
    rows = []
    for a, b in itertools.combinations(classes, 2):
        sa, sb = shapes[a], shapes[b]
        rows.append((abc.shape_distance_mm(sa.angles, sb.angles), abc.orientation_difference_deg(sa.angles, sb.angles),
                     a, b, bool(sa.movement or sb.movement)))
    rows.sort()
    print("\nclosest pairs of classes by handshape (RMS fingertips, palm frame):")
    for d, o, a, b, moving in rows[:12]:
        print(f"  {a}-{b}: {d:.1f} mm, orientation {o:.0f} deg{', movement' if moving else ''}")
    by_shape = [r for r in rows if r[1] < 45 and not r[4]]
    print(f"closest pair with the same orientation and no movement: {by_shape[0][2]}-{by_shape[0][3]} "
          f"{by_shape[0][0]:.1f} mm")
    print("\n| shape | class | contacts (gap mm) | orientation | deepest overlap (mm) | held in sim: deepest (mm), "
          "joint error (rad), tip drift (mm) | closed from the open hand: deepest (mm) |")
    print("|---|---|---|---|---|---|---|")
    worst_gap = deepest_model = deepest_held = 0.0
    with ContactModel(hand=abc.HAND) as model, HandSim(SimConfig(self_collision=True, hand_model=abc.HAND)) as sim:
        for name, s in shapes.items():
            gaps = model.distances(s.angles, s.contacts) if s.contacts else np.zeros(0)
            deep = model.deepest(s.angles)
            pen, err, drift = held(sim, s.angles)
            opened = np.zeros_like(s.angles)
            opened[:3] = s.angles[:3]  # the open hand, oriented as the shape
            closing = held(sim, s.angles, 480, opened)[0]
            worst_gap = max(worst_gap, *np.abs(gaps)) if len(gaps) else worst_gap
            deepest_model, deepest_held = max(deepest_model, deep), max(deepest_held, pen)
            contacts = ", ".join(f"{a}-{b} ({1e3 * g:.2f})" for (a, b), g in zip(s.contacts, gaps, strict=True))
            print(f"| {name} | {s.reads_as} | {contacts} | {s.orientation} | {1e3 * deep:.2f} | "
                  f"{1e3 * pen:.2f}, {err:.3f}, {1e3 * drift:.2f} | {1e3 * closing:.2f} |")
    print(f"\nworst contact gap {1e3 * worst_gap:.2f} mm; deepest overlap on the contact model {1e3 * deepest_model:.2f} mm; "
          f"deepest penetration held in the simulation {1e3 * deepest_held:.2f} mm")
    for name in ("K", "P", "G", "Q"):
        print(f"{name} pointing (degrees above level): "
              + ", ".join(f"{k} {v:.0f}" for k, v in pointing(shapes[name].angles).items()))
    for name, along in THUMB_ALONG.items():
        off = np.degrees(np.arccos(np.clip(thumb_direction(shapes[name].angles) @ np.array(along), -1.0, 1.0)))
        print(f"{name}: the thumb's last segment is {off:.0f} deg off the index's direction")
    kin = abc._kinematics()
    for letter, move in abc.MOVEMENTS.items():
        path = abc.movement_path(letter, 60)
        tip = np.array([kin.fingertips(q)[TIPS.index(move.tracer)] for q in path]) * 1e3
        span = tip.max(axis=0) - tip.min(axis=0)
        print(f"{letter}: the {move.tracer} tip spans x {span[0]:.0f}, y {span[1]:.0f}, z {span[2]:.0f} mm; "
              f"start {tip[0].round(0).tolist()}, end {tip[-1].round(0).tolist()}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--design", action="store_true", help="rerun the design and rewrite the module's table")
    ap.add_argument("--only", nargs="+", default=None, help="with --design: redesign only these shapes")
    args = ap.parse_args()
    if args.design:
        with ContactModel(hand=abc.HAND) as model:
            write_table(design(model, args.only))
        return
    report()


if __name__ == "__main__":
    main()
