"""Controllers without learning on every letter: retargeting, the feedback zero point, lookahead.

    python benchmarks/controllers.py                       # prints the table, writes the CSV
    python benchmarks/controllers.py --out docs/results/controllers.csv

Each score is the fixed 2000-step protocol (sila_core.evaluation): deterministic, so a rerun on
any host gives the same numbers to the last digit. Rows: the paper authors' letters A-F (from
../shared/data/deepmimic_motions, skipped where absent) and SiLa's own shipped letters, each with
the hand's self-collision on (the default) and off. "overlap" is the deepest the retargeted hand
goes into itself: with contact on, the simulator's deepest contact; with contact off, the deepest
overlap of the collision shapes in the angles it reached (every 10th step).
"""

from __future__ import annotations

import argparse
import csv
import dataclasses
import sys
from pathlib import Path

from sila_core.control import make_controller
from sila_core.env import EnvConfig
from sila_core.evaluation import evaluate, evaluate_lookahead, evaluate_retargeting
from sila_core.motion import load_motion, shipped_motion_path
from sila_core.sim import SimConfig
from sila_core.sim.contact import ContactModel

REPO = Path(__file__).resolve().parents[1]
AUTHORS = REPO.parent / "shared" / "data" / "deepmimic_motions"
LETTERS = "ABCDEF"
COLUMNS = ("motions", "letter", "contact", "retargeting", "feedback_zero_point", "lookahead", "half_gap",
           "retargeting_overlap_mm")


def rows(authors_dir: Path, contacts: tuple[str, ...] = ("on", "off")) -> list[dict]:
    sources = []
    if (authors_dir / "A.txt").is_file():
        sources += [("authors", L, authors_dir / f"{L}.txt") for L in LETTERS]
    else:
        print(f"controllers.py: {authors_dir} not found; only SiLa's letters", file=sys.stderr)
    sources += [("sila", L, shipped_motion_path(L)) for L in LETTERS]
    out = []
    with ContactModel() as shapes:
        for (group, letter, path), contact in ((src, c) for src in sources for c in contacts):
            motion = load_motion(path)
            sim = SimConfig(self_collision=contact == "on")
            retarget = evaluate_retargeting(motion, env_config=EnvConfig(sim=sim))
            feedback, feedback_env = make_controller("feedback")
            feedback_env = dataclasses.replace(feedback_env, sim=sim)
            if contact == "on":
                overlap = float(retarget.trace.penetration.max())
            else:
                overlap = max(shapes.deepest(q) for q in retarget.trace.sim_angles[::10])
            out.append({
                "motions": group, "letter": letter, "contact": contact, "retargeting": round(retarget.total, 2),
                "feedback_zero_point": round(evaluate(feedback, motion, 2000, feedback_env).total, 2),
                "lookahead": round(evaluate_lookahead(motion, env_config=EnvConfig(sim=sim)).total, 2),
                "half_gap": round(retarget.total + (2000.0 - retarget.total) / 2, 2),
                "retargeting_overlap_mm": round(1e3 * overlap, 2),
            })
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--authors", type=Path, default=AUTHORS, help="folder of the authors' DeepMimic letters")
    ap.add_argument("--out", type=Path, default=REPO / "artifacts" / "benchmarks" / "controllers.csv")
    args = ap.parse_args()
    table = rows(args.authors)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    with args.out.open("w", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=COLUMNS)
        writer.writeheader()
        writer.writerows(table)
    print("| motions | letter | contact | retargeting | feedback zero point | 1-step lookahead | half-gap | overlap (mm) |")
    print("|---|---|---|---|---|---|---|---|")
    for r in table:
        print(f"| {r['motions']} | {r['letter']} | {r['contact']} | {r['retargeting']:.2f} | {r['feedback_zero_point']:.2f} | "
              f"{r['lookahead']:.2f} | {r['half_gap']:.2f} | {r['retargeting_overlap_mm']:.2f} |")
    print(f"\nwrote {args.out}")


if __name__ == "__main__":
    main()
