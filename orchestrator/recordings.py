"""Rerun recordings of evaluations and video extractions: the only module that imports rerun.

An evaluation recording (`write_evaluation_recording`) holds, on the timelines `step` (control
step, a sequence) and `sim_time` (simulated seconds, a duration):

    joints/<finger>/<mcp|pip|dip>/angle/{reference,simulated}      rad
    joints/<finger>/<mcp|pip|dip>/velocity/{reference,simulated}   rad/s
    joints/<finger>/<mcp|pip|dip>/pd_target                        rad, the PD target applied
    reward/terms/<term>      each term's value exp(-k eps), in [0, 1], before weighting
    reward/errors/<term>     each term's error eps
    reward/total             the step's reward (weighted sum of the terms, at most 1)
    reward/cumulative        the running score (a 2000-step episode scores at most 2000)
    contact/penetration      mm, the deepest overlap of two of the hand's own links (0 with
                             self-collision off, or where nothing touches)
    reference_hand/..., simulated_hand/...   the project's URDF, twice, animated by joint transforms
    reference_hand/fingertips, simulated_hand/fingertips (+ .../fingertip_trail)   3D points
    metadata                 static text (Markdown + JSON); also the recording property `sila`

Series names and colours are logged once, as static data: reference is blue, simulated orange,
in three shades (MCP dark, PIP medium, DIP light) so the three joints of a finger plot apart.
The two hands stand side by side (reference on -x, simulated on +x) in the same colours.

Every write goes to a temporary file in the destination folder that is renamed over the final
path only once Rerun has flushed and closed it, so an interrupted write leaves no `.rrd` that
claims to be complete. Data goes in with `send_columns`, a handful of calls per entity, not one
`log` call per scalar per step.
"""

from __future__ import annotations

import contextlib
import glob
import json
import math
import os
import uuid
import warnings
import xml.etree.ElementTree as ET
from collections.abc import Iterable, Iterator, Mapping
from pathlib import Path
from typing import Any

import numpy as np
import rerun as rr
import rerun.blueprint as rrb

from sila_core.errors import SiLaError
from sila_core.evaluation import EvaluationResult
from sila_core.model.hands import DEFAULT_HAND_MODEL, hand_model, urdf_path
from sila_core.util.io import check_output_file

APPLICATION_ID = "sila"
RECORDING_SUFFIX = ".rrd"
STEP_TIMELINE = "step"
TIME_TIMELINE = "sim_time"
FRAME_TIMELINE = "frame"
VIDEO_TIME_TIMELINE = "video_time"

SOURCES = ("reference", "simulated")
# Tab10 blue and orange, in three shades (MCP, PIP, DIP): one hue per source everywhere.
SOURCE_SHADES: dict[str, tuple[tuple[int, int, int], ...]] = {
    "reference": ((20, 80, 150), (31, 119, 180), (110, 170, 225)),
    "simulated": ((190, 80, 0), (255, 127, 14), (255, 185, 110)),
}
HAND_COLORS: dict[str, tuple[int, int, int]] = {"reference": (120, 165, 220), "simulated": (245, 160, 95)}
SHADES_TARGET = ((80, 80, 80), (130, 130, 130), (185, 185, 185))
# Reference hand on the left, simulated on the right; the palm is 0.08 m wide and the thumb
# sticks out about 0.07 m on +x, so 0.10 m either side keeps them apart.
HAND_OFFSETS_M: dict[str, tuple[float, float, float]] = {"reference": (-0.10, 0.0, 0.0), "simulated": (0.10, 0.0, 0.0)}
TRAIL_STEPS = 60  # fingertip trail length: 0.25 s at the 240 Hz control rate
TERM_COLORS = ((214, 39, 40), (44, 160, 44), (148, 103, 189), (140, 86, 75))

# MediaPipe Hands' 21 landmarks: wrist, then 4 per finger (thumb, index, middle, ring, pinky).
NUM_LANDMARKS = 21
HAND_STRIPS: tuple[tuple[int, ...], ...] = (
    (0, 1, 2, 3, 4),
    (0, 5, 6, 7, 8),
    (9, 10, 11, 12),
    (13, 14, 15, 16),
    (0, 17, 18, 19, 20),
    (5, 9, 13, 17),
)
RAW_COLOR = (160, 160, 160)
SMOOTHED_COLOR = (31, 119, 180)
LANDMARK_COLOR = (0, 220, 90)
JPEG_QUALITY = 80


# ---- paths -------------------------------------------------------------------------------


def check_recording_path(path: str | Path, create: bool = False, overwrite: bool = True,
                         inputs: tuple[str | Path, ...] = ()) -> Path:
    """Fail with a one-line SiLaError unless a recording can be written at `path` (the output-path
    rule of sila_core.util.io). Callers run this before an episode, so that a bad path costs
    nothing; it creates the missing folders only with `create=True`, when there is a recording to
    write (a check that created folders would leave them behind when the episode then fails)."""
    path = check_output_file(path, "recording path", (RECORDING_SUFFIX,), overwrite=overwrite, inputs=inputs)
    if create:
        try:
            path.parent.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise SiLaError(f"recording path {path}: cannot create folder {path.parent} ({exc.strerror or exc})") from None
    return path


def clean_partial_recordings(path: Path) -> None:
    """Remove what a killed writer of `path` left: its hidden `.<name>.<id>.partial` files."""
    for leftover in path.parent.glob(f".{glob.escape(path.name)}.*.partial"):
        leftover.unlink(missing_ok=True)


def recordings_dir(sweep_dir: str | Path) -> Path:
    """Where a sweep keeps its recordings: <sweep_dir>/recordings/."""
    return Path(sweep_dir) / "recordings"


def trial_recording_path(sweep_dir: str | Path, trial: str) -> Path:
    """<sweep_dir>/recordings/<trial>.rrd, with the trial name made safe as a file name."""
    safe = "".join(c if c.isalnum() or c in "-_.=" else "_" for c in str(trial)).strip(".") or "trial"
    return recordings_dir(sweep_dir) / f"{safe}{RECORDING_SUFFIX}"


def find_recordings(path: str | Path) -> list[Path]:
    """The .rrd files a path names: the file itself, a folder's *.rrd, or a sweep's recordings/*.rrd.

    Each is checked to be a readable Rerun recording (check_readable_recording)."""
    path = Path(path)
    if not path.exists():
        raise SiLaError(f"{path}: no such file or folder, expected a {RECORDING_SUFFIX} file or a folder of them")
    if path.is_file():
        if path.suffix != RECORDING_SUFFIX:
            raise SiLaError(f"{path}: not a Rerun recording, expected a {RECORDING_SUFFIX} file")
        found = [path]
    else:
        found = sorted(p for p in path.glob(f"*{RECORDING_SUFFIX}") if p.is_file())
        if not found and recordings_dir(path).is_dir():
            found = sorted(p for p in recordings_dir(path).glob(f"*{RECORDING_SUFFIX}") if p.is_file())
        if not found:
            raise SiLaError(f"{path}: no {RECORDING_SUFFIX} files in it or in {recordings_dir(path)}")
    for f in found:
        check_readable_recording(f)
    return found


def check_readable_recording(path: str | Path) -> Path:
    """Fail with a one-line SiLaError unless `path` is a file Rerun can read as a recording.

    Reads the file's header and footer (milliseconds; a file without a footer is scanned whole),
    so a text file renamed .rrd or a write cut short fails here, with its path, rather than in the
    viewer."""
    from rerun.chunk import RrdReader

    path = Path(path)
    if not os.access(path, os.R_OK):
        raise SiLaError(f"{path}: not readable (permission denied), expected a readable {RECORDING_SUFFIX} file")
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # a file without footer: Rerun warns, then scans it
            RrdReader(str(path)).recordings()
    except Exception as exc:  # Rerun raises RuntimeError, or its own kinds, with a multi-line cause
        lines = str(exc).strip().splitlines()
        why = lines[0].rsplit(": ", 1)[-1] if lines else type(exc).__name__
        raise SiLaError(f"{path}: not a readable Rerun recording ({why[:120]}), "
                        f"expected a {RECORDING_SUFFIX} file written by sila-orchestrate") from None
    return path


@contextlib.contextmanager
def _atomic_recording(path: Path, name: str, blueprint: rrb.Blueprint) -> Iterator[rr.RecordingStream]:
    """A recording stream saved to a temporary file that replaces `path` only on success."""
    check_recording_path(path, create=True)
    clean_partial_recordings(path)
    # A unique hidden name in the same folder (so the rename is atomic); Rerun creates the file,
    # with the usual permissions (mkstemp's would be 0600).
    tmp = path.parent / f".{path.name}.{uuid.uuid4().hex[:12]}.partial"
    rec = rr.RecordingStream(APPLICATION_ID, recording_id=uuid.uuid4(), send_properties=True)
    try:
        rec.save(tmp, default_blueprint=blueprint)
        rec.send_recording_name(name)
        yield rec
        rec.flush()
        # disconnect() closes the file sink and writes the footer (chunk manifest) that
        # Rerun's reader needs; only then is the file complete.
        rec.disconnect()
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(Exception):
            rec.disconnect()
        tmp.unlink(missing_ok=True)
        raise


# ---- shared helpers ------------------------------------------------------------------------


def _json_safe(value: Any) -> Any:
    """Metadata as plain JSON types (numpy scalars and arrays, Paths and the like become text or lists)."""
    if isinstance(value, Mapping):
        return {str(k): _json_safe(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_json_safe(v) for v in value]
    if isinstance(value, np.ndarray):
        return _json_safe(value.tolist())
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return str(value)
    if value is None or isinstance(value, (bool, int, float, str)):
        return value
    return str(value)


def _flatten(data: Mapping[str, Any], prefix: str = "") -> dict[str, Any]:
    out: dict[str, Any] = {}
    for key, value in data.items():
        name = f"{prefix}{key}"
        if isinstance(value, Mapping):
            out.update(_flatten(value, f"{name}."))
        else:
            out[name] = value
    return out


def _log_metadata(rec: rr.RecordingStream, title: str, metadata: Mapping[str, Any]) -> None:
    safe = _json_safe(dict(metadata))
    lines = [f"# {title}", ""]
    for key, value in _flatten(safe).items():
        lines.append(f"- **{key}**: {json.dumps(value) if not isinstance(value, str) else value}")
    lines += ["", "```json", json.dumps(safe, indent=2, sort_keys=True), "```", ""]
    rec.log("metadata", rr.TextDocument("\n".join(lines), media_type=rr.MediaType.MARKDOWN), static=True)
    # The same values as a recording property, so they show in the viewer's recording panel.
    values = {k: (json.dumps(v) if isinstance(v, list) or v is None else v) for k, v in _flatten(safe).items()}
    if values:
        rec.send_property("sila", rr.AnyValues(**values))


def _series(rec: rr.RecordingStream, entity: str, indexes: list[rr.TimeColumn], values: np.ndarray) -> None:
    rec.send_columns(entity, indexes=indexes, columns=rr.Scalars.columns(scalars=np.asarray(values, dtype=np.float64)))


def _style(rec: rr.RecordingStream, entity: str, name: str, color: tuple[int, int, int], width: float = 1.5,
           visible: bool = True) -> None:
    rec.log(entity, rr.SeriesLines(names=name, colors=[color], widths=width, visible_series=[visible]), static=True)


def joint_entity(joint: str, quantity: str, source: str) -> str:
    """e.g. joint_entity("index_dip", "angle", "simulated") -> "joints/index/dip/angle/simulated"
    (on human23, "index_mcp_abd" -> "joints/index/mcp_abd/...")."""
    finger, kind = joint.split("_", 1)
    return f"joints/{finger}/{kind}/{quantity}/{source}"


def pd_target_entity(joint: str) -> str:
    """e.g. pd_target_entity("index_dip") -> "joints/index/dip/pd_target"."""
    finger, kind = joint.split("_", 1)
    return f"joints/{finger}/{kind}/pd_target"


def _joint_groups(hand: str) -> dict[str, list[str]]:
    """The hand's joints by finger (or forearm, wrist), in joint order: {"index": ["mcp", "pip", "dip"], ...}."""
    groups: dict[str, list[str]] = {}
    for joint in hand_model(hand).joint_names:
        finger, kind = joint.split("_", 1)
        groups.setdefault(finger, []).append(kind)
    return groups


def _shade(hand: str, joint: str) -> int:
    """0, 1, 2: the joint's place in its finger, proximal to distal (the last shades share 2)."""
    finger, kind = joint.split("_", 1)
    return min(_joint_groups(hand)[finger].index(kind), 2)


def _as_time_columns(steps: np.ndarray, seconds: np.ndarray, step_name: str, time_name: str) -> list[rr.TimeColumn]:
    return [rr.TimeColumn(step_name, sequence=steps), rr.TimeColumn(time_name, duration=seconds)]


# ---- evaluation recordings ----------------------------------------------------------------


def _visual_geometry_kinds(urdf_path: Path) -> dict[str, list[str]]:
    """For each link, the geometry tag of each <visual> in file order (as Rerun numbers them)."""
    root = ET.parse(urdf_path).getroot()
    kinds: dict[str, list[str]] = {}
    for link in root.findall("link"):
        tags = []
        for visual in link.findall("visual"):
            geometry = visual.find("geometry")
            shape = next(iter(geometry), None) if geometry is not None else None
            tags.append(shape.tag if shape is not None else "")
        kinds[link.get("name", "")] = tags
    return kinds


def _tint(rec: rr.RecordingStream, tree: rr.urdf.UrdfTree, kinds: dict[str, list[str]], color: tuple[int, int, int]) -> None:
    """Recolour one hand's visual geometry, so the two hands tell apart at a glance.

    Static data is last-write-wins per component, so logging colours again on the URDF's own
    geometry entities overrides the materials the URDF loader set.
    """
    archetypes = {"cylinder": rr.Cylinders3D, "sphere": rr.Ellipsoids3D, "box": rr.Boxes3D, "capsule": rr.Capsules3D}
    for link, tags in kinds.items():
        for entity in tree.get_visual_geometry_paths(link):
            # Rerun names a link's visuals .../visual_<i>, i counting <visual> tags in file order.
            i = int(entity.rsplit("_", 1)[1])
            archetype = archetypes.get(tags[i]) if i < len(tags) else None
            if archetype is not None:
                rec.log(entity, archetype.from_fields(colors=[color]), static=True)


def _log_hand(rec: rr.RecordingStream, source: str, angles: np.ndarray, tips: np.ndarray,
              indexes: list[rr.TimeColumn], kinds: dict[str, list[str]], hand: str = DEFAULT_HAND_MODEL) -> None:
    prefix = f"{source}_hand"
    spec = hand_model(hand)
    # Each URDF joint's angle series; a coupled joint (Shadow's J1) follows its master.
    series = {name: angles[:, j] for j, name in enumerate(spec.joint_names)}
    series.update({joint.name: ratio * angles[:, master] for joint, master, ratio in spec.coupled})
    tree = rr.urdf.UrdfTree.from_file_path(
        urdf_path(hand), entity_path_prefix=prefix, frame_prefix=f"{source}/",
        static_transform_entity_path=f"{prefix}/tf_static",
    )
    # What log_urdf_to_recording would log, less the collision shapes: here they repeat the
    # visuals, and their ~100 static chunks per hand would only slow a viewer's loading.
    rec.send_chunks(tree.stream().drop(content=f"/{prefix}/{tree.name}/collision_geometries/**"))
    _tint(rec, tree, kinds, HAND_COLORS[source])
    palm = f"{source}/{tree.root_link().name}"
    # The URDF's root frame hangs free; attach it to the scene root, offset to one side.
    rec.log(prefix, rr.Transform3D(translation=HAND_OFFSETS_M[source], parent_frame="tf#/", child_frame=palm), static=True)
    for joint in tree.joints():
        if joint.joint_type == "fixed":
            continue
        # clamp=False: a simulated joint a hair past its limit is drawn where it really is.
        columns = joint.compute_transform_columns(series[joint.name].tolist(), clamp=False)
        rec.send_columns(f"{prefix}/joint_transforms/{joint.name}", indexes=indexes, columns=columns)
    steps = len(tips)
    flat = np.asarray(tips, dtype=np.float32).reshape(steps * tips.shape[1], 3)
    lengths = [tips.shape[1]] * steps
    for entity, radius in ((f"{prefix}/fingertips", 0.0045), (f"{prefix}/fingertip_trail", 0.0015)):
        rec.log(entity, rr.CoordinateFrame(palm), static=True)
        rec.log(entity, rr.Points3D.from_fields(colors=[SOURCE_SHADES[source][1]], radii=radius), static=True)
        rec.send_columns(entity, indexes=indexes, columns=rr.Points3D.columns(positions=flat).partition(lengths))


SPELLING_ENTITY = "/spelling"


def _evaluation_blueprint(terms: Iterable[str], spelling: bool = False, hand: str = DEFAULT_HAND_MODEL) -> rrb.Blueprint:
    groups = _joint_groups(hand)
    robot = hand_model(hand).robot_name
    trail = rrb.VisibleTimeRanges(
        [
            rrb.VisibleTimeRange(STEP_TIMELINE, start=rrb.TimeRangeBoundary.cursor_relative(seq=-TRAIL_STEPS),
                                 end=rrb.TimeRangeBoundary.cursor_relative()),
            rrb.VisibleTimeRange(TIME_TIMELINE, start=rrb.TimeRangeBoundary.cursor_relative(seconds=-TRAIL_STEPS / 240),
                                 end=rrb.TimeRangeBoundary.cursor_relative()),
        ]
    )
    hands = rrb.Spatial3DView(
        name="Hands: reference (blue, left) vs simulated (orange, right)",
        origin="/",
        contents=[
            "+ /reference_hand/**",
            "+ /simulated_hand/**",
            f"- /reference_hand/{robot}/collision_geometries/**",
            f"- /simulated_hand/{robot}/collision_geometries/**",
        ],
        overrides={f"/{s}_hand/fingertip_trail": trail for s in SOURCES},
        # Look at the palms (which face -y) from the front and a little from the side, fingers up,
        # so that flexion (about each joint's x axis, toward -y) reads as bending, not foreshortening.
        eye_controls=rrb.EyeControls3D(position=(0.26, -0.36, 0.24), look_target=(0.0, 0.0, 0.08), eye_up=(0.0, 0.0, 1.0)),
    )
    per_finger = [
        # Entity filters have no mid-path wildcard: one rule per joint.
        rrb.TimeSeriesView(name=f"{finger} angle (rad)", origin=f"/joints/{finger}",
                           contents=[f"+ $origin/{kind}/angle/**" for kind in kinds])
        for finger, kinds in groups.items()
    ]
    per_finger_velocity = [
        rrb.TimeSeriesView(name=f"{finger} velocity (rad/s)", origin=f"/joints/{finger}",
                           contents=[f"+ $origin/{kind}/velocity/**" for kind in kinds])
        for finger, kinds in groups.items()
    ]
    per_finger_target = [
        rrb.TimeSeriesView(name=f"{finger} PD target vs angle (rad)", origin=f"/joints/{finger}",
                           contents=[r for kind in kinds
                                     for r in (f"+ $origin/{kind}/pd_target", f"+ $origin/{kind}/angle/simulated")])
        for finger, kinds in groups.items()
    ]
    rewards = rrb.Tabs(
        rrb.TimeSeriesView(name="Reward terms", origin="/reward/terms"),
        rrb.TimeSeriesView(name="Reward per step", origin="/reward/total"),
        rrb.TimeSeriesView(name="Cumulative reward", origin="/reward/cumulative"),
        rrb.TimeSeriesView(name="Term errors", origin="/reward/errors"),
        rrb.TimeSeriesView(name="Self-contact: deepest overlap (mm)", origin="/contact"),
        rrb.TextDocumentView(name="Metadata", origin="/metadata"),
        *([rrb.TextLogView(name="Spelling: signed and read", origin=SPELLING_ENTITY)] if spelling else []),
    )
    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.Vertical(hands, rewards, row_shares=[3, 2]),
            rrb.Tabs(
                rrb.Grid(*per_finger, name="Angles: reference vs simulated"),
                rrb.Grid(*per_finger_velocity, name="Velocities: reference vs simulated"),
                rrb.Grid(*per_finger_target, name="PD targets vs simulated angles"),
            ),
            column_shares=[2, 3],
        ),
        rrb.TimePanel(state="expanded"),
        collapse_panels=False,
    )


def evaluation_metadata(
    result: EvaluationResult,
    *,
    algorithm: str | None = None,
    seed: int | None = None,
    env_config: Any | None = None,
    hyperparameters: Mapping[str, Any] | None = None,
    **extra: Any,
) -> dict[str, Any]:
    """The metadata a recording of `result` should carry, for callers that have a config at hand.

    `env_config` is an EnvConfig (its gains and reward weights are copied out); anything in
    `extra` (trial name, sweep, policy path, ...) is kept as given.
    """
    meta: dict[str, Any] = {
        "motion": result.motion,
        "algorithm": algorithm or result.controller,
        "controller": result.controller,
        "seed": seed,
        "steps": result.steps,
        "cumulative_reward": result.total,
        "term_sums": dict(result.term_sums),
    }
    if env_config is not None:
        cfg = env_config.to_dict() if hasattr(env_config, "to_dict") else dict(env_config)
        sim = cfg.get("sim", {})
        meta["gains"] = {k: sim[k] for k in ("kp", "kd", "max_force") if k in sim}
        meta["env"] = cfg
    if hyperparameters:
        meta["hyperparameters"] = dict(hyperparameters)
    meta.update(extra)
    return meta


def write_evaluation_recording(result: EvaluationResult, path: Path, metadata: dict,
                               events: Mapping[str, list[tuple[int, str]]] | None = None) -> Path:
    """Write `result` (one evaluation episode) as a Rerun recording at `path` and return the path.

    `metadata` is stored as static text and recording properties; the motion, controller,
    step count and cumulative reward are always added from `result` (values in `metadata`
    win where the keys coincide, e.g. a more specific "algorithm"). `events` maps an entity
    path to (step, text) pairs logged as text on the step timeline, e.g. the letter being
    signed and the letter read from the simulated hand.
    """
    path = Path(path)
    trace = result.trace
    steps = len(trace.reward)
    if steps == 0:
        raise SiLaError("evaluation result has no steps to record")
    step_index = np.arange(1, steps + 1, dtype=np.int64)  # step k ends at time trace.time[k-1]
    indexes = _as_time_columns(step_index, np.asarray(trace.time, dtype=np.float64), STEP_TIMELINE, TIME_TIMELINE)
    meta = {
        "motion": result.motion,
        "algorithm": result.controller,
        "controller": result.controller,
        "steps": result.steps,
        "cumulative_reward": result.total,
        "term_sums": dict(result.term_sums),
        **(metadata or {}),
    }
    name = f"{meta.get('algorithm', result.controller)} on {result.motion}"
    spelling = any(entity.startswith(SPELLING_ENTITY) for entity in (events or {}))
    hand = result.hand_model
    with _atomic_recording(path, name, _evaluation_blueprint(trace.term_values, spelling, hand)) as rec:
        rec.log("/", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)  # the hand's fingers point along +z
        _log_metadata(rec, f"SiLa evaluation: {name}", meta)
        # Hands first: a viewer streaming the file shows the 3D scene before the long series.
        kinds = _visual_geometry_kinds(urdf_path(hand))
        _log_hand(rec, "reference", trace.ref_angles, trace.ref_tips, indexes, kinds, hand)
        _log_hand(rec, "simulated", trace.sim_angles, trace.sim_tips, indexes, kinds, hand)
        _log_joint_series(rec, result, indexes)
        _log_rewards(rec, result, indexes)
        for entity, items in (events or {}).items():
            for step, text in items:
                step = min(max(int(step), 1), steps)
                rec.set_time(STEP_TIMELINE, sequence=step)
                rec.set_time(TIME_TIMELINE, duration=float(trace.time[step - 1]))
                rec.log(entity, rr.TextLog(text))
    return path


def _log_joint_series(rec: rr.RecordingStream, result: EvaluationResult, indexes: list[rr.TimeColumn]) -> None:
    t = result.trace
    data = {
        ("angle", "reference"): t.ref_angles,
        ("angle", "simulated"): t.sim_angles,
        ("velocity", "reference"): t.ref_velocities,
        ("velocity", "simulated"): t.sim_velocities,
    }
    for j, joint in enumerate(hand_model(result.hand_model).joint_names):
        finger, kind = joint.split("_", 1)
        shade = _shade(result.hand_model, joint)
        label = f"{finger} {kind.upper()}"
        for (quantity, source), values in data.items():
            entity = joint_entity(joint, quantity, source)
            _style(rec, entity, f"{label} {source}", SOURCE_SHADES[source][shade])
            _series(rec, entity, indexes, values[:, j])
        # The PD target the controller chose (for a policy, what it actually does).
        entity = pd_target_entity(joint)
        _style(rec, entity, f"{label} PD target", SHADES_TARGET[shade], width=1.0)
        _series(rec, entity, indexes, t.targets[:, j])


def _log_rewards(rec: rr.RecordingStream, result: EvaluationResult, indexes: list[rr.TimeColumn]) -> None:
    t = result.trace
    for i, term in enumerate(t.term_values):
        color = TERM_COLORS[i % len(TERM_COLORS)]
        _style(rec, f"reward/terms/{term}", term, color)
        _series(rec, f"reward/terms/{term}", indexes, t.term_values[term])
        _style(rec, f"reward/errors/{term}", f"{term} error", color)
        _series(rec, f"reward/errors/{term}", indexes, t.term_errors[term])
    _style(rec, "reward/total", "reward", (50, 50, 50))
    _series(rec, "reward/total", indexes, t.reward)
    _style(rec, "reward/cumulative", "cumulative reward", (50, 50, 50))
    _series(rec, "reward/cumulative", indexes, np.cumsum(t.reward))
    _style(rec, "contact/penetration", "deepest overlap (mm)", (200, 40, 40))
    _series(rec, "contact/penetration", indexes, 1e3 * t.penetration)


# ---- video-extraction recordings ----------------------------------------------------------


def _encode_jpeg(frame: np.ndarray, quality: int) -> bytes:
    import cv2  # opencv-python-headless; imported here so evaluation recordings never need it

    arr = np.asarray(frame)
    if arr.ndim != 3 or arr.shape[2] != 3 or arr.dtype != np.uint8:
        raise SiLaError(f"video frame: shape {arr.shape} dtype {arr.dtype}, expected HxWx3 uint8 RGB")
    ok, buf = cv2.imencode(".jpg", arr[:, :, ::-1], [int(cv2.IMWRITE_JPEG_QUALITY), int(quality)])
    if not ok:
        raise SiLaError(f"video frame: JPEG encoding failed for shape {arr.shape}")
    return buf.tobytes()


def _check_series(name: str, value: np.ndarray | None, shape_tail: tuple[int, ...], frames: int | None) -> np.ndarray | None:
    if value is None:
        return None
    arr = np.asarray(value, dtype=np.float64)
    if arr.ndim != 1 + len(shape_tail) or arr.shape[1:] != shape_tail:
        want = ", ".join(["T", *map(str, shape_tail)])
        raise SiLaError(f"{name}: shape {arr.shape}, expected ({want})")
    if frames is not None and arr.shape[0] != frames:
        raise SiLaError(f"{name}: {arr.shape[0]} rows, expected {frames} (one per frame)")
    return arr


def _points_by_frame(points: np.ndarray, scale: np.ndarray) -> tuple[np.ndarray, list[int], list[np.ndarray], list[int]]:
    """Flattened landmark points and hand strips per frame; a frame with any NaN gets none."""
    flat, lengths, strips, strip_lengths = [], [], [], []
    for frame in points:
        if np.all(np.isfinite(frame)):
            p = (frame * scale).astype(np.float32)
            flat.append(p)
            lengths.append(len(p))
            strips.extend(p[list(s)] for s in HAND_STRIPS)
            strip_lengths.append(len(HAND_STRIPS))
        else:
            lengths.append(0)
            strip_lengths.append(0)
    dim = points.shape[2]
    positions = np.concatenate(flat) if flat else np.zeros((0, dim), dtype=np.float32)
    return positions, lengths, strips, strip_lengths


def write_extraction_recording(
    path: str | Path,
    *,
    frames: Iterable[np.ndarray] | np.ndarray | None,
    landmarks_2d: np.ndarray,
    world_landmarks: np.ndarray | None,
    raw_angles: np.ndarray,
    smoothed_angles: np.ndarray | None,
    fps: float,
    metadata: Mapping[str, Any] | None = None,
    normalized: bool | None = None,
    jpeg_quality: int = JPEG_QUALITY,
    texts: Mapping[str, str] | None = None,
    hand: str = DEFAULT_HAND_MODEL,
) -> Path:
    """Write a video extraction as a Rerun recording at `path` and return the path.

    frames           T RGB uint8 HxWx3 images (any iterable: a generator is encoded frame by
                     frame as JPEG, never held in memory as pixels), or None for no video.
    landmarks_2d     (T, 21, 2) image landmarks, NaN in frames with no detection; normalised
                     [0, 1] coordinates or pixels. `normalized=None` guesses: all values <= 1.5
                     means normalised (scaled by the frame size).
    world_landmarks  (T, 21, 3) metres (MediaPipe's world landmarks: origin near the hand centre,
                     y down), NaN where none, or None.
    raw_angles, smoothed_angles   (T, J) radians in the joint order of hand model `hand`
                     (paper15's 15 by default; smoothed may be None).
    fps              the video's frame rate: the `video_time` timeline is frame / fps.
    texts            entity -> plain text, each logged as a static TextDocument (e.g. the
                     handshape read-out at "readout").
    Timelines: `frame` (sequence, 0-based) and `video_time`.
    """
    path = Path(path)
    check_recording_path(path)
    if not (isinstance(fps, (int, float)) and math.isfinite(fps) and fps > 0):
        raise SiLaError(f"fps: {fps!r}, expected a positive number")
    joint_names = hand_model(hand).joint_names
    raw = _check_series("raw_angles", raw_angles, (len(joint_names),), None)
    assert raw is not None
    count = raw.shape[0]
    if count == 0:
        raise SiLaError("raw_angles: no frames to record")
    smooth = _check_series("smoothed_angles", smoothed_angles, (len(joint_names),), count)
    lm2d = _check_series("landmarks_2d", landmarks_2d, (NUM_LANDMARKS, 2), count)
    world = _check_series("world_landmarks", world_landmarks, (NUM_LANDMARKS, 3), count)
    assert lm2d is not None

    # Encode frames first (the slow part), before any file is opened.
    blobs: list[bytes] = []
    size: tuple[int, int] | None = None  # (width, height)
    if frames is not None:
        for frame in frames:
            if size is None:
                size = (int(np.shape(frame)[1]), int(np.shape(frame)[0]))
            blobs.append(_encode_jpeg(frame, jpeg_quality))
        if len(blobs) != count:
            raise SiLaError(f"frames: {len(blobs)} frames, expected {count} (one per row of raw_angles)")
    if normalized is None:
        finite = lm2d[np.isfinite(lm2d)]
        normalized = bool(finite.size == 0 or np.max(np.abs(finite)) <= 1.5)
    scale = np.array(size if (normalized and size is not None) else (1.0, 1.0), dtype=np.float64)

    frame_index = np.arange(count, dtype=np.int64)
    indexes = _as_time_columns(frame_index, frame_index / float(fps), FRAME_TIMELINE, VIDEO_TIME_TIMELINE)
    meta = {"fps": float(fps), "frames": count, "video": bool(blobs), "normalized_landmarks": normalized,
            **(metadata or {})}
    name = f"extraction of {meta.get('video_path', meta.get('motion', path.stem))}"
    with _atomic_recording(path, name, _extraction_blueprint(hand)) as rec:
        _log_metadata(rec, f"SiLa extraction: {name}", meta)
        for entity, text in (texts or {}).items():
            rec.log(entity, rr.TextDocument(str(text)), static=True)
        if blobs:
            rec.send_columns("video/frame", indexes=indexes,
                             columns=rr.EncodedImage.columns(blob=blobs, media_type=["image/jpeg"] * count))
        positions, lengths, strips, strip_lengths = _points_by_frame(lm2d, scale)
        rec.log("video/landmarks", rr.Points2D.from_fields(colors=[LANDMARK_COLOR], radii=3.0), static=True)
        rec.send_columns("video/landmarks", indexes=indexes, columns=rr.Points2D.columns(positions=positions).partition(lengths))
        rec.log("video/skeleton", rr.LineStrips2D.from_fields(colors=[LANDMARK_COLOR], radii=1.0), static=True)
        rec.send_columns("video/skeleton", indexes=indexes,
                         columns=rr.LineStrips2D.columns(strips=strips).partition(strip_lengths))
        if world is not None:
            rec.log("world", rr.ViewCoordinates.RIGHT_HAND_Y_DOWN, static=True)
            positions, lengths, strips, strip_lengths = _points_by_frame(world, np.ones(3))
            rec.log("world/landmarks", rr.Points3D.from_fields(colors=[LANDMARK_COLOR], radii=0.003), static=True)
            rec.send_columns("world/landmarks", indexes=indexes, columns=rr.Points3D.columns(positions=positions).partition(lengths))
            rec.log("world/skeleton", rr.LineStrips3D.from_fields(colors=[SMOOTHED_COLOR], radii=0.0012), static=True)
            rec.send_columns("world/skeleton", indexes=indexes,
                             columns=rr.LineStrips3D.columns(strips=strips).partition(strip_lengths))
        for j, joint in enumerate(joint_names):
            finger, kind = joint.split("_", 1)
            k = _shade(hand, joint)
            for source, values, color in (("raw", raw, RAW_COLOR), ("smoothed", smooth, SMOOTHED_COLOR)):
                if values is None:
                    continue
                entity = f"angles/{finger}/{kind}/{source}"
                shade = np.array(color) * (1.0 - 0.25 * k) + 255 * 0.25 * k
                _style(rec, entity, f"{finger} {kind.upper()} {source}", tuple(int(c) for c in shade))
                _series(rec, entity, indexes, values[:, j])
    return path


def _extraction_blueprint(hand: str = DEFAULT_HAND_MODEL) -> rrb.Blueprint:
    per_finger = [
        rrb.TimeSeriesView(name=f"{finger} angle (rad)", origin=f"/angles/{finger}") for finger in _joint_groups(hand)
    ]
    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.Vertical(
                rrb.Spatial2DView(name="Video + 2D landmarks", origin="/video"),
                rrb.Spatial3DView(name="World landmarks (m)", origin="/world"),
            ),
            rrb.Tabs(
                rrb.Grid(*per_finger, name="Extracted angles: raw vs smoothed"),
                rrb.TextDocumentView(name="Metadata", origin="/metadata"),
                rrb.TextDocumentView(name="Handshape read-out", origin="/readout"),
            ),
            column_shares=[2, 3],
        ),
        rrb.TimePanel(state="expanded"),
        collapse_panels=False,
    )


# ---- reading recordings back (tests, sweeps, tools) ---------------------------------------


def recording_entities(path: str | Path) -> set[str]:
    """Entity paths stored in a recording (e.g. "/joints/index/dip/angle/simulated")."""
    from rerun.chunk import RrdReader

    return set(RrdReader(str(path)).store().schema().entity_paths())


def has_blueprint(path: str | Path) -> bool:
    """Whether the file carries a blueprint store (the default layout) beside its recording."""
    from rerun.chunk import RrdReader

    return bool(RrdReader(str(path)).blueprints())


def blueprint_views(path: str | Path) -> list[tuple[str, str, str]]:
    """The views of a recording's blueprint as (kind, name, origin), e.g. ("3D", "Hands: ...", "/")."""
    from rerun.chunk import RrdReader

    reader = RrdReader(str(path))
    views = []
    for store in reader.blueprints():
        for chunk in reader.stream(store=store):
            batch = chunk.to_record_batch()
            names = batch.schema.names
            if "ViewBlueprint:class_identifier" not in names:
                continue
            row = {k: batch.column(names.index(f"ViewBlueprint:{k}")).to_pylist()[-1]
                   for k in ("class_identifier", "display_name", "space_origin") if f"ViewBlueprint:{k}" in names}
            views.append(tuple((row.get(k) or [""])[0] for k in ("class_identifier", "display_name", "space_origin")))
    return sorted(views)  # type: ignore[arg-type]


def read_scalar_series(path: str | Path, timeline: str = STEP_TIMELINE) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """Every scalar series in a recording: entity path -> (timeline values, float64 values), sorted by time."""
    from rerun.chunk import RrdReader

    parts: dict[str, list[tuple[np.ndarray, np.ndarray]]] = {}
    for chunk in RrdReader(str(path)).stream():
        if chunk.is_static:
            continue
        batch = chunk.to_record_batch()
        names = batch.schema.names
        if "Scalars:scalars" not in names or timeline not in names:
            continue
        scalars = batch.column(names.index("Scalars:scalars"))
        times = batch.column(names.index(timeline)).cast("int64").to_numpy(zero_copy_only=False)
        values = scalars.flatten().to_numpy(zero_copy_only=False).astype(np.float64)
        if len(values) != len(times):
            raise SiLaError(f"{path}: {chunk.entity_path} has rows with several scalars; not a single series")
        parts.setdefault(chunk.entity_path, []).append((times, values))
    out = {}
    for entity, pieces in parts.items():
        times = np.concatenate([p[0] for p in pieces])
        values = np.concatenate([p[1] for p in pieces])
        order = np.argsort(times, kind="stable")
        out[entity] = (times[order], values[order])
    return out


def read_static_text(path: str | Path, entity: str = "/metadata") -> str:
    """The static TextDocument logged at `entity` (the metadata Markdown, with its JSON block)."""
    from rerun.chunk import RrdReader

    for chunk in RrdReader(str(path)).stream():
        if chunk.entity_path == entity and chunk.is_static:
            batch = chunk.to_record_batch()
            if "TextDocument:text" in batch.schema.names:
                return str(batch.column(batch.schema.names.index("TextDocument:text")).to_pylist()[-1][0])
    raise SiLaError(f"{path}: no text at {entity}")


def read_metadata(path: str | Path) -> dict[str, Any]:
    """The metadata dict a recording was written with (parsed back from its JSON block)."""
    text = read_static_text(path)
    block = text.split("```json", 1)[1].split("```", 1)[0]
    return json.loads(block)
