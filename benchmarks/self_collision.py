"""How far the SiLa hand passes through itself in each handshape of the alphabet.

    python benchmarks/self_collision.py [--csv OUT.csv]

For the open hand and each distinct shape of `sila_core.motion.alphabet`: on the collision
shapes (`sila_core.sim.contact.ContactModel`, PyBullet's distances, parent-child pairs
excluded) the number of overlapping link pairs, the deepest overlap and its pair; then in the
simulation (self-collision on), the deepest contact while the PD holds the shape for 1 s from
the shape itself, and, from the open hand, while it closes into the shape and holds it.
"""

from __future__ import annotations

import argparse
import csv
from pathlib import Path

import numpy as np

from sila_core.motion.alphabet import ALPHABET
from sila_core.sim import HandSim
from sila_core.sim.contact import ContactModel


def held_penetration(angles: np.ndarray, start: np.ndarray, steps: int = 240) -> float:
    with HandSim() as sim:
        sim.reset(start)
        deepest = 0.0
        for _ in range(steps):
            sim.step(angles)
            deepest = max(deepest, sim.penetration())
    return deepest


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--csv", type=Path, default=None)
    args = ap.parse_args()
    rows = []
    shapes = {"open hand": np.zeros(15), **{n: s.angles for n, s in ALPHABET.items() if not s.twin_of}}
    with ContactModel() as model:
        for name, angles in shapes.items():
            hits = model.overlaps(angles)
            deepest = hits[0] if hits else (0.0, "", "")
            rows.append({
                "shape": name, "overlapping_pairs": len(hits), "deepest_mm": round(1e3 * deepest[0], 2),
                "deepest_pair": f"{deepest[1]}-{deepest[2]}" if hits else "",
                "held_mm": round(1e3 * held_penetration(angles, angles), 2),
                "closing_mm": round(1e3 * held_penetration(angles, np.zeros(15), 480), 2),
            })
    print("| shape | overlapping pairs | deepest (mm) | deepest pair | held in sim (mm) | closed from open (mm) |")
    print("|---|---|---|---|---|---|")
    for r in rows:
        print(f"| {r['shape']} | {r['overlapping_pairs']} | {r['deepest_mm']:.2f} | {r['deepest_pair']} | "
              f"{r['held_mm']:.2f} | {r['closing_mm']:.2f} |")
    if args.csv is not None:
        with args.csv.open("w", newline="") as fh:
            writer = csv.DictWriter(fh, fieldnames=list(rows[0]))
            writer.writeheader()
            writer.writerows(rows)


if __name__ == "__main__":
    main()
