"""`sila-orchestrate capture --camera 0 --seconds 5 --out clip.mp4`: record a webcam clip."""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

from sila_core.extraction.capture import CaptureConfig, check_clip_path, record_clip

# FFmpeg's own log lines ("[cdgraphics @ 0x...] buffer too small") would follow our one-line
# errors; OpenCV reads this when it first opens a stream. -8: AV_LOG_QUIET.
os.environ.setdefault("OPENCV_FFMPEG_LOGLEVEL", "-8")

NAME = "capture"
HELP = "Record a clip from a webcam with OpenCV (for `extract`)."


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--camera", default="0", help="camera index (default 0), or a video file or stream URL")
    p.add_argument("--seconds", type=float, default=5.0, help="clip length in seconds (default 5)")
    p.add_argument("--out", required=True, type=Path, help="output video (.mp4 or .avi)")
    p.add_argument("--fps", type=float, default=0.0, help="frame rate (default: the camera's own)")
    p.add_argument("--width", type=int, default=0, help="frame width to ask the camera for")
    p.add_argument("--height", type=int, default=0, help="frame height to ask the camera for")
    p.add_argument("--quiet", action="store_true", help="no status line before recording")
    p.add_argument("--overwrite", action="store_true", help="replace an existing output file instead of refusing")


def run(args: argparse.Namespace) -> int:
    device: int | str = int(args.camera) if str(args.camera).isdigit() else str(args.camera)
    config = CaptureConfig(seconds=args.seconds, fps=args.fps, width=args.width, height=args.height)

    def started(label: str, frames: int, fps: float) -> None:
        if getattr(args, "quiet", False):
            return
        print(f"recording {frames} frames ({config.seconds:g} s at {fps:g} fps) from {label} ...", file=sys.stderr)

    check_clip_path(args.out, overwrite=args.overwrite)
    path, frames, fps = record_clip(device, args.out, config, on_start=started)
    print(f"wrote {path}: {frames} frames at {fps:g} fps")
    return 0
