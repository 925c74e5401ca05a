"""Record a clip from a webcam (or any OpenCV source) to a video file, for `extract`."""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import cv2

from sila_core.errors import ConfigError, ExtractionError
from sila_core.util.io import atomic_write, check_output_file

FOURCC = {".mp4": "mp4v", ".avi": "MJPG"}


@dataclass(frozen=True)
class CaptureConfig:
    seconds: float = 5.0
    fps: float = 0.0  # 0 = the device's own rate (30 if it reports none)
    width: int = 0  # 0 = the device's default
    height: int = 0

    def __post_init__(self) -> None:
        if not (isinstance(self.seconds, int | float) and math.isfinite(self.seconds) and 0 < self.seconds <= 3600):
            raise ConfigError(f"capture seconds = {self.seconds!r}, expected a duration in (0, 3600]")
        if not (isinstance(self.fps, int | float) and math.isfinite(self.fps) and 0 <= self.fps <= 240):
            raise ConfigError(f"capture fps = {self.fps!r}, expected 0 (device rate) or up to 240")
        for name in ("width", "height"):
            v = getattr(self, name)
            if not (isinstance(v, int) and 0 <= v <= 8192):
                raise ConfigError(f"capture {name} = {v!r}, expected 0 (device default) or pixels up to 8192")


def _quiet_opencv() -> None:
    # Opening a missing camera makes OpenCV log "can't open camera by index" warnings to
    # stderr; our own one-line error says the same, so keep OpenCV to errors.
    logging = getattr(getattr(cv2, "utils", None), "logging", None)
    if logging is not None and hasattr(logging, "setLogLevel"):
        logging.setLogLevel(logging.LOG_LEVEL_ERROR)
    elif hasattr(cv2, "setLogLevel"):
        cv2.setLogLevel(2)


def _device_label(device: int | str) -> str:
    return f"camera {device}" if isinstance(device, int) else str(device)


def check_clip_path(out: Path, overwrite: bool = True) -> Path:
    return check_output_file(out, "--out", tuple(sorted(FOURCC)), overwrite=overwrite, error=ExtractionError)


def record_clip(
    device: int | str,
    out: Path,
    config: CaptureConfig = CaptureConfig(),
    on_start: Callable[[str, int, float], None] | None = None,
) -> tuple[Path, int, float]:
    """Record `config.seconds` from `device` (camera index, or a file/URL) to `out`.

    on_start(device label, frames to record, fps) is called once the first frame has arrived.

    Returns (path, frames written, fps). Writes to a temporary file beside `out` and renames it
    only when the clip is complete, so a failure leaves nothing behind.
    """
    out = check_clip_path(Path(out))
    _quiet_opencv()
    label = _device_label(device)
    cap = cv2.VideoCapture(device)
    if not cap.isOpened():
        cap.release()
        raise ExtractionError(f"{label}: cannot open the video device (no camera there, or it is busy)")
    try:
        if config.width:
            cap.set(cv2.CAP_PROP_FRAME_WIDTH, config.width)
        if config.height:
            cap.set(cv2.CAP_PROP_FRAME_HEIGHT, config.height)
        if config.fps:
            cap.set(cv2.CAP_PROP_FPS, config.fps)
        device_fps = float(cap.get(cv2.CAP_PROP_FPS) or 0.0)
        fps = config.fps or (device_fps if math.isfinite(device_fps) and 0 < device_fps <= 240 else 30.0)
        wanted = max(1, int(round(config.seconds * fps)))
        ok, frame = cap.read()
        if not ok or frame is None:
            raise ExtractionError(f"{label}: opened, but delivered no frame")
        h, w = frame.shape[:2]
        written = 0

        def write(tmp: str) -> None:
            nonlocal frame, written
            writer = cv2.VideoWriter(tmp, cv2.VideoWriter_fourcc(*FOURCC[out.suffix.lower()]), fps, (w, h))
            if not writer.isOpened():
                raise ExtractionError(f"{out}: OpenCV cannot write {out.suffix} video here")
            if on_start is not None:
                on_start(label, wanted, fps)
            try:
                while True:
                    writer.write(frame)
                    written += 1
                    if written >= wanted:
                        break
                    ok, frame = cap.read()
                    if not ok or frame is None:
                        raise ExtractionError(f"{label}: stopped delivering frames after {written} of {wanted}")
            finally:
                writer.release()

        atomic_write(out, write)
        return out, written, fps
    finally:
        cap.release()
