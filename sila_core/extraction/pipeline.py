"""Video, image or image folder -> a SiLa reference motion, through MediaPipe Hands.

Video: detect per frame (tracking mode) -> choose the hand -> world landmarks -> 15 angles ->
fill short gaps -> keep the longest run -> One-Euro smoothing -> optional trim to the moving
part -> resample to the requested fps.
Images: detect per image (static mode) -> choose the hand -> angles -> median over the images ->
a static handshape motion (open -> shape -> hold -> return, `StaticMotionTiming`).
Every bad input raises ExtractionError with one line that names the file.
"""

from __future__ import annotations

import dataclasses
import hashlib
import math
import os
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from pathlib import Path

import cv2
import numpy as np

from sila_core.errors import ConfigError, ExtractionError
from sila_core.extraction.angles import NUM_LANDMARKS, angles_from_landmarks
from sila_core.extraction.fit import METHODS, FitConfig, fit_series
from sila_core.extraction.fit_tree import CAMERA_TO_ROOT, fit_tree_series
from sila_core.extraction.holds import HandSeries, choose_signing_hand
from sila_core.extraction.mediapipe_hands import DetectorConfig, HandDetection, HandDetector
from sila_core.extraction.smoothing import (
    OneEuroConfig,
    TrimConfig,
    fill_gaps,
    longest_valid_run,
    moving_span,
    one_euro,
    resample,
)
from sila_core.model.hand import NUM_JOINTS
from sila_core.model.hands import DEFAULT_HAND_MODEL, check_hand_model, hand_model
from sila_core.motion import ReferenceMotion
from sila_core.motion.holds import HoldConfig
from sila_core.motion.letters import StaticMotionTiming, static_shape_motion
from sila_core.motion.readout import ReadoutConfig, format_readout, read_motion, readout_json
from sila_core.sim.contact import ProjectionConfig, project_frames
from sila_core.util.io import check_output_file

IMAGE_SUFFIXES = frozenset({".jpg", ".jpeg", ".png", ".bmp", ".webp", ".tif", ".tiff"})
HANDS = ("auto", "right", "left")

# progress(frames processed, frames total (0 if unknown), frames with a hand so far). It counts
# any hand; the final detection rate counts the chosen one.
Progress = Callable[[int, int, int], None]


@dataclass(frozen=True)
class ExtractionConfig:
    """Everything the extraction does, in one validated place.

    hand: "right"/"left" = a hand with that hand's shape as it appears in the footage (in a
    mirrored selfie video the signer's left hand looks like a right hand); "auto" picks one.
    min_detection_rate: below this fraction of frames (or images) with the hand -> an error.
    max_gap_s: runs of missed frames up to this long are interpolated; longer ones split the
    video, and the longest detected part is kept.
    min_read_fraction: a video that decodes fewer than this fraction of the frames its header
    announces is truncated or corrupt -> an error.
    loop: the motion's loop flag ("wrap", the DeepMimic convention of the authors' files).
    method: "fit" (the SiLa hand fitted to image and world landmarks, `fit.FitConfig`) or
    "vectors" (each joint from two world-landmark bone vectors, `angles.py`).
    holds: what counts as holding a shape when choosing the signing hand.
    readout: the handshape read-out stored in the motion's metadata (`readout`, JSON).
    feasible: take every frame to the nearest pose the SiLa hand can take without its fingers
    passing through each other (`sila_core.sim.contact.project`): a real hand's touching
    fingers, fitted onto this hand's thicker capsules, can overlap on it.
    hand_model: the hand the motion is for (`sila_core.model.hands`): `paper15` (the default,
    fitted by `fit.py` or read by the vector method), `human23` (its wrist, forearm,
    abduction and opposition fitted by `fit_tree.py`, the camera's rotation to its root fixed;
    the fit method only, no contact projection; read out in its own alphabet by fingertips), or
    a robot hand (`shadow`, `leap`): fitted as `human23`, each frame retargeted onto the robot
    (`retargeted`), read out in the robot's alphabet.
    """

    hand: str = "auto"
    fps: float = 30.0
    min_detection_rate: float = 0.5
    max_gap_s: float = 0.25
    smoothing: OneEuroConfig = field(default_factory=OneEuroConfig)
    trim: TrimConfig | None = None
    detector: DetectorConfig = field(default_factory=DetectorConfig)
    static_timing: StaticMotionTiming = field(default_factory=StaticMotionTiming)
    min_read_fraction: float = 0.9
    loop: bool = True
    holds: HoldConfig = field(default_factory=HoldConfig)
    method: str = "fit"
    fit: FitConfig = field(default_factory=FitConfig)
    readout: ReadoutConfig = field(default_factory=ReadoutConfig)
    feasible: bool = False
    hand_model: str = DEFAULT_HAND_MODEL

    def __post_init__(self) -> None:
        check_hand_model(self.hand_model)
        if self.hand_model != DEFAULT_HAND_MODEL:
            if self.method != "fit":
                raise ConfigError(f"ExtractionConfig.method = {self.method!r}: hand model {self.hand_model!r} takes "
                                  f"the fit only (the vector method reads {DEFAULT_HAND_MODEL}'s 15 angles)")
            if self.feasible:
                raise ConfigError(f"ExtractionConfig.feasible: the contact projection is {DEFAULT_HAND_MODEL}'s only, "
                                  f"not hand model {self.hand_model!r}'s")
        if not isinstance(self.feasible, bool):
            raise ConfigError(f"ExtractionConfig.feasible = {self.feasible!r}, expected true or false")
        if self.method not in METHODS:
            raise ConfigError(f"ExtractionConfig.method = {self.method!r}, expected one of {', '.join(METHODS)}")
        if self.hand not in HANDS:
            raise ConfigError(f"ExtractionConfig.hand = {self.hand!r}, expected one of {', '.join(HANDS)}")
        if not (isinstance(self.fps, int | float) and math.isfinite(self.fps) and 0 < self.fps <= 1000):
            raise ConfigError(f"ExtractionConfig.fps = {self.fps!r}, expected frames per second in (0, 1000]")
        for name in ("min_detection_rate", "min_read_fraction"):
            v = getattr(self, name)
            if not (isinstance(v, int | float) and 0 <= v <= 1):
                raise ConfigError(f"ExtractionConfig.{name} = {v!r}, expected a fraction in [0, 1]")
        if not (isinstance(self.max_gap_s, int | float) and math.isfinite(self.max_gap_s) and self.max_gap_s >= 0):
            raise ConfigError(f"ExtractionConfig.max_gap_s = {self.max_gap_s!r}, expected seconds >= 0")


@dataclass(frozen=True)
class ExtractionResult:
    """The motion and the per-frame (or per-image) series it came from.

    Series have one row per video frame or image: detected (T,) bool; image_landmarks (T, 21, 3)
    normalised image coordinates; world_landmarks (T, 21, 3) metres; raw_angles (T, n), the
    hand model's n joints (15 on paper15); NaN where the chosen hand was not detected.
    smoothed_angles (T, n) at the video's rate, NaN outside the kept part (None for images).
    """

    motion: ReferenceMotion
    kind: str  # "video" or "images"
    source: Path
    hand: str
    hand_reason: str
    detection_rate: float
    detected: np.ndarray
    image_landmarks: np.ndarray
    world_landmarks: np.ndarray
    raw_angles: np.ndarray
    smoothed_angles: np.ndarray | None
    source_fps: float
    image_paths: tuple[Path, ...] = ()

    @property
    def frames_total(self) -> int:
        return int(self.detected.shape[0])

    @property
    def frames_detected(self) -> int:
        return int(self.detected.sum())


# ---- inputs -------------------------------------------------------------------------------------
def sha256_of(path: Path) -> str:
    h = hashlib.sha256()
    with path.open("rb") as fh:
        for chunk in iter(lambda: fh.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def _is_image_file(path: Path) -> bool:
    return path.suffix.lower() in IMAGE_SUFFIXES


def input_kind(path: Path) -> str:
    """'video', 'image' or 'folder'; ExtractionError for a missing path or an empty folder."""
    if not path.exists():
        raise ExtractionError(f"{path}: no such file or folder, expected a video, an image or a folder of images")
    if path.is_dir():
        if not image_files(path):
            raise ExtractionError(f"{path}: empty folder, expected images ({', '.join(sorted(IMAGE_SUFFIXES))})")
        return "folder"
    if _is_image_file(path) or cv2.haveImageReader(str(path)):
        return "image"
    return "video"


def image_files(folder: Path) -> list[Path]:
    return sorted(p for p in folder.iterdir() if p.is_file() and _is_image_file(p) and not p.name.startswith("."))


def read_image(path: Path) -> np.ndarray:
    """RGB uint8 image; ExtractionError if the file is not a readable image."""
    try:
        bgr = cv2.imread(str(path), cv2.IMREAD_COLOR)
    except cv2.error:
        bgr = None
    if bgr is None or bgr.size == 0:
        raise ExtractionError(f"{path}: not a readable image (OpenCV cannot decode it)")
    return cv2.cvtColor(bgr, cv2.COLOR_BGR2RGB)


def _open_video(path: Path) -> tuple[cv2.VideoCapture, float, int]:
    # FFmpeg's own decoder messages ("partial file", ...) would print beside our one-line
    # error, which already says what is wrong; quiet them unless the user set a level.
    os.environ.setdefault("OPENCV_FFMPEG_LOGLEVEL", "-8")
    cap = cv2.VideoCapture(str(path))
    if not cap.isOpened():
        cap.release()
        raise ExtractionError(f"{path}: not a readable video or image (OpenCV cannot open it)")
    fps = float(cap.get(cv2.CAP_PROP_FPS) or 0.0)
    total = int(cap.get(cv2.CAP_PROP_FRAME_COUNT) or 0)
    if not (math.isfinite(fps) and 0 < fps <= 1000):
        cap.release()
        raise ExtractionError(f"{path}: video reports no usable frame rate ({fps}), expected a video file")
    return cap, fps, max(total, 0)


def iter_video_frames(path: Path) -> Iterator[np.ndarray]:
    """RGB frames of a video, one at a time (for recordings: never all in memory)."""
    cap, _, _ = _open_video(path)
    try:
        while True:
            ok, bgr = cap.read()
            if not ok:
                return
            yield cv2.cvtColor(bgr, cv2.COLOR_BGR2RGB)
    finally:
        cap.release()


def check_output_path(path: Path, what: str = "--out", suffixes: tuple[str, ...] = (".parquet",),
                      overwrite: bool = True, inputs: tuple[Path, ...] = ()) -> Path:
    """Fail early (before any work) unless a file can be written at `path` (sila_core.util.io's rule)."""
    return check_output_file(path, what, suffixes, overwrite=overwrite, inputs=inputs, error=ExtractionError)


class NoSigningHandError(ExtractionError):
    """Two hands, and `auto` cannot tell which one signs."""


# ---- choosing the hand ---------------------------------------------------------------------------
def _pick(dets: list[HandDetection], right: bool) -> HandDetection | None:
    """The largest detection with the given geometry in one frame."""
    same = [d for d in dets if d.right_geometry == right]
    return max(same, key=lambda d: d.image_area) if same else None


@dataclass(frozen=True)
class _Track:
    right: bool
    detected: np.ndarray
    image_landmarks: np.ndarray
    world_landmarks: np.ndarray
    raw_angles: np.ndarray

    @property
    def name(self) -> str:
        return "right" if self.right else "left"

    @property
    def rate(self) -> float:
        return float(self.detected.mean()) if self.detected.size else 0.0

    def median_area(self, per_frame: list[list[HandDetection]]) -> float:
        areas = [d.image_area for dets in per_frame if (d := _pick(dets, self.right)) is not None]
        return float(np.median(areas)) if areas else 0.0


def _track(per_frame: list[list[HandDetection]], right: bool) -> _Track:
    n = len(per_frame)
    image = np.full((n, NUM_LANDMARKS, 3), np.nan)
    world = np.full((n, NUM_LANDMARKS, 3), np.nan)
    detected = np.zeros(n, dtype=bool)
    for i, dets in enumerate(per_frame):
        d = _pick(dets, right)
        if d is not None:
            image[i], world[i], detected[i] = d.image_landmarks, d.world_landmarks, True
    angles = np.full((n, NUM_JOINTS), np.nan)
    if detected.any():
        angles[detected] = angles_from_landmarks(world[detected], right=right)
    return _Track(right, detected, image, world, angles)


def _one_hand_by_majority(per_frame: list[list[HandDetection]]) -> list[list[HandDetection]]:
    """In footage with at most one hand per frame, give every detection the majority chirality.

    MediaPipe's handedness label flips now and then on a single hand; the landmarks are
    still that hand, so a flipped frame is relabelled rather than lost.
    """
    if any(len(dets) > 1 for dets in per_frame):
        return per_frame
    votes = [dets[0].right_geometry for dets in per_frame if dets]
    if not votes:
        return per_frame
    right = sum(votes) * 2 >= len(votes)
    return [[dataclasses.replace(d, right_geometry=right) for d in dets] for dets in per_frame]


def _series(track: _Track, per_frame: list[list[HandDetection]], aspect: float) -> HandSeries:
    xy = track.image_landmarks[..., :2] * np.array([aspect, 1.0])
    area = np.array([d.image_area if (d := _pick(dets, track.right)) is not None else np.nan for dets in per_frame])
    return HandSeries(track.name, track.detected, track.raw_angles, xy, area)


def _choose_track(
    per_frame: list[list[HandDetection]],
    hand: str,
    min_rate: float,
    video: bool,
    fps: float = 30.0,
    aspect: float = 1.0,
    holds: HoldConfig = HoldConfig(),
) -> tuple[_Track, str]:
    if video:
        per_frame = _one_hand_by_majority(per_frame)
    if hand != "auto":
        t = _track(per_frame, hand == "right")
        return t, f"{hand} (requested)"
    tracks = [_track(per_frame, True), _track(per_frame, False)]
    present = [t for t in tracks if t.detected.any()]
    if len(present) <= 1:
        t = present[0] if present else tracks[0]
        return t, f"auto: {t.name} (the only hand detected)" if present else "auto: none detected"
    enough = [t for t in present if t.rate >= min_rate] or present
    if len(enough) == 1:
        t = enough[0]
        return t, f"auto: {t.name} (detected in {t.rate:.0%} of frames, the other hand in fewer)"
    if video:
        # The choice reads the vector method's angles of both hands (cheap); the fit, if asked
        # for, runs on the chosen hand only.
        choice = choose_signing_hand(*(_series(t, per_frame, aspect) for t in enough), fps=fps, config=holds)
        if choice.name is None:
            raise NoSigningHandError(f"{choice.reason}; choose one with --hand right or --hand left")
        return next(t for t in enough if t.name == choice.name), choice.reason
    areas = {t.name: t.median_area(per_frame) for t in enough}
    t = max(enough, key=lambda t: areas[t.name])
    detail = ", ".join(f"{k} {v:.3f}" for k, v in areas.items())
    return t, f"auto: {t.name} (larger: median image area {detail})"


def _rate_error(label: Path, detected: int, total: int, what: str, min_rate: float, hand: str) -> ExtractionError:
    which = "hand" if hand == "auto" else f"{hand} hand"
    if detected == 0:
        return ExtractionError(f"{label}: no {which} detected in any of {total} {what} (detection rate 0%)")
    return ExtractionError(
        f"{label}: {which} detected in {detected} of {total} {what}, detection rate {detected / total:.1%}, "
        f"below the {min_rate:.0%} needed"
    )


# ---- video ---------------------------------------------------------------------------------------
def _check_complete(path: Path, min_fraction: float) -> None:
    """Fail fast on a truncated video: demux and decode it once, without MediaPipe.

    Decoding is a small fraction of detection's cost, and it lets a broken file fail in a
    moment instead of after most of its frames went through the hand model.
    """
    cap, _, total = _open_video(path)
    try:
        decoded = 0
        while cap.grab():
            decoded += 1
    finally:
        cap.release()
    if decoded == 0:
        raise ExtractionError(f"{path}: not a readable video (no frame could be decoded)")
    if total > 0 and decoded < min_fraction * total:
        raise ExtractionError(
            f"{path}: truncated or corrupt video: decoded {decoded} of the {total} frames its header announces"
        )


def _detect_video(
    path: Path, config: ExtractionConfig, progress: Progress | None
) -> tuple[list[list[HandDetection]], float, float]:
    _check_complete(path, config.min_read_fraction)
    cap, fps, total = _open_video(path)
    per_frame: list[list[HandDetection]] = []
    with_hand = 0
    width, height = cap.get(cv2.CAP_PROP_FRAME_WIDTH), cap.get(cv2.CAP_PROP_FRAME_HEIGHT)
    aspect = float(width / height) if width > 0 and height > 0 else 1.0
    try:
        with HandDetector(static_image_mode=False, config=config.detector) as detector:
            while True:
                ok, bgr = cap.read()
                if not ok:
                    break
                dets = detector.detect(cv2.cvtColor(bgr, cv2.COLOR_BGR2RGB))
                per_frame.append(dets)
                with_hand += bool(dets)
                if progress is not None:
                    progress(len(per_frame), total, with_hand)
    finally:
        cap.release()
    if not per_frame:
        raise ExtractionError(f"{path}: not a readable video (no frame could be decoded)")
    if total > 0 and len(per_frame) < config.min_read_fraction * total:
        raise ExtractionError(
            f"{path}: truncated or corrupt video: decoded {len(per_frame)} of the {total} frames its header announces"
        )
    return per_frame, fps, aspect


def extract_video(
    path: Path, config: ExtractionConfig = ExtractionConfig(), progress: Progress | None = None
) -> ExtractionResult:
    path = Path(path)
    per_frame, fps, aspect = _detect_video(path, config, progress)
    return motion_from_detections(path, per_frame, fps, config, aspect)


def motion_from_detections(
    path: Path, per_frame: list[list[HandDetection]], fps: float, config: ExtractionConfig, aspect: float = 1.0
) -> ExtractionResult:
    """The video pipeline after detection (split out so detections can be reused).

    aspect: the frames' width / height, so that image landmarks (normalised per axis) can be
    compared in one unit on both axes when choosing the hand.
    """
    try:
        track, reason = _choose_track(
            per_frame, config.hand, config.min_detection_rate, True, fps, aspect, config.holds
        )
    except NoSigningHandError as exc:
        raise NoSigningHandError(f"{path}: {exc}") from None
    n = len(per_frame)
    detected = int(track.detected.sum())
    if n == 0 or detected / n < config.min_detection_rate or detected < 2:
        raise _rate_error(path, detected, n, "frames", config.min_detection_rate, config.hand)
    if config.method == "fit":
        image_xy = track.image_landmarks[..., :2] * np.array([aspect, 1.0])
        fitted = _fit(track.world_landmarks, image_xy, track.right, config.hand_model, config.fit, sequential=True)
        track = dataclasses.replace(track, raw_angles=fitted)
    filled, valid = fill_gaps(track.raw_angles, track.detected, int(round(config.max_gap_s * fps)))
    start, stop = longest_valid_run(valid)
    if stop - start < 2:
        raise ExtractionError(f"{path}: no two consecutive frames with the hand, expected a continuous detection")
    smoothed_run = _clip(one_euro(filled[start:stop], fps, config.smoothing), config.hand_model)
    smoothed = np.full_like(track.raw_angles, np.nan)
    smoothed[start:stop] = smoothed_run
    kept = (start, stop)
    if config.trim is not None:
        a, b = moving_span(smoothed_run, fps, config.trim)
        kept = (start + a, start + b)
    series = smoothed[kept[0] : kept[1]]
    if series.shape[0] < 2:
        raise ExtractionError(f"{path}: the moving part is shorter than 2 frames, expected a motion")
    angles = _clip(resample(series, fps, config.fps), config.hand_model)
    gaps_filled = int(valid[start:stop].sum() - track.detected[start:stop].sum())
    metadata = {
        "kind": "video",
        "source_file": str(path.resolve()),
        "source_sha256": sha256_of(path),
        "detection_rate": f"{detected / n:.4f}",
        "frames_total": str(n),
        "frames_detected": str(detected),
        "frames_interpolated": str(gaps_filled),
        "kept_frames": f"{kept[0]}-{kept[1] - 1}",
        "video_fps": f"{fps:g}",
        "hand": track.name,
        "hand_choice": reason,
        "smoothing": config.smoothing.describe(),
        "trim": "none"
        if config.trim is None
        else f"speed > {config.trim.speed_fraction:g} x p95, margin {config.trim.margin_s:g}s",
        "extractor": f"mediapipe hands 0.10.14, model_complexity {config.detector.model_complexity}, world landmarks",
        "angles_method": _method_note(config),
    }
    motion = _with_readout(ReferenceMotion(path.stem, angles, 1.0 / config.fps, config.loop, str(path), metadata,
                                           config.hand_model), config)
    return ExtractionResult(
        motion=motion,
        kind="video",
        source=path,
        hand=track.name,
        hand_reason=reason,
        detection_rate=detected / n,
        detected=track.detected,
        image_landmarks=track.image_landmarks,
        world_landmarks=track.world_landmarks,
        raw_angles=track.raw_angles,
        smoothed_angles=smoothed,
        source_fps=fps,
    )


# ---- images --------------------------------------------------------------------------------------
def detect_images(
    paths: list[Path], config: ExtractionConfig, progress: Progress | None = None
) -> list[list[HandDetection]]:
    """Detections per image (static mode); reads every image first so a bad one fails fast."""
    images = [read_image(p) for p in paths]
    out: list[list[HandDetection]] = []
    with_hand = 0
    with HandDetector(static_image_mode=True, config=config.detector) as detector:
        for rgb in images:
            dets = detector.detect(rgb)
            if config.hand != "auto":
                dets = [d for d in dets if d.right_geometry == (config.hand == "right")]
            out.append(dets)
            with_hand += bool(dets)
            if progress is not None:
                progress(len(out), len(images), with_hand)
    return out


# A hand the landmark fit cannot take (coupled joints, a missing finger: the robot hands) is fitted
# through a human's range instead: the landmarks onto this hand, then that pose retargeted onto the
# robot through its own kinematics, frame by frame (`sila_core.model.retarget`).
RETARGET_SOURCE = "human23"


def retargeted(model: str) -> bool:
    """Whether `model`'s angles come from the landmarks through RETARGET_SOURCE's fit."""
    spec = hand_model(model)
    return bool(spec.coupled or spec.absent_fingers)


def _retarget(model: str, human: np.ndarray) -> np.ndarray:
    from sila_core.model.retarget import RetargetConfig, Retargeter

    return Retargeter(RetargetConfig(robot=model, source=RETARGET_SOURCE)).motion(human)


def _fit(world: np.ndarray, image_xy: np.ndarray, right: bool, model: str, fit: FitConfig, sequential: bool) -> np.ndarray:
    """(T, n) fitted angles of hand model `model`."""
    if model == DEFAULT_HAND_MODEL:
        return fit_series(world, image_xy, right, fit, sequential=sequential)
    if retargeted(model):
        human = fit_tree_series(RETARGET_SOURCE, world, image_xy, right, fit, sequential=sequential).angles
        return _retarget(model, human)
    return fit_tree_series(model, world, image_xy, right, fit, sequential=sequential).angles


def _clip(angles: np.ndarray, model: str) -> np.ndarray:
    if model == DEFAULT_HAND_MODEL:
        return np.clip(angles, 0.0, 2.0)
    spec = hand_model(model)
    return np.clip(angles, spec.lower, spec.upper)


def readout_config(config: ExtractionConfig) -> ReadoutConfig:
    """The read-out of a motion for the configured hand: `config.readout` on paper15; on another
    hand (unless `config.readout` names it already) the same names and holds, read in that hand's
    alphabet by fingertips (`ReadoutConfig.hand_model`: the angle distance is paper15's)."""
    r = config.readout
    if r.hand_model == config.hand_model:
        return r
    return dataclasses.replace(r, hand_model=config.hand_model, distance="fingertips")


def readout_text(motion: ReferenceMotion, config: ExtractionConfig) -> str:
    """The read-out of an extracted motion as text (what `--read` prints and `--record` stores)."""
    r = readout_config(config)
    return format_readout(motion.name, read_motion(motion, r), r)


def _with_readout(motion: ReferenceMotion, config: ExtractionConfig) -> ReferenceMotion:
    if config.feasible:
        angles, moved = project_frames(motion.angles)
        note = (
            f"{int((moved > 0).sum())} of {len(moved)} frames moved, at most {moved.max():.3f} rad "
            f"(tolerance {ProjectionConfig().tolerance * 1e3:g} mm)"
        )
        motion = dataclasses.replace(motion, angles=angles, metadata={**motion.metadata, "contact_projection": note})
    r = readout_config(config)
    held = read_motion(motion, r)
    return dataclasses.replace(motion, metadata={**motion.metadata, "readout": readout_json(held, r)})


def _method_note(config: ExtractionConfig) -> str:
    if config.method == "fit" and config.hand_model != DEFAULT_HAND_MODEL:
        rows = "; ".join(" ".join(f"{v:g}" for v in row) for row in CAMERA_TO_ROOT)
        return (f"fit of hand model {config.hand_model}: " + config.fit.describe().replace("the SiLa hand", config.hand_model)
                + f"; forearm upright, signer facing the camera: root = [{rows}] camera (MediaPipe x right, y down, "
                f"z away), only scale and offset free")
    if config.method == "fit":
        return "fit: " + config.fit.describe()
    return "vectors: each joint from two world-landmark bone vectors"


def detection_angles(
    d: HandDetection, method: str = "fit", fit: FitConfig = FitConfig(), hand_model: str = DEFAULT_HAND_MODEL
) -> np.ndarray:
    """The hand model's angles (15 on paper15) of one detection in one image, by either method."""
    if method == "vectors":
        return angles_from_landmarks(d.world_landmarks, right=d.right_geometry)
    xy = d.image_landmarks[None, :, :2] * np.array([d.image_aspect, 1.0])
    return _fit(d.world_landmarks[None], xy, d.right_geometry, hand_model, fit, sequential=False)[0]


def image_angles(
    dets: list[HandDetection],
    hand: str,
    method: str = "fit",
    fit: FitConfig = FitConfig(),
    hand_model: str = DEFAULT_HAND_MODEL,
) -> tuple[np.ndarray | None, str | None]:
    """Angles of the chosen hand in one image (auto: the larger) and which hand it was."""
    if hand != "auto":
        d = _pick(dets, hand == "right")
    else:
        d = max(dets, key=lambda d: d.image_area) if dets else None
    if d is None:
        return None, None
    return detection_angles(d, method, fit, hand_model), ("right" if d.right_geometry else "left")


def extract_images(
    path: Path, config: ExtractionConfig = ExtractionConfig(), progress: Progress | None = None
) -> ExtractionResult:
    """A static handshape from one image or a folder of images (the median over images)."""
    path = Path(path)
    paths = image_files(path) if path.is_dir() else [path]
    if not paths:
        raise ExtractionError(f"{path}: empty folder, expected images ({', '.join(sorted(IMAGE_SUFFIXES))})")
    per_image = detect_images(paths, config, progress)
    n = len(paths)
    angles = np.full((n, hand_model(config.hand_model).num_joints), np.nan)
    image_lm = np.full((n, NUM_LANDMARKS, 3), np.nan)
    world_lm = np.full((n, NUM_LANDMARKS, 3), np.nan)
    hands: list[str] = []
    for i, dets in enumerate(per_image):
        a, h = image_angles(dets, config.hand, config.method, config.fit, config.hand_model)
        if a is None:
            continue
        d = _pick(dets, h == "right")
        assert d is not None
        angles[i], image_lm[i], world_lm[i] = a, d.image_landmarks, d.world_landmarks
        hands.append(h or "")
    detected = ~np.isnan(angles[:, 0])
    k = int(detected.sum())
    label = path if path.is_dir() else paths[0]
    what = "images" if path.is_dir() else "image"
    if k == 0 or k / n < config.min_detection_rate:
        raise _rate_error(label, k, n, what, config.min_detection_rate, config.hand)
    shape = np.median(angles[detected], axis=0)
    counts = {h: hands.count(h) for h in ("right", "left") if hands.count(h)}
    hand = max(counts, key=lambda h: counts[h])
    reason = (
        f"{config.hand} (requested)"
        if config.hand != "auto"
        else "auto: the larger hand in each image (" + ", ".join(f"{h} in {c}" for h, c in counts.items()) + ")"
    )
    if path.is_dir():
        digest = hashlib.sha256("".join(f"{p.name}\t{sha256_of(p)}\n" for p in paths).encode()).hexdigest()
        sha_note = "sha256 of the lines 'name<TAB>sha256' of the sorted images"
    else:
        digest, sha_note = sha256_of(path), "sha256 of the file"
    # The requested fps sets the frame duration; the phase durations stay as configured.
    timing = dataclasses.replace(config.static_timing, frame_duration=1.0 / config.fps)
    metadata = {
        "kind": "images",
        "source_file": str(path.resolve()),
        "source_sha256": digest,
        "source_sha256_of": sha_note,
        "images_total": str(n),
        "images_detected": str(k),
        "detection_rate": f"{k / n:.4f}",
        "hand": hand,
        "hand_choice": reason,
        "smoothing": "none (static handshape: median of the per-image angles)",
        "shape_angles": " ".join(f"{v:.3f}" for v in shape),
        "timing": (
            f"open {timing.open_s}s, transition {timing.transition_s}s, hold {timing.hold_s}s, "
            f"release {timing.release_s}s, rest {timing.rest_s}s"
        ),
        "extractor": f"mediapipe hands 0.10.14 (static images), model_complexity {config.detector.model_complexity}, world landmarks",
        "angles_method": _method_note(config),
    }
    if config.hand_model == DEFAULT_HAND_MODEL:
        static = static_shape_motion(shape, path.stem, timing, source=str(path), metadata=metadata)
    else:
        # Open: the hand's rest pose (fingers and thumb straight), its forearm and wrist as in the shape.
        spec = hand_model(config.hand_model)
        wrist = list(spec.wrist_joints)
        open_hand = np.array(spec.default, dtype=np.float64)
        open_hand[wrist] = shape[wrist]
        metadata["open_hand"] = "the hand's rest pose, its forearm and wrist as in the shape"
        static = static_shape_motion(shape, path.stem, timing, open_hand, str(path), metadata, config.hand_model)
    motion = _with_readout(static, config)
    return ExtractionResult(
        motion=motion,
        kind="images",
        source=path,
        hand=hand,
        hand_reason=reason,
        detection_rate=k / n,
        detected=detected,
        image_landmarks=image_lm,
        world_landmarks=world_lm,
        raw_angles=angles,
        smoothed_angles=None,
        source_fps=0.0,
        image_paths=tuple(paths),
    )


def extract(
    path: str | Path, config: ExtractionConfig = ExtractionConfig(), progress: Progress | None = None
) -> ExtractionResult:
    """Dispatch on the input: a video, an image, or a folder of images."""
    path = Path(path)
    kind = input_kind(path)
    if kind == "video":
        return extract_video(path, config, progress)
    return extract_images(path, config, progress)
