"""`sila-orchestrate extract INPUT --out FILE.parquet`: a reference motion from video or images."""

from __future__ import annotations

import argparse
import dataclasses
import importlib
import os
import sys
import time
from pathlib import Path
from typing import Any

import cv2
import numpy as np

from sila_core.errors import ExtractionError, SiLaError
from sila_core.extraction.fit import METHODS
from sila_core.extraction.mediapipe_hands import DetectorConfig
from sila_core.extraction.pipeline import (
    ExtractionConfig,
    ExtractionResult,
    check_output_path,
    extract,
    input_kind,
    iter_video_frames,
    read_image,
    readout_config,
    readout_text,
)
from sila_core.extraction.smoothing import OneEuroConfig, TrimConfig
from sila_core.model.hands import HAND_MODELS
from sila_core.motion.letters import StaticMotionTiming
from sila_core.motion.readout import HeldShape, read_motion
from sila_core.reader.readout import READERS, format_human_readout, human_readout_json, read_landmark_spans

# FFmpeg's own log lines would follow our one-line errors (see capture).
os.environ.setdefault("OPENCV_FFMPEG_LOGLEVEL", "-8")

NAME = "extract"
HELP = "Extract a reference motion (Parquet) from a video, an image or a folder of images with MediaPipe Hands."
RECORDINGS_MODULE = "orchestrator.recordings"


def add_arguments(p: argparse.ArgumentParser) -> None:
    d, s, t = ExtractionConfig(), OneEuroConfig(), StaticMotionTiming()
    p.add_argument("input", type=Path, help="a video file, an image, or a folder of images")
    p.add_argument("--out", required=True, type=Path, help="output motion, FILE.parquet")
    p.add_argument(
        "--hand",
        choices=("auto", "right", "left"),
        default=d.hand,
        help="which hand, by its shape in the footage (default auto: the signing hand, the one that holds a "
        "shape and does not point at the other; for images the larger)",
    )
    p.add_argument(
        "--method",
        choices=METHODS,
        default=d.method,
        help=f"angles: fit = the SiLa hand fitted to image and world landmarks, vectors = from bone vectors "
        f"(default {d.method})",
    )
    p.add_argument(
        "--hand-model",
        choices=HAND_MODELS,
        default=d.hand_model,
        help=f"the hand model the motion is for (default {d.hand_model}; human23 fits its wrist, forearm, "
        "abduction and opposition, with the forearm assumed upright and the signer facing the camera; "
        "the robot hands shadow and leap take human23's fit, retargeted frame by frame)",
    )
    p.add_argument(
        "--read",
        action="store_true",
        help="print the handshape read-out (held shapes, nearest named shape, runner-up); it is saved in the "
        "motion's metadata (and the recording) either way",
    )
    p.add_argument(
        "--reader",
        choices=READERS,
        default="human",
        help="who reads the held shapes: human (default: the classifier trained on real signers, on MediaPipe's "
        "landmarks) or templates (the nearest of SiLa's own alphabet shapes); the templates' read-out is saved "
        "in the metadata either way",
    )
    p.add_argument("--fps", type=float, default=d.fps, help=f"frame rate of the motion (default {d.fps:g})")
    p.add_argument("--record", type=Path, default=None, help="also write a Rerun recording (FILE.rrd)")
    p.add_argument("--overwrite", action="store_true", help="replace an existing output file instead of refusing")
    p.add_argument("--trim", action="store_true", help="keep only the part where the hand moves")
    p.add_argument(
        "--min-detection-rate",
        type=float,
        default=d.min_detection_rate,
        help=f"fail below this fraction of frames with the hand (default {d.min_detection_rate:g})",
    )
    p.add_argument(
        "--max-gap",
        type=float,
        default=d.max_gap_s,
        help=f"interpolate gaps in detection up to this many seconds (default {d.max_gap_s:g})",
    )
    p.add_argument(
        "--min-cutoff",
        type=float,
        default=s.min_cutoff_hz,
        help=f"One-Euro minimum cutoff, Hz (default {s.min_cutoff_hz:g})",
    )
    p.add_argument("--beta", type=float, default=s.beta, help=f"One-Euro speed coefficient (default {s.beta:g})")
    p.add_argument(
        "--hold", type=float, default=t.hold_s, help=f"images: seconds the handshape is held (default {t.hold_s:g})"
    )
    p.add_argument(
        "--transition",
        type=float,
        default=t.transition_s,
        help=f"images: seconds from open hand to the shape and back (default {t.transition_s:g})",
    )
    p.add_argument(
        "--max-hands",
        type=int,
        choices=(1, 2),
        default=DetectorConfig().max_num_hands,
        help="hands MediaPipe looks for (default 2, so --hand can choose; 1 is about twice as fast on video)",
    )
    p.add_argument(
        "--feasible",
        action="store_true",
        help="move each frame to the nearest pose where the SiLa hand's fingers do not pass through each other",
    )
    p.add_argument("--quiet", action="store_true", help="no progress lines")


class _ProgressPrinter:
    """Progress on stderr: frames processed and the detection rate so far, a few times a run."""

    def __init__(self, label: str, enabled: bool) -> None:
        self.label, self.enabled = label, enabled
        self.last = time.monotonic()

    def __call__(self, done: int, total: int, with_hand: int) -> None:
        now = time.monotonic()
        final = total > 0 and done >= total
        if not self.enabled or (now - self.last < 2.0 and not final):
            return
        self.last = now
        of = f"/{total}" if total else ""
        print(f"{self.label}: {done}{of} processed, hand detected in {with_hand / done:.1%} so far", file=sys.stderr)


def _recording_writer() -> Any | None:
    try:
        module = importlib.import_module(RECORDINGS_MODULE)
    except ImportError:
        return None
    return getattr(module, "write_extraction_recording", None)


def _write_recording(path: Path, result: ExtractionResult, writer: Any, readout: str) -> None:
    if result.kind == "video":
        frames: Any = iter_video_frames(result.source)
        fps = result.source_fps
    else:
        frames = (read_image(p) for p in result.image_paths)
        fps = 1.0  # one image per "frame" of the recording
    writer(
        path,
        frames=frames,
        landmarks_2d=result.image_landmarks[..., :2],
        world_landmarks=result.world_landmarks,
        raw_angles=result.raw_angles,
        smoothed_angles=result.smoothed_angles,
        fps=fps,
        metadata={"video_path": str(result.source), "motion": result.motion.name, **result.motion.metadata},
        texts={"readout": readout},
        hand=result.motion.hand_model,
    )


def _frame_aspect(result: ExtractionResult) -> np.ndarray:
    """Each frame's (or image's) width / height: MediaPipe normalises image x and y apart."""
    if result.kind == "video":
        cap = cv2.VideoCapture(str(result.source))
        try:
            w, h = cap.get(cv2.CAP_PROP_FRAME_WIDTH), cap.get(cv2.CAP_PROP_FRAME_HEIGHT)
        finally:
            cap.release()
        return np.full(result.frames_total, w / h if w > 0 and h > 0 else 1.0)
    return np.array([(lambda im: im.shape[1] / im.shape[0])(read_image(p)) for p in result.image_paths])


def _human_readout(result: ExtractionResult, held: list[HeldShape]) -> list:
    """The reader on MediaPipe's landmarks: for video, over the source frames of each held shape
    (the motion starts at the first kept frame, at the motion's own rate); for images, each image."""
    aspect = _frame_aspect(result)
    if result.kind == "video":
        first = int(result.motion.metadata["kept_frames"].split("-")[0])
        fps = result.source_fps
        spans = [(first + int(round(h.start_s * fps)), first + int(round(h.end_s * fps)) + 1) for h in held]
        times = [(h.start_s, h.end_s) for h in held]
        return read_landmark_spans(result.image_landmarks, result.world_landmarks, aspect, spans, times)
    spans = [(i, i + 1) for i in range(result.frames_total)]
    read = read_landmark_spans(result.image_landmarks, result.world_landmarks, aspect, spans, [(0.0, 0.0)] * len(spans))
    seen = [p.name for p, d in zip(result.image_paths, result.detected, strict=True) if d]
    return [dataclasses.replace(h, image=name) for h, name in zip(read, seen, strict=True)]


def run(args: argparse.Namespace) -> int:
    src: Path = args.input
    kind = input_kind(src)  # missing file / empty folder fail here, before anything else
    out = check_output_path(args.out, overwrite=args.overwrite, inputs=(src,))
    writer = None
    if args.record is not None:
        writer = _recording_writer()
        if writer is None:
            print(
                f"warning: --record skipped: {RECORDINGS_MODULE}.write_extraction_recording is not available",
                file=sys.stderr,
            )
        else:
            # Checked here without creating folders, so that a failed extraction leaves nothing behind.
            check_output_path(args.record, "--record", (".rrd",), overwrite=args.overwrite, inputs=(src,))
    timing = StaticMotionTiming(hold_s=args.hold, transition_s=args.transition, release_s=args.transition)
    config = ExtractionConfig(
        hand=args.hand,
        fps=args.fps,
        min_detection_rate=args.min_detection_rate,
        max_gap_s=args.max_gap,
        smoothing=OneEuroConfig(min_cutoff_hz=args.min_cutoff, beta=args.beta),
        trim=TrimConfig() if args.trim else None,
        static_timing=timing,
        detector=DetectorConfig(max_num_hands=args.max_hands),
        method=args.method,
        feasible=args.feasible,
        hand_model=args.hand_model,
    )
    unit = "frames" if kind == "video" else "images"
    started = time.monotonic()
    result = extract(src, config, _ProgressPrinter(f"{src.name} {unit}", not args.quiet))
    elapsed = time.monotonic() - started
    # The pipeline put the read-out in the motion's metadata; the same reading, as text, goes
    # into the recording and (with --read) to stdout.
    readout = readout_text(result.motion, config)
    if args.reader == "human":
        human = _human_readout(result, read_motion(result.motion, readout_config(config)))
        result = dataclasses.replace(result, motion=dataclasses.replace(
            result.motion, metadata={**result.motion.metadata, "readout_reader": human_readout_json(human)}))
        readout = readout + "\n" + format_human_readout(result.motion.name, human)
    if writer is not None:
        try:
            _write_recording(args.record, result, writer, readout)
        except SiLaError:
            raise
        except Exception as exc:  # a recording bug must not look like a traceback from extract
            raise ExtractionError(f"{args.record}: recording failed ({type(exc).__name__}: {exc})") from None
    try:
        result.motion.save(out)
    except SiLaError:
        if args.record is not None and writer is not None:
            Path(args.record).unlink(missing_ok=True)
        raise
    m = result.motion
    print(
        f"wrote {out}: {m.num_frames} frames at {m.fps:g} fps ({m.duration:.2f} s) from {result.frames_total} {unit}, "
        f"hand {result.hand_reason}, detection rate {result.detection_rate:.1%}, "
        f"{result.frames_total / max(elapsed, 1e-9):.1f} {unit}/s"
    )
    if writer is not None:
        print(f"wrote {args.record}")
    if args.read:
        print(readout)
    return 0
