"""Rerun recordings: written with orchestrator.recordings, read back with Rerun's own reader."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from orchestrator import recordings
from orchestrator.cli import main
from sila_core.env.reward import TERMS
from sila_core.errors import SiLaError
from sila_core.evaluation import EvaluationResult, evaluate_retargeting
from sila_core.model.hand import FINGERS, JOINT_NAMES
from sila_core.motion import random_motion

STEPS = 200


@pytest.fixture(scope="module")
def result() -> EvaluationResult:
    return evaluate_retargeting(random_motion(0), steps=STEPS)


@pytest.fixture(scope="module")
def recording(result: EvaluationResult, tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("rec") / "nested" / "eval.rrd"  # the folder does not exist yet
    meta = recordings.evaluation_metadata(
        result, algorithm="retargeting", seed=0, hyperparameters={"lr": 3e-4, "net": [256, 256]}, trial="t0"
    )
    assert recordings.write_evaluation_recording(result, path, meta) == path
    return path


@pytest.fixture(scope="module")
def series(recording: Path) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    return recordings.read_scalar_series(recording)


def test_joint_series_equal_the_evaluation(result: EvaluationResult, series: dict) -> None:
    t = result.trace
    expected = {
        ("angle", "reference"): t.ref_angles,
        ("angle", "simulated"): t.sim_angles,
        ("velocity", "reference"): t.ref_velocities,
        ("velocity", "simulated"): t.sim_velocities,
    }
    for j, joint in enumerate(JOINT_NAMES):
        for (quantity, source), values in expected.items():
            entity = "/" + recordings.joint_entity(joint, quantity, source)
            steps, got = series[entity]
            np.testing.assert_array_equal(steps, np.arange(1, STEPS + 1))
            # Scalars are float64 in Rerun: the round trip is exact.
            np.testing.assert_array_equal(got, values[:, j], err_msg=entity)
        np.testing.assert_array_equal(series["/" + recordings.pd_target_entity(joint)][1], t.targets[:, j])


def test_reward_series(result: EvaluationResult, series: dict) -> None:
    t = result.trace
    for term in TERMS:
        np.testing.assert_array_equal(series[f"/reward/terms/{term}"][1], t.term_values[term])
        np.testing.assert_array_equal(series[f"/reward/errors/{term}"][1], t.term_errors[term])
    np.testing.assert_array_equal(series["/reward/total"][1], t.reward)
    cumulative = series["/reward/cumulative"][1]
    assert cumulative[-1] == pytest.approx(result.total, rel=1e-12)
    np.testing.assert_array_equal(series["/contact/penetration"][1], 1e3 * t.penetration)


def test_sim_time_timeline(result: EvaluationResult, recording: Path) -> None:
    seconds = recordings.read_scalar_series(recording, timeline=recordings.TIME_TIMELINE)["/reward/total"][0]
    np.testing.assert_allclose(seconds / 1e9, result.trace.time, atol=1e-9)  # a duration, in ns


def test_expected_entities(recording: Path) -> None:
    entities = recordings.recording_entities(recording)
    for finger in FINGERS:
        for kind in ("mcp", "pip", "dip"):
            for quantity in ("angle", "velocity"):
                for source in ("reference", "simulated"):
                    assert f"/joints/{finger}/{kind}/{quantity}/{source}" in entities
    for source in ("reference", "simulated"):
        assert f"/{source}_hand/fingertips" in entities
        assert f"/{source}_hand/fingertip_trail" in entities
        assert f"/{source}_hand/sila_hand" in entities  # the URDF root, from Rerun's URDF loader
        for joint in JOINT_NAMES:
            assert f"/{source}_hand/joint_transforms/{joint}" in entities
        assert any(e.startswith(f"/{source}_hand/sila_hand/visual_geometries/") for e in entities)
    for name in ("/reward/total", "/reward/cumulative", "/metadata"):
        assert name in entities


def test_blueprint_present(recording: Path) -> None:
    assert recordings.has_blueprint(recording)
    views = recordings.blueprint_views(recording)
    kinds = [v[0] for v in views]
    assert kinds.count("3D") == 1
    origins = {(kind, origin) for kind, _, origin in views}
    for finger in FINGERS:  # a plot per finger (angles, velocities and PD targets)
        assert ("TimeSeries", f"/joints/{finger}") in origins
        assert sum(o == f"/joints/{finger}" for _, _, o in views) == 3
    assert ("TimeSeries", "/reward/terms") in origins
    assert ("TimeSeries", "/reward/cumulative") in origins
    assert ("TimeSeries", "/contact") in origins


def test_no_collision_geometry(recording: Path) -> None:
    # Only the visuals are logged; the URDF's collision shapes would double the static chunks.
    assert not any("collision" in e for e in recordings.recording_entities(recording))


def test_metadata(result: EvaluationResult, recording: Path) -> None:
    meta = recordings.read_metadata(recording)
    assert meta["motion"] == result.motion
    assert meta["algorithm"] == "retargeting"
    assert meta["seed"] == 0
    assert meta["cumulative_reward"] == pytest.approx(result.total)
    assert meta["hyperparameters"] == {"lr": 3e-4, "net": [256, 256]}
    assert meta["trial"] == "t0"


def test_joint_transforms_follow_the_simulated_angles(result: EvaluationResult, recording: Path) -> None:
    from rerun.chunk import RrdReader

    j = JOINT_NAMES.index("index_dip")
    for chunk in RrdReader(str(recording)).stream():
        if chunk.entity_path == "/simulated_hand/joint_transforms/index_dip" and not chunk.is_static:
            batch = chunk.to_record_batch()
            quats = np.array([row[0] for row in batch.column(batch.schema.names.index("Transform3D:quaternion")).to_pylist()])
            frames = batch.column(batch.schema.names.index("Transform3D:child_frame")).to_pylist()
            break
    else:
        pytest.fail("no joint transform for index_dip")
    assert frames[0] == ["simulated/index_distal"]
    # A revolute joint about x with an identity origin rotation: q = (sin(a/2), 0, 0, cos(a/2)).
    angles = 2 * np.arctan2(quats[:, 0], quats[:, 3])
    np.testing.assert_allclose(angles, result.trace.sim_angles[:, j], atol=1e-6)  # float32 quaternions


def test_unwritable_path_is_a_clear_error(tmp_path: Path) -> None:
    blocker = tmp_path / "file.txt"
    blocker.write_text("not a folder")
    with pytest.raises(SiLaError, match="file.txt is a file, expected a folder"):
        recordings.check_recording_path(blocker / "sub" / "x.rrd")
    with pytest.raises(SiLaError, match="ending in .rrd"):
        recordings.check_recording_path(tmp_path / "x.txt")
    with pytest.raises(SiLaError, match="is a folder"):
        (tmp_path / "d.rrd").mkdir()
        recordings.check_recording_path(tmp_path / "d.rrd")


def test_evaluate_record_checks_the_path_before_the_episode(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture
) -> None:
    from orchestrator.commands import evaluate

    def must_not_run(*args: object, **kwargs: object) -> None:
        raise AssertionError("the episode ran before the recording path was checked")

    monkeypatch.setattr(evaluate, "evaluate_retargeting", must_not_run)
    blocker = tmp_path / "file.txt"
    blocker.write_text("")
    code = main(["evaluate", "no-such-motion.parquet", "--record", str(blocker / "x.rrd")])
    assert code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--record" in err[0] and "file.txt is a file" in err[0]


def test_train_record_checks_the_path_before_training(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture
) -> None:
    from orchestrator.commands import train

    monkeypatch.setattr(train, "train", lambda *a, **k: pytest.fail("training ran before the recording path was checked"))
    code = main(["train", "m.parquet", "--out", str(tmp_path / "out"), "--record", str(tmp_path / "x.txt")])
    assert code == 2
    assert "ending in .rrd" in capsys.readouterr().err


def test_evaluate_record_writes_a_recording(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    motion = tmp_path / "m.parquet"
    random_motion(1).save(motion)
    out = tmp_path / "out.rrd"
    assert main(["evaluate", str(motion), "--steps", "20", "--json", "--record", str(out)]) == 0
    assert out.is_file()
    assert out.stat().st_mode & 0o044, "a recording should be readable by others, as any output file"
    meta = recordings.read_metadata(out)
    assert meta["gains"]["kp"] == pytest.approx(0.22)
    assert meta["steps"] == 20
    assert "recording:" in capsys.readouterr().err


def test_evaluate_record_refuses_an_existing_file_and_clears_a_killed_writers_partial(
    tmp_path: Path, capsys: pytest.CaptureFixture
) -> None:
    motion = random_motion(1).save(tmp_path / "m.parquet")
    out = tmp_path / "out.rrd"
    leftover = tmp_path / ".out.rrd.0123456789ab.partial"  # what a SIGKILL mid-write leaves
    leftover.write_bytes(b"half a recording")
    assert main(["evaluate", str(motion), "--steps", "20", "--record", str(out)]) == 0
    assert out.is_file() and not leftover.exists()
    before = out.read_bytes()
    capsys.readouterr()
    assert main(["evaluate", str(motion), "--steps", "20", "--record", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "exists" in err[0] and "--overwrite" in err[0]
    assert out.read_bytes() == before
    assert main(["evaluate", str(motion), "--steps", "20", "--record", str(out), "--overwrite"]) == 0
    assert [p.name for p in tmp_path.iterdir() if p.name.startswith(".")] == []


def test_interrupted_write_leaves_no_file(result: EvaluationResult, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    path = tmp_path / "x.rrd"

    def boom(*args: object, **kwargs: object) -> None:
        raise KeyboardInterrupt  # as if the user pressed Ctrl-C mid-write

    monkeypatch.setattr(recordings, "_log_rewards", boom)
    with pytest.raises(KeyboardInterrupt):
        recordings.write_evaluation_recording(result, path, {})
    assert not path.exists()
    assert list(tmp_path.iterdir()) == []  # the temporary file is gone too


def test_interrupted_rewrite_keeps_the_previous_recording(
    result: EvaluationResult, recording: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    path = tmp_path / "x.rrd"
    path.write_bytes(recording.read_bytes())
    before = path.read_bytes()
    monkeypatch.setattr(recordings, "_log_hand", lambda *a, **k: (_ for _ in ()).throw(RuntimeError("disk full")))
    with pytest.raises(RuntimeError):
        recordings.write_evaluation_recording(result, path, {})
    assert path.read_bytes() == before
    assert recordings.has_blueprint(path)


def test_trial_recording_path(tmp_path: Path) -> None:
    assert recordings.trial_recording_path(tmp_path, "kp=0.2 kd/0.8") == tmp_path / "recordings" / "kp=0.2_kd_0.8.rrd"


# ---- extraction recordings ------------------------------------------------------------------


def _synthetic_extraction(frames: int = 12, height: int = 48, width: int = 64) -> dict:
    rng = np.random.default_rng(0)
    video = rng.integers(0, 255, size=(frames, height, width, 3), dtype=np.uint8)
    lm2d = rng.uniform(0.1, 0.9, size=(frames, 21, 2))
    lm2d[3] = np.nan  # no detection in frame 3
    world = rng.normal(0.0, 0.03, size=(frames, 21, 3))
    world[3] = np.nan
    raw = rng.uniform(0.0, 2.0, size=(frames, 15))
    smooth = np.clip(raw * 0.9, 0, 2)
    return {"frames": video, "landmarks_2d": lm2d, "world_landmarks": world, "raw_angles": raw,
            "smoothed_angles": smooth, "fps": 30.0}


def test_extraction_recording(tmp_path: Path) -> None:
    data = _synthetic_extraction()
    path = tmp_path / "extract.rrd"
    # A generator of frames, as a video reader would yield them.
    frames = (f for f in data.pop("frames"))
    recordings.write_extraction_recording(path, frames=frames, metadata={"video_path": "clip.mp4"}, **data)
    entities = recordings.recording_entities(path)
    for name in ("/video/frame", "/video/landmarks", "/video/skeleton", "/world/landmarks", "/world/skeleton", "/metadata"):
        assert name in entities, name
    assert recordings.has_blueprint(path)
    kinds = {v[0] for v in recordings.blueprint_views(path)}
    assert {"2D", "3D", "TimeSeries"} <= kinds
    series = recordings.read_scalar_series(path, timeline=recordings.FRAME_TIMELINE)
    for j, joint in enumerate(JOINT_NAMES):
        finger, kind = joint.rsplit("_", 1)
        np.testing.assert_array_equal(series[f"/angles/{finger}/{kind}/raw"][1], data["raw_angles"][:, j])
        np.testing.assert_array_equal(series[f"/angles/{finger}/{kind}/smoothed"][1], data["smoothed_angles"][:, j])
    assert recordings.read_metadata(path)["video_path"] == "clip.mp4"
    _check_landmark_rows(path, data["landmarks_2d"], width=64, height=48)


def _check_landmark_rows(path: Path, lm2d: np.ndarray, width: int, height: int) -> None:
    from rerun.chunk import RrdReader

    for chunk in RrdReader(str(path)).stream():
        if chunk.entity_path == "/video/landmarks" and not chunk.is_static:
            batch = chunk.to_record_batch()
            rows = batch.column(batch.schema.names.index("Points2D:positions")).to_pylist()
            break
    else:
        pytest.fail("no landmarks")
    assert len(rows) == len(lm2d)
    assert rows[3] == []  # no detection: an empty row, so nothing is drawn in that frame
    np.testing.assert_allclose(np.array(rows[0]), lm2d[0] * [width, height], rtol=1e-6)  # normalised -> pixels


@pytest.mark.parametrize("hand", ["human23", "shadow"])
def test_an_extraction_recording_plots_the_hand_models_own_joints(hand: str, tmp_path: Path) -> None:
    from sila_core.model.hands import hand_model

    names = hand_model(hand).joint_names
    data = _synthetic_extraction()
    data["raw_angles"] = np.random.default_rng(1).uniform(-0.3, 0.3, size=(12, len(names)))
    data["smoothed_angles"] = 0.5 * data["raw_angles"]
    path = recordings.write_extraction_recording(tmp_path / "e.rrd", metadata={}, hand=hand, **data)
    series = recordings.read_scalar_series(path, timeline=recordings.FRAME_TIMELINE)
    for j, joint in enumerate(names):
        finger, kind = joint.split("_", 1)
        np.testing.assert_array_equal(series[f"/angles/{finger}/{kind}/raw"][1], data["raw_angles"][:, j])
    with pytest.raises(SiLaError, match=f"raw_angles: shape \\(12, {len(names)}\\)"):
        recordings.write_extraction_recording(tmp_path / "x.rrd", metadata={}, **data)  # paper15's 15 expected


def test_extraction_recording_checks_shapes(tmp_path: Path) -> None:
    data = _synthetic_extraction()
    data["smoothed_angles"] = data["smoothed_angles"][:-1]
    with pytest.raises(SiLaError, match="smoothed_angles"):
        recordings.write_extraction_recording(tmp_path / "x.rrd", metadata={}, **data)
    data = _synthetic_extraction()
    data["frames"] = data["frames"][:-2]
    with pytest.raises(SiLaError, match="frames"):
        recordings.write_extraction_recording(tmp_path / "x.rrd", metadata={}, **data)
    assert not (tmp_path / "x.rrd").exists()


# ---- view -----------------------------------------------------------------------------------


def test_view_without_display_prints_the_command(
    recording: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture
) -> None:
    import subprocess

    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    monkeypatch.setattr("sys.platform", "linux")
    monkeypatch.setattr(subprocess, "run", lambda *a, **k: pytest.fail("tried to start a viewer"))
    sweep = tmp_path / "sweep"
    recs = recordings.recordings_dir(sweep)
    recs.mkdir(parents=True)
    for name in ("b.rrd", "a.rrd"):
        (recs / name).write_bytes(recording.read_bytes())
    assert main(["view", str(sweep)]) == 0
    out = capsys.readouterr().out
    assert "no display" in out
    assert f"rerun {recs / 'a.rrd'} {recs / 'b.rrd'}" in out


def test_view_viewer_that_cannot_start(recording: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture) -> None:
    import subprocess

    monkeypatch.setenv("DISPLAY", ":99")

    def cannot_start(*args: object, **kwargs: object) -> None:
        raise FileNotFoundError(2, "No such file or directory")

    monkeypatch.setattr(subprocess, "run", cannot_start)
    assert main(["view", str(recording)]) == 0
    assert f"rerun {recording}" in capsys.readouterr().out


def test_view_bad_path(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    assert main(["view", str(tmp_path / "missing.rrd")]) == 2
    assert main(["view", str(tmp_path)]) == 2  # a folder with no recordings
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 2 and all("error" in line for line in err)


@pytest.mark.parametrize(("name", "content", "words"), [
    ("text.rrd", b"I am text, not a Rerun recording\n", ["not a readable Rerun recording", "FourCC"]),
    ("empty.rrd", b"", ["not a readable Rerun recording", "too small"]),
    ("magic.rrd", b"RRF2" + bytes(60), ["not a readable Rerun recording"]),
    ("notes.txt", b"hello", ["not a Rerun recording, expected a .rrd file"]),
    ("folder.rrd", None, ["no .rrd files in it"]),
])
def test_view_refuses_what_is_not_a_readable_recording(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture, name: str, content, words: list[str]
) -> None:
    import subprocess

    monkeypatch.setattr(subprocess, "run", lambda *a, **k: pytest.fail("tried to start a viewer"))
    path = tmp_path / name
    if content is None:
        path.mkdir()
    else:
        path.write_bytes(content)
    assert main(["view", str(path)]) == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and err.startswith(f"sila-orchestrate view: error: {path}: "), err
    for w in words:
        assert w in err


def test_view_names_the_damaged_recording_of_a_folder(recording: Path, tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    (tmp_path / "a.rrd").write_bytes(recording.read_bytes())
    (tmp_path / "b.rrd").write_bytes(recording.read_bytes()[:200])  # a write cut short
    assert main(["view", str(tmp_path), "--print-command"]) == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and f"{tmp_path / 'b.rrd'}: not a readable Rerun recording" in err
    assert recordings.check_readable_recording(tmp_path / "a.rrd") == tmp_path / "a.rrd"


@pytest.mark.parametrize("hand", ["human23", "shadow", "leap"])
def test_every_hand_model_is_recorded_with_its_own_urdf(hand: str, tmp_path: Path) -> None:
    from rerun.chunk import RrdReader

    from sila_core.env import EnvConfig
    from sila_core.model.hands import hand_model
    from sila_core.sim import SimConfig

    spec = hand_model(hand)
    result = evaluate_retargeting(random_motion(1, hand=hand), steps=40,
                                  env_config=EnvConfig(sim=SimConfig(hand_model=hand)))
    path = recordings.write_evaluation_recording(result, tmp_path / "e.rrd", recordings.evaluation_metadata(result))
    entities = recordings.recording_entities(path)
    moving = [j for j in spec.joints if not j.fixed]
    for joint in moving:  # every URDF joint is animated, a coupled one too
        assert f"/simulated_hand/joint_transforms/{joint.name}" in entities, joint.name
    for joint, master, ratio in spec.coupled[:1]:  # Shadow's J1 follows its J2
        for chunk in RrdReader(str(path)).stream():
            if chunk.entity_path == f"/simulated_hand/joint_transforms/{joint.name}" and not chunk.is_static:
                batch = chunk.to_record_batch()
                quats = np.array([r[0] for r in batch.column(batch.schema.names.index("Transform3D:quaternion")).to_pylist()])
                break
        angle = 2 * np.arctan2(np.linalg.norm(quats[:, :3], axis=1), quats[:, 3])
        np.testing.assert_allclose(angle, np.abs(ratio * result.trace.sim_angles[:, master]), atol=1e-5)
