"""Each hand model fitted to the same real MediaPipe landmarks: how closely, and how fast.

MediaPipe Hands runs once per input (the shared ASL digit photos in static mode, each shared video
in tracking mode, the hand chosen as `extract` chooses it); then each hand model is fitted to the
same landmarks with the extraction's default `FitConfig` (photos independently, video frames each
from the previous one), as `extract --hand-model NAME` fits them. Per frame it measures the fitted
hand's landmarks against MediaPipe's:

  world RMS   sqrt(mean over the 21 landmarks of |fitted - MediaPipe world landmark|^2), mm
  image RMS   the same in the image plane (x, y), in mm on the hand (image units x world / image scale)
  wrist at limit (human23)  the share of frames with forearm rotation, wrist flexion or deviation at
              a joint limit: where the upright-forearm assumption cannot hold

and the fit's own speed (frames per second of wall clock and of this process's CPU time, MediaPipe
excluded). On the digit photos it also reads each fitted pose against that hand's digits 0-9 (its
alphabet, `sila_core.motion.alphabet.alphabet(hand)`) by the RMS fingertip distance:
`readout_palm` in the palm's frame (the handshape alone; `alphabet_human23.shape_distance_mm` on
human23), `readout_extract` as the extraction's own read-out reads a motion of that hand
(`readout.classify`, "fingertips": on human23 the handshape in the palm frame with the palm's
orientation beside it, so the digits, all held upright, read as by the handshape alone; on paper15
the root is the palm), `readout_root` by the fingertips in the hand's root frame (the elbow on
human23, where a lean of the wrist moves every fingertip), and on paper15 `readout_angles`, the
extraction's default (calibrated angle) distance, whose figure on these photos is in
sila_core/extraction/README.md. On the photos of 4, `--thumb-reach` also asks whether
human23's thumb can reach MediaPipe's: the RMS over the thumb's MCP, IP and tip landmarks of the
fit, and of the best thumb on a 14^4 grid over its four joints' ranges (the rest of the fit
kept), one row per photo. The hands fitted are paper15 and human23; the robot hands are
fitted as human23 and retargeted (`extract --hand-model shadow|leap`). Writes one CSV row per
input (and per digit) and hand model.

    python benchmarks/extraction_hands.py [--data ../shared/data] [--out docs/results/extraction_hands.csv]
        [--thumb-reach docs/results/extraction_thumb_reach.csv]
"""

from __future__ import annotations

import argparse
import csv
import os
import time
from pathlib import Path

import numpy as np

from sila_core.extraction.fit import FitConfig, fit_frames, right_handed
from sila_core.extraction.fit import fitted_landmarks as paper15_landmarks
from sila_core.extraction.fit_tree import THUMB_JOINTS, _split, fit_tree_series, tree_skeleton
from sila_core.extraction.fit_tree import fitted_landmarks as tree_landmarks
from sila_core.extraction.mediapipe_hands import HandDetector
from sila_core.extraction.pipeline import ExtractionConfig, _choose_track, _detect_video, image_files, read_image
from sila_core.model.kinematics import HandKinematics
from sila_core.motion.alphabet import alphabet
from sila_core.motion.alphabet_human23 import shape_distance_mm
from sila_core.motion.readout import ReadoutConfig, classify

REPO = Path(__file__).resolve().parents[1]
DEFAULT_DATA = Path(os.environ.get("SILA_SHARED_DATA", REPO.parent / "shared" / "data"))
FIELDS = ("source", "hand_model", "frames", "world_rms_mm_median", "world_rms_mm_mean", "world_rms_mm_p90",
          "image_rms_mm_median", "image_rms_mm_mean", "wrist_at_limit", "readout_palm", "readout_extract", "readout_root",
          "readout_angles",
          "fit_frames_per_s", "fit_frames_per_cpu_s")
DIGITS = tuple(str(d) for d in range(10))
FITTED = ("paper15", "human23")  # the hands the fit itself takes (the robots come through human23's)


def fit_hand(model: str, world: np.ndarray, image_xy: np.ndarray, right: bool, sequential: bool
             ) -> tuple[np.ndarray, np.ndarray, np.ndarray, float, float, list]:
    """Per frame world and image RMS (mm; NaN where not detected) and wrist-at-limit flags, the
    fit's wall and CPU seconds, and its angles (None where not detected)."""
    config = FitConfig()
    w0, c0 = time.perf_counter(), time.process_time()
    if model == "paper15":
        fits = fit_frames(world, image_xy, right, config, sequential)
    else:
        fits = fit_tree_series(model, world, image_xy, right, config, sequential).fits
    wall, cpu = time.perf_counter() - w0, time.process_time() - c0
    # Compare in the geometry the fit worked in (a left hand mirrored; distances are unchanged).
    world_r, image_r = right_handed(world, image_xy, right)
    n = len(fits)
    w_rms, i_rms, at_limit = np.full(n, np.nan), np.full(n, np.nan), np.zeros(n, dtype=bool)
    sk = tree_skeleton(model) if model != "paper15" else None
    for t, f in enumerate(fits):
        if f is None:
            continue
        if sk is None:
            fw, fi = paper15_landmarks(f.params)
            to_m = f.params[18] / f.params[22]
        else:
            fw, fi = tree_landmarks(sk, f.params)
            to_m = f.params[sk.num_joints] / f.params[sk.num_joints + 4]
            wr = list(sk.wrist)
            at_limit[t] = bool(np.any((f.angles[wr] <= sk.lower[wr] + 1e-3) | (f.angles[wr] >= sk.upper[wr] - 1e-3)))
        w_rms[t] = 1e3 * np.sqrt(((fw - world_r[t]) ** 2).sum(axis=1).mean())
        i_rms[t] = 1e3 * to_m * np.sqrt(((fi - image_r[t]) ** 2).sum(axis=1).mean())
    return w_rms, i_rms, at_limit, wall, cpu, [None if f is None else f.angles for f in fits]


def read_digits(model: str, angles: np.ndarray) -> dict[str, list[str]]:
    """The nearest digit of this hand's alphabet for each of (N, n) poses, by each distance."""
    read = [r.nearest for r in classify(angles, ReadoutConfig(names=DIGITS, distance="fingertips", hand_model=model))]
    if model == "paper15":
        angle = [r.nearest for r in classify(angles, ReadoutConfig(names=DIGITS, distance="angles"))]
        return {"palm": read, "extract": read, "root": read, "angles": angle}
    lib = alphabet(model)
    kin = HandKinematics(hand=model)
    shape = np.array([[shape_distance_mm(a, lib[d].angles) for d in DIGITS] for a in angles])
    lib_tips = np.array([kin.fingertips(lib[d].angles) for d in DIGITS])
    root = np.array([np.sqrt(((kin.fingertips(a) - lib_tips) ** 2).sum(axis=-1).mean(axis=-1)) for a in angles])
    return {"palm": [DIGITS[k] for k in shape.argmin(axis=1)], "extract": read,
            "root": [DIGITS[k] for k in root.argmin(axis=1)]}


def thumb_reach(photos: list, digit: int = 4, steps: int = 14) -> list[dict]:
    """Per photo of `digit`: human23's fitted thumb against MediaPipe's (RMS over the thumb's MCP,
    IP and tip world landmarks, mm) and the best thumb on a grid over its joints' ranges, the rest
    of the fitted hand, its scale and offset kept."""
    sk = tree_skeleton("human23")
    names = HandKinematics(hand="human23").hand.joint_names
    idx = [names.index(n) for n in THUMB_JOINTS]
    axes = [np.linspace(sk.lower[j], sk.upper[j], steps) for j in idx]
    grid = np.stack(np.meshgrid(*axes, indexing="ij"), -1).reshape(-1, len(idx))
    marks = [2, 3, 4]
    out = []
    for d, world, image_xy, right in photos:
        if d != digit:
            continue
        fit = fit_tree_series("human23", world[None], image_xy[None], right, FitConfig(), False).fits[0]
        q, sw, tw, _, _ = _split(fit.params, sk.num_joints)
        target = right_handed(world[None], image_xy[None], right)[0][0][marks]
        cand = np.repeat(q[None], len(grid), axis=0)
        cand[:, idx] = grid
        err = 1e3 * np.sqrt(((sw * sk.points_batch(cand)[:, marks] + tw - target) ** 2).sum(-1).mean(-1))
        fitted = 1e3 * np.sqrt(((sw * sk.points(q)[marks] + tw - target) ** 2).sum(-1).mean())
        best = grid[int(err.argmin())]
        at_limit = [n for n, j, v in zip(THUMB_JOINTS, idx, best, strict=True)
                    if v <= sk.lower[j] + 1e-6 or v >= sk.upper[j] - 1e-6]
        out.append({"digit": digit, "fitted_thumb_rms_mm": f"{fitted:.1f}", "best_thumb_rms_mm": f"{err.min():.1f}",
                    **{f"best_{n}": f"{v:.3f}" for n, v in zip(THUMB_JOINTS, best, strict=True)},
                    "best_at_limit": " ".join(at_limit)})
    return out


def row(source: str, model: str, w: np.ndarray, i: np.ndarray, lim: np.ndarray, wall: float, cpu: float,
        reads: dict[str, np.ndarray] | None = None) -> dict:
    ok = np.isfinite(w)
    k = int(ok.sum())
    return {
        "source": source, "hand_model": model, "frames": k,
        "world_rms_mm_median": f"{np.median(w[ok]):.2f}", "world_rms_mm_mean": f"{w[ok].mean():.2f}",
        "world_rms_mm_p90": f"{np.percentile(w[ok], 90):.2f}",
        "image_rms_mm_median": f"{np.median(i[ok]):.2f}", "image_rms_mm_mean": f"{i[ok].mean():.2f}",
        "wrist_at_limit": f"{lim[ok].mean():.3f}" if model != "paper15" else "",
        **{f"readout_{d}": f"{int(r.sum())}/{r.size}" for d, r in (reads or {}).items()},
        "fit_frames_per_s": f"{k / max(wall, 1e-9):.1f}", "fit_frames_per_cpu_s": f"{k / max(cpu, 1e-9):.1f}",
    }


def digit_landmarks(root: Path) -> list[tuple[int, np.ndarray, np.ndarray, bool]]:
    """(digit, world, image x-y (aspect-corrected), right) of the larger hand in each photo."""
    out = []
    with HandDetector(static_image_mode=True, config=ExtractionConfig().detector) as det:
        for digit in range(10):
            for path in image_files(root / str(digit)):
                dets = det.detect(read_image(path))
                if dets:
                    d = max(dets, key=lambda d: d.image_area)
                    out.append((digit, d.world_landmarks, d.image_landmarks[:, :2] * np.array([d.image_aspect, 1.0]),
                                d.right_geometry))
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--data", type=Path, default=DEFAULT_DATA)
    ap.add_argument("--out", type=Path, default=REPO / "docs" / "results" / "extraction_hands.csv")
    ap.add_argument("--thumb-reach", type=Path, default=None, help="also write the thumb-reach rows (photos of 4) here")
    args = ap.parse_args()
    print(f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} CPUs")
    rows = []
    photos = digit_landmarks(args.data / "images" / "asl_digits" / "Dataset")
    digits = np.array([p[0] for p in photos])
    if args.thumb_reach is not None:
        reach = thumb_reach(photos)
        args.thumb_reach.parent.mkdir(parents=True, exist_ok=True)
        with args.thumb_reach.open("w", newline="") as fh:
            writer = csv.DictWriter(fh, list(reach[0]))
            writer.writeheader()
            writer.writerows(reach)
        for r in reach:
            print("  ".join(str(v) for v in r.values()))
        rms = np.array([float(r["best_thumb_rms_mm"]) for r in reach])
        print(f"thumb reach on {len(reach)} photos of 4: best thumb RMS median {np.median(rms):.1f} mm "
              f"(range {rms.min():.1f}-{rms.max():.1f}); wrote {args.thumb_reach}")
    for model in FITTED:
        res = [fit_hand(model, w[None], i[None], r, sequential=False) for _, w, i, r in photos]
        w, i, lim = (np.concatenate([x[k] for x in res]) for k in range(3))
        wall, cpu = np.array([x[3] for x in res]), np.array([x[4] for x in res])
        reads = {d: np.array(v) == digits.astype(str)
                 for d, v in read_digits(model, np.array([x[5][0] for x in res])).items()}
        rows.append(row(f"asl_digits ({len(photos)} photos)", model, w, i, lim, wall.sum(), cpu.sum(), reads))
        for d in range(10):
            m = digits == d
            rows.append(row(f"asl_digits/{d}", model, w[m], i[m], lim[m], wall[m].sum(), cpu[m].sum(),
                            {k: v[m] for k, v in reads.items()}))
    config = ExtractionConfig()
    for video in sorted((args.data / "video").glob("*.mp4")):
        per_frame, fps, aspect = _detect_video(video, config, None)
        track, _ = _choose_track(per_frame, "auto", config.min_detection_rate, True, fps, aspect, config.holds)
        image_xy = track.image_landmarks[..., :2] * np.array([aspect, 1.0])
        for model in FITTED:
            rows.append(row(video.name, model, *fit_hand(model, track.world_landmarks, image_xy, track.right, True)[:5]))
    args.out.parent.mkdir(parents=True, exist_ok=True)
    with args.out.open("w", newline="") as fh:
        writer = csv.DictWriter(fh, FIELDS, restval="")
        writer.writeheader()
        writer.writerows(rows)
    for r in rows:
        print("  ".join(f"{r.get(k, '')}" for k in FIELDS))
    print(f"wrote {args.out}; load average {os.getloadavg()[0]:.1f}")


if __name__ == "__main__":
    main()
