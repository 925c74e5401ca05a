"""`sila-orchestrate read MOTION`: the handshape read-out of any motion file."""

from __future__ import annotations

import argparse
from pathlib import Path

from sila_core.motion import load_motion
from sila_core.motion.readout import DISTANCES, LIBRARIES, ReadoutConfig, format_readout, read_motion
from sila_core.reader.readout import READERS, format_human_readout, read_held_angles

NAME = "read"
HELP = "Print a motion's held handshapes and the nearest named shape of each (Parquet or DeepMimic JSON)."


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("motion", type=Path, help="a motion file: SiLa Parquet, or DeepMimic JSON (.json/.txt)")
    p.add_argument(
        "--library",
        choices=tuple(LIBRARIES),
        default="all",
        help="which named shapes to choose from (default all: the ASL letters A-Z and digits 0-9)",
    )
    p.add_argument(
        "--distance",
        choices=DISTANCES,
        default=None,
        help="angles (default on paper15: calibrated weighted joint angles, for real footage) or fingertips (mm; "
        "the only one, and the default, on another hand model)",
    )


    p.add_argument(
        "--reader",
        choices=READERS,
        default="templates",
        help="templates (default: the nearest of SiLa's own shapes, which reads held-out real photos better from "
        "their fitted angles) or human (the classifier trained on real signers, on the SiLa hand's landmarks)",
    )


def run(args: argparse.Namespace) -> int:
    motion = load_motion(args.motion)  # MotionError (one line, exit 2) for a missing or bad file
    distance = args.distance or ("angles" if motion.hand_model == "paper15" else "fingertips")
    config = ReadoutConfig(names=LIBRARIES[args.library], distance=distance, hand_model=motion.hand_model)
    name = f"{args.motion} ({motion.num_frames} frames at {motion.fps:g} fps)"
    held = read_motion(motion, config)
    if args.reader == "human":
        print(format_human_readout(name, read_held_angles(held, hand=motion.hand_model)))
    else:
        print(format_readout(name, held, config))
    return 0
