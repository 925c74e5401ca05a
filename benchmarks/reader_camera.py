"""A camera that sees the robot: PyBullet renders the SiLa hand in each alphabet shape, palm to the
camera, and MediaPipe Hands looks at the frames; the letter reader reads what MediaPipe found.

    python benchmarks/reader_camera.py                      # prints the table
    python benchmarks/reader_camera.py --out docs/results   # also writes reader_camera.csv

For each shape of sila_core/motion/alphabet.py: whether MediaPipe detects a hand in the rendered
frame, and what the reader reads from MediaPipe's landmarks of it, beside what it reads from the
hand's own landmarks (forward kinematics, as `spell` reads it). Frames go to OUT/reader_camera/.
"""

from __future__ import annotations

import argparse
import csv
import sys
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))


def render(client: int, eye: np.ndarray, target: np.ndarray, up: np.ndarray, size: int) -> np.ndarray:
    import pybullet as p

    view = p.computeViewMatrix(eye.tolist(), target.tolist(), up.tolist(), physicsClientId=client)
    proj = p.computeProjectionMatrixFOV(40.0, 1.0, 0.05, 3.0, physicsClientId=client)
    _, _, rgba, _, _ = p.getCameraImage(size, size, view, proj, renderer=p.ER_TINY_RENDERER,
                                        lightDirection=(eye - target).tolist(), physicsClientId=client)
    return np.asarray(rgba, dtype=np.uint8).reshape(size, size, 4)[..., :3].copy()


def main() -> None:
    import cv2

    from sila_core.extraction.angles import palm_frame, skeleton_from_angles
    from sila_core.extraction.mediapipe_hands import HandDetector
    from sila_core.motion.alphabet import ALPHABET
    from sila_core.reader import default_reader, reads_right, viewer_landmarks
    from sila_core.sim import HandSim

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--size", type=int, default=480, help="frame width and height (px)")
    ap.add_argument("--distance", type=float, default=0.45, help="camera to hand (m)")
    ap.add_argument("--out", type=Path, default=REPO / "artifacts" / "benchmarks" / "reader")
    args = ap.parse_args()
    frames = args.out / "reader_camera"
    frames.mkdir(parents=True, exist_ok=True)
    reader = default_reader()
    open_hand = skeleton_from_angles(np.zeros(15))
    u, _, n = palm_frame(open_hand)  # the palm's length and its normal (palm side), in the palm frame
    target = open_hand.mean(axis=0)
    eye = target + args.distance * n
    rows = []
    with HandSim() as sim, HandDetector(static_image_mode=True) as detector:
        for name, shape in ALPHABET.items():
            sim.reset(shape.angles)
            rgb = render(sim._client, eye, target, u, args.size)
            cv2.imwrite(str(frames / f"{name}.png"), cv2.cvtColor(rgb, cv2.COLOR_RGB2BGR))
            dets = detector.detect(rgb)
            own = reader.read(viewer_landmarks(shape.angles))[0]
            row = {"shape": name, "detected": bool(dets), "read_from_camera": "", "probability": "",
                   "right_from_camera": False, "read_from_kinematics": own.nearest,
                   "right_from_kinematics": reads_right(name, own.nearest)}
            if dets:
                d = max(dets, key=lambda d: d.image_area)
                img = d.image_landmarks * np.array([d.image_aspect, 1.0, 1.0])
                r = reader.read(img[None], d.world_landmarks[None])[0]
                row.update(read_from_camera=r.nearest, probability=round(r.probability, 3),
                           right_from_camera=reads_right(name, r.nearest))
            rows.append(row)
    with (args.out / "reader_camera.csv").open("w", newline="") as fh:
        w = csv.DictWriter(fh, list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    det = sum(r["detected"] for r in rows)
    print(f"MediaPipe detected a hand in {det}/{len(rows)} rendered shapes; read as meant from the camera "
          f"{sum(r['right_from_camera'] for r in rows)}/{len(rows)}, from the kinematics "
          f"{sum(r['right_from_kinematics'] for r in rows)}/{len(rows)}\n")
    print("| shape | detected | read from the camera | p | read from the kinematics |\n|---|---|---|---|---|")
    for r in rows:
        print(f"| {r['shape']} | {'yes' if r['detected'] else 'no'} | {r['read_from_camera']} | {r['probability']} | "
              f"{r['read_from_kinematics']} |")
    print(f"\nwrote {args.out / 'reader_camera.csv'} and the frames in {frames}")


if __name__ == "__main__":
    main()
