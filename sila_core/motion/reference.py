"""Reference motions: T frames x 15 joint angles at a fixed frame duration.

Time convention (DeepMimic's): frame i is at t = i * frame_duration, so a motion lasts
(T - 1) * frame_duration. Looping ("wrap") maps t to t mod duration; the last frame is
reached at the end of a cycle and the next cycle starts again at frame 0.
Velocities are the derivative of the piecewise-linear interpolation (forward finite
differences between frames), so angle and velocity are consistent.
"""

from __future__ import annotations

import json
import math
import numbers
import warnings
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq

from sila_core.errors import ConfigError, MotionError, shown
from sila_core.model.hand import JOINT_LOWER, JOINT_UPPER, NUM_JOINTS
from sila_core.model.hands import DEFAULT_HAND_MODEL, HAND_MODELS, hand_model
from sila_core.model.spec import HandSpec
from sila_core.util.io import atomic_write, check_input_file, check_output_file

# Angles beyond this cannot be joint angles at all (not a small excursion past a limit).
MAX_ABS_ANGLE = math.pi
DEEPMIMIC_FRAME_WIDTH = 1 + 3 + 4 + NUM_JOINTS  # duration, root xyz, root quat wxyz, 15 angles
# Frame durations a motion may have. 1e-300 s passes "positive" but makes every score NaN; 10 kHz
# is far beyond any camera, and a minute a frame is no motion to imitate.
MIN_FRAME_S = 1e-4
MAX_FRAME_S = 60.0
MOTION_FORMATS = ("sila-motion-1",)  # sila.format values this reader understands
LOOP_MODES = ("wrap", "none")  # sila.loop, and DeepMimic's "Loop"
# How far a frame's time step, or 1/fps, may stray from the frame duration: SiLa writes them
# exactly; a foreign table's times rounded to milliseconds stray up to ~3% at 30 fps.
TIME_STEP_TOLERANCE = 0.05
FPS_TOLERANCE = 1e-6


def check_frame_duration(value: object, label: str) -> None:
    """Raise MotionError unless `value` is a number of seconds in [MIN_FRAME_S, MAX_FRAME_S]."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise MotionError(f"{label}: frame duration {shown(value)}, expected a number of seconds "
                          f"({MIN_FRAME_S:g} to {MAX_FRAME_S:g})")
    fd = float(value)
    if not (MIN_FRAME_S <= fd <= MAX_FRAME_S):  # also refuses NaN
        raise MotionError(f"{label}: frame duration {fd:.3g} s, expected {MIN_FRAME_S:g} to {MAX_FRAME_S:g} s "
                          f"(a frame rate of {1 / MAX_FRAME_S:.3g} to {1 / MIN_FRAME_S:g} fps)")


def check_motion(motion: ReferenceMotion, label: str) -> None:
    """Raise MotionError unless `motion`'s frame duration is in [MIN_FRAME_S, MAX_FRAME_S]."""
    check_frame_duration(motion.frame_duration, label)


class ClippedAnglesWarning(UserWarning):
    """Angles slightly outside the joint limits were clipped."""


@dataclass(frozen=True)
class ReferenceMotion:
    """A reference motion for one hand model. angles: (T, n) radians in that hand's joint order
    (`sila_core.model.hands`; 15 on `paper15`, within [0, 2]), within its joint limits."""

    name: str
    angles: np.ndarray
    frame_duration: float
    loop: bool = True
    source: str = ""
    metadata: dict[str, str] = field(default_factory=dict)
    hand_model: str = DEFAULT_HAND_MODEL

    def __post_init__(self) -> None:
        angles = np.asarray(self.angles, dtype=np.float64)
        label = self.source or self.name or "motion"
        try:
            spec = hand_model(self.hand_model)
        except ConfigError as exc:
            raise MotionError(f"{label}: {exc}") from None
        n = spec.num_joints
        if angles.ndim != 2 or angles.shape[1] != n:
            raise MotionError(f"{label}: angles have shape {angles.shape}, expected (frames, {n}) for hand model "
                              f"{self.hand_model!r}")
        if angles.shape[0] < 2:
            raise MotionError(f"{label}: {angles.shape[0]} frame(s), expected at least 2")
        if not np.all(np.isfinite(angles)):
            bad = int(np.sum(~np.isfinite(angles)))
            raise MotionError(f"{label}: {bad} angle value(s) are NaN or inf, expected finite radians")
        if np.any(np.abs(angles) > MAX_ABS_ANGLE):
            worst = float(angles.flat[int(np.argmax(np.abs(angles)))])  # with its sign: -50 is not 50
            raise MotionError(
                f"{label}: angle {worst:.3f} is beyond +/-pi, expected joint angles in radians within [0, 2]"
            )
        check_frame_duration(self.frame_duration, label)
        lower, upper = _limits(spec)
        outside = (angles < lower) | (angles > upper)
        if np.any(outside):
            limits = f"[{JOINT_LOWER:g}, {JOINT_UPPER:g}]" if spec.name == "paper15" else f"of hand model {spec.name!r}"
            warnings.warn(
                f"{label}: clipped {int(outside.sum())} angle value(s) to the joint limits {limits}",
                ClippedAnglesWarning,
                stacklevel=3,
            )
            angles = np.clip(angles, lower, upper)
        angles.setflags(write=False)
        object.__setattr__(self, "angles", angles)
        object.__setattr__(self, "frame_duration", float(self.frame_duration))
        # Cached: sampled every control step.
        object.__setattr__(self, "_duration", (angles.shape[0] - 1) * float(self.frame_duration))

    # ---- sampling -------------------------------------------------------------------
    @property
    def num_frames(self) -> int:
        return int(self.angles.shape[0])

    @property
    def duration(self) -> float:
        return self._duration  # type: ignore[attr-defined]

    @property
    def fps(self) -> float:
        return 1.0 / self.frame_duration

    def _locate(self, t: float) -> tuple[int, float]:
        """Segment index i and fraction a in [0, 1] for time t."""
        d = self._duration  # type: ignore[attr-defined]
        if self.loop:
            t = math.fmod(t, d)
            if t < 0:
                t += d
        else:
            t = min(max(t, 0.0), d)
        x = t / self.frame_duration
        i = min(int(x), self.angles.shape[0] - 2)
        return i, x - i

    def phase(self, t: float) -> float:
        """Phase in [0, 1) (looping) or [0, 1] (non-looping)."""
        if self.loop:
            p = math.fmod(t, self.duration) / self.duration
            return p + 1.0 if p < 0 else p
        return min(max(t / self.duration, 0.0), 1.0)

    def pose(self, t: float) -> np.ndarray:
        i, a = self._locate(t)
        return (1.0 - a) * self.angles[i] + a * self.angles[i + 1]

    @property
    def num_joints(self) -> int:
        return int(self.angles.shape[1])

    @property
    def joint_names(self) -> tuple[str, ...]:
        return hand_model(self.hand_model).joint_names

    def velocity(self, t: float) -> np.ndarray:
        if not self.loop and (t < 0 or t >= self.duration):
            return np.zeros(self.num_joints)
        i, _ = self._locate(t)
        return (self.angles[i + 1] - self.angles[i]) / self.frame_duration

    def sample(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """Pose and velocity at t (one segment lookup for both)."""
        i, a = self._locate(t)
        lo, hi = self.angles[i], self.angles[i + 1]
        pose = lo + a * (hi - lo)
        if not self.loop and (t < 0 or t >= self.duration):
            return pose, np.zeros(self.num_joints)
        return pose, (hi - lo) / self.frame_duration

    def resampled(self, fps: float) -> ReferenceMotion:
        """The same motion at another frame rate (linear interpolation)."""
        if not (math.isfinite(fps) and fps > 0):
            raise MotionError(f"{self.name}: fps {fps} is not a positive number")
        n = max(2, int(round(self.duration * fps)) + 1)
        times = np.linspace(0.0, self.duration, n)
        frames = np.array([self.pose(min(t, self.duration - 1e-12)) for t in times[:-1]] + [self.angles[-1]])
        return ReferenceMotion(self.name, frames, self.duration / (n - 1), self.loop, self.source, dict(self.metadata),
                               self.hand_model)

    # ---- Parquet I/O ----------------------------------------------------------------
    def to_table(self) -> pa.Table:
        times = np.arange(self.num_frames) * self.frame_duration
        columns = {"time": pa.array(times, pa.float64())}
        for j, name in enumerate(self.joint_names):
            columns[name] = pa.array(self.angles[:, j], pa.float64())
        meta = {
            "sila.name": self.name,
            "sila.fps": repr(self.fps),
            "sila.frame_duration": repr(self.frame_duration),
            "sila.loop": "wrap" if self.loop else "none",
            "sila.source": self.source,
            "sila.format": "sila-motion-1",
        }
        if self.hand_model != DEFAULT_HAND_MODEL:  # a file without it is paper15's, as before hands had names
            meta["sila.hand_model"] = self.hand_model
        meta.update({f"sila.meta.{k}": str(v) for k, v in self.metadata.items()})
        return pa.table(columns).replace_schema_metadata(meta)

    def save(self, path: str | Path) -> Path:
        """Write Parquet atomically: a reader never sees a half-written file."""
        path = Path(path)
        check_writable(path)
        table = self.to_table()
        return atomic_write(path, lambda tmp: pq.write_table(table, tmp))


def check_writable(path: Path, overwrite: bool = True) -> None:
    """The output-path rule of sila_core.util.io, for a motion (Parquet) file."""
    check_output_file(path, "", (".parquet",), overwrite=overwrite, error=MotionError)


def load_parquet(path: str | Path) -> ReferenceMotion:
    path = check_motion_file(path)  # pyarrow would read a folder as a dataset of its files
    try:
        table = pq.read_table(path)
    except (OSError, pa.ArrowException) as exc:
        raise MotionError(f"{path}: not a readable Parquet file ({type(exc).__name__}), expected a SiLa motion table") from None
    hand = (table.schema.metadata or {}).get(b"sila.hand_model", DEFAULT_HAND_MODEL.encode()).decode(errors="replace")
    try:
        joint_names = hand_model(hand).joint_names
    except ConfigError:
        raise MotionError(f"{path}: sila.hand_model {shown(hand)}, expected one of {', '.join(HAND_MODELS)}") from None
    missing = [c for c in ("time", *joint_names) if c not in table.column_names]
    if missing:
        raise MotionError(f"{path}: missing column(s) {', '.join(missing)}, expected time and the "
                          f"{len(joint_names)} joint columns of hand model {hand!r}")
    for name in ("time", *joint_names):
        # A bool column would read as 0/1 radians; text or lists fail deep in numpy. (A column
        # given twice never gets here: pyarrow refuses to read the file.)
        tp = table.schema.field(name).type
        if not (pa.types.is_floating(tp) or pa.types.is_integer(tp)):
            raise MotionError(f"{path}: column {name} holds {tp}, expected numbers (radians; seconds for time)")
    meta = {}
    for k, v in (table.schema.metadata or {}).items():
        try:  # SiLa writes UTF-8 text; other bytes are a damaged or foreign file
            meta[k.decode()] = v.decode()
        except UnicodeDecodeError:
            raise MotionError(f"{path}: metadata {shown(k.decode(errors='replace'))} is not UTF-8 text, "
                              "expected a SiLa motion table") from None
    angles = np.column_stack([table.column(n).to_numpy(zero_copy_only=False).astype(np.float64) for n in joint_names])
    times = table.column("time").to_numpy(zero_copy_only=False).astype(np.float64)
    frame_duration = _parquet_frame_duration(path, meta, times)
    loop = meta.get("sila.loop", "wrap")
    if loop not in LOOP_MODES:
        raise MotionError(f"{path}: sila.loop {shown(loop)}, expected one of {', '.join(LOOP_MODES)}")
    fmt = meta.get("sila.format")
    if fmt is not None and fmt not in MOTION_FORMATS:
        raise MotionError(f"{path}: sila.format {shown(fmt)}, expected {' or '.join(MOTION_FORMATS)} "
                          "(a newer SiLa may have written it)")
    extra = {k[len("sila.meta.") :]: v for k, v in meta.items() if k.startswith("sila.meta.")}
    name = meta.get("sila.name", path.stem)
    source = meta.get("sila.source", str(path))
    return _named_by_path(path, name, source, lambda: ReferenceMotion(
        name=name,
        angles=angles,
        frame_duration=frame_duration,
        loop=loop != "none",
        source=source,
        metadata=extra,
        hand_model=hand,
    ))


def _parquet_frame_duration(path: Path, meta: dict[str, str], times: np.ndarray) -> float:
    """The frame duration a table states, checked against its fps and its time column (finite and
    strictly increasing, one frame duration apart): the reader samples frame i at i * duration,
    so times that say otherwise would be silently replayed at another speed."""
    if times.size and not np.all(np.isfinite(times)):
        i = int(np.nonzero(~np.isfinite(times))[0][0])
        raise MotionError(f"{path}: time of frame {i} is {times[i]}, expected finite seconds")
    steps = np.diff(times)
    if steps.size and np.any(steps <= 0):
        i = int(np.nonzero(steps <= 0)[0][0])
        raise MotionError(f"{path}: time goes from {times[i]:.6g} to {times[i + 1]:.6g} s at frame {i + 1}, "
                          "expected strictly increasing times")
    stated = {}
    for key in ("sila.frame_duration", "sila.fps"):
        if key in meta:
            try:
                stated[key] = float(meta[key])
            except ValueError:
                unit = "a number of seconds" if key == "sila.frame_duration" else "a number of frames per second"
                raise MotionError(f"{path}: {key} {shown(meta[key])}, expected {unit}") from None
    fps = stated.get("sila.fps")
    if fps is not None and not (math.isfinite(fps) and fps > 0):
        raise MotionError(f"{path}: sila.fps {shown(meta['sila.fps'])}, expected a positive number of frames per second")
    if "sila.frame_duration" in stated:
        frame_duration = stated["sila.frame_duration"]
        check_frame_duration(frame_duration, str(path))
        if fps is not None and abs(fps * frame_duration - 1.0) > FPS_TOLERANCE:
            raise MotionError(f"{path}: sila.fps {fps:g} and sila.frame_duration {frame_duration:g} s disagree "
                              f"(1/fps is {1 / fps:.6g} s), expected one frame rate")
    elif fps is not None:
        frame_duration = 1.0 / fps
    elif steps.size:
        frame_duration = float(np.median(steps))
    else:
        raise MotionError(f"{path}: cannot tell the frame duration, expected at least 2 frames")
    if steps.size and math.isfinite(frame_duration) and frame_duration > 0:
        worst = int(np.argmax(np.abs(steps - frame_duration)))
        if abs(steps[worst] - frame_duration) > TIME_STEP_TOLERANCE * frame_duration:
            raise MotionError(f"{path}: frames {worst} and {worst + 1} are {steps[worst]:.6g} s apart, expected the "
                              f"frame duration {frame_duration:.6g} s (evenly spaced times)")
    return frame_duration


def _named_by_path(path: Path, name: str, source: str, build: Callable[[], ReferenceMotion]) -> ReferenceMotion:
    """`build()`, with a MotionError's label replaced by the file's path. ReferenceMotion names
    itself by its source text, which for a user's edited copy of a shipped motion describes the
    original, not the file that holds the problem."""
    try:
        return build()
    except MotionError as exc:
        label, msg = source or name or "motion", str(exc)
        if msg.startswith(f"{label}: ") and label != str(path):
            msg = f"{path}: {msg[len(label) + 2:]}"
        elif not msg.startswith(f"{path}: "):
            msg = f"{path}: {msg}"
        raise MotionError(msg) from None


def load_deepmimic(path: str | Path, name: str | None = None) -> ReferenceMotion:
    """Load the DeepMimic JSON the paper's authors published (23 numbers a frame)."""
    path = check_motion_file(path)
    try:
        doc = json.loads(path.read_text(encoding="utf-8"))  # JSON is UTF-8 whatever the locale
    except UnicodeDecodeError:
        raise MotionError(f"{path}: not text, expected DeepMimic JSON") from None
    except json.JSONDecodeError as exc:
        raise MotionError(f"{path}: malformed JSON at line {exc.lineno} column {exc.colno}, expected DeepMimic JSON") from None
    except RecursionError:
        raise MotionError(f"{path}: nested too deeply, expected DeepMimic JSON") from None
    except ValueError:  # json refuses integers longer than Python's int-digits limit
        raise MotionError(f"{path}: a number with too many digits, expected DeepMimic JSON numbers") from None
    except OSError as exc:
        raise MotionError(f"{path}: cannot be read ({exc.strerror or type(exc).__name__})") from None
    if not isinstance(doc, dict) or not isinstance(doc.get("Frames"), list):
        raise MotionError(f'{path}: no "Frames" list, expected DeepMimic JSON {{"Loop": ..., "Frames": [[...], ...]}}')
    frames = doc["Frames"]
    for i, fr in enumerate(frames):
        if not isinstance(fr, list) or len(fr) != DEEPMIMIC_FRAME_WIDTH:
            n = len(fr) if isinstance(fr, list) else type(fr).__name__
            raise MotionError(
                f"{path}: frame {i} has {n} values, expected {DEEPMIMIC_FRAME_WIDTH} "
                f"(duration, root xyz, root quaternion, {NUM_JOINTS} angles)"
            )
        for j, v in enumerate(fr):
            # true/false would read as 1/0; an integer of 400 digits overflows float64.
            if isinstance(v, bool) or not isinstance(v, (int, float)) or (isinstance(v, int) and abs(v) > 1e308):
                raise MotionError(f"{path}: frame {i} value {j} is non-numeric or out of range ({shown(v, 40)}), "
                                  "expected numbers")
    data = np.array(frames, dtype=np.float64)
    if data.shape[0] < 2:
        raise MotionError(f"{path}: {data.shape[0]} frame(s), expected at least 2")
    if not np.all(np.isfinite(data)):
        i, j = (int(k[0]) for k in np.nonzero(~np.isfinite(data)))
        raise MotionError(f"{path}: frame {i} value {j} is NaN or inf (or too big for a float64), expected finite numbers")
    durations = data[:, 0]
    if np.any(durations[:-1] <= 0):
        raise MotionError(f"{path}: frame durations must be positive seconds")
    frame_duration = float(np.median(durations[:-1]))
    worst = int(np.argmax(np.abs(durations[:-1] - frame_duration)))
    if abs(durations[worst] - frame_duration) > TIME_STEP_TOLERANCE * frame_duration:
        raise MotionError(f"{path}: frame {worst} lasts {durations[worst]:.6g} s, expected every frame to last "
                          f"{frame_duration:.6g} s (SiLa replays a motion at one frame rate)")
    loop = doc.get("Loop", "wrap")
    if not isinstance(loop, str) or loop.lower() not in LOOP_MODES:
        raise MotionError(f'{path}: "Loop" {shown(loop)}, expected one of {", ".join(LOOP_MODES)}')
    return _named_by_path(path, name or path.stem, str(path), lambda: ReferenceMotion(
        name=name or path.stem,
        angles=data[:, 8:],
        frame_duration=frame_duration,
        loop=loop.lower() == "wrap",
        source=str(path),
        metadata={"format": "deepmimic"},
    ))


def check_motion_file(path: str | Path) -> Path:
    """Raise MotionError unless `path` is a regular file (not a folder, FIFO, device or socket)."""
    return check_input_file(path, "a motion file (.parquet, or DeepMimic .json/.txt)", MotionError)


def load_motion(path: str | Path) -> ReferenceMotion:
    """Load a motion: Parquet (SiLa's format) or DeepMimic JSON (.json or .txt). The content
    decides the format, and a name that says otherwise is refused."""
    path = check_motion_file(path)
    try:
        with path.open("rb") as fh:
            head = fh.read(4)
    except OSError as exc:  # unreadable
        raise MotionError(f"{path}: cannot be read ({exc.strerror or type(exc).__name__}), expected a motion file") from None
    suffix = path.suffix.lower()
    if head == b"PAR1" and suffix != ".parquet":
        raise MotionError(f"{path}: holds Parquet but is named {suffix or 'without a suffix'}, "
                          "expected a .parquet name for a SiLa motion table")
    if head == b"PAR1" or suffix == ".parquet":
        return load_parquet(path)
    return load_deepmimic(path)


def random_motion(
    seed: int,
    duration_s: float = 4.0,
    fps: float = 30.0,
    num_keyframes: int = 8,
    low: float = 0.1,
    high: float = 1.9,
    name: str | None = None,
    hand: str = DEFAULT_HAND_MODEL,
) -> ReferenceMotion:
    """A smooth random motion: cubic (Catmull-Rom) curves through seeded random keyframes.

    For controller tuning. Looping: the last keyframe equals the first. `low` and `high` are on
    `paper15`'s [0, 2] scale; another hand's keyframes span the same fractions of each joint's range.
    """
    rng = np.random.default_rng(seed)
    lower, upper = _limits(hand_model(hand))
    n_joints = len(lower)
    keys = rng.uniform(lower + low / 2.0 * (upper - lower), lower + high / 2.0 * (upper - lower),
                       size=(num_keyframes, n_joints))
    keys = np.vstack([keys, keys[:1]])
    n = int(round(duration_s * fps)) + 1
    u = np.linspace(0.0, num_keyframes, n)
    out = np.empty((n, n_joints))
    padded = np.vstack([keys[-2:-1], keys, keys[1:2]])  # wrap neighbours for a closed curve
    for k, x in enumerate(u):
        i = min(int(x), num_keyframes - 1)
        s = x - i
        p0, p1, p2, p3 = padded[i], padded[i + 1], padded[i + 2], padded[i + 3]
        out[k] = 0.5 * (
            2 * p1 + (-p0 + p2) * s + (2 * p0 - 5 * p1 + 4 * p2 - p3) * s**2 + (-p0 + 3 * p1 - 3 * p2 + p3) * s**3
        )
    out = np.clip(out, lower, upper)
    source = f"random_motion(seed={seed})" if hand == DEFAULT_HAND_MODEL else f"random_motion(seed={seed}, hand={hand!r})"
    return ReferenceMotion(name or f"random-{seed}", out, 1.0 / fps, True, source, hand_model=hand)


def _limits(spec: HandSpec) -> tuple[np.ndarray, np.ndarray]:
    return np.array(spec.lower, dtype=np.float64), np.array(spec.upper, dtype=np.float64)


SHIPPED_MOTION_DIR = Path(__file__).resolve().parent / "shipped"


def shipped_motion_path(letter: str) -> Path:
    return SHIPPED_MOTION_DIR / f"{letter.upper()}.parquet"
