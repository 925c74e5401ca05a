"""ReferenceMotion: loading the authors' files, Parquet round trip, sampling, bad input."""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
import pytest

from sila_core.errors import MotionError
from sila_core.model.hand import JOINT_NAMES
from sila_core.motion import ClippedAnglesWarning, ReferenceMotion, load_motion, random_motion

AUTHOR_FRAMES = {"A": 41, "B": 45, "C": 39, "D": 46, "E": 46, "F": 54, "tuning_motion": 125}


@pytest.mark.parametrize("name", list(AUTHOR_FRAMES))
def test_authors_motions_load_with_the_right_shapes_and_values(authors_motion_dir: Path, name: str) -> None:
    path = authors_motion_dir / f"{name}.txt"
    raw = np.array(json.loads(path.read_text())["Frames"])
    if name == "tuning_motion":
        with pytest.warns(ClippedAnglesWarning, match=r"clipped \d+ angle"):
            motion = load_motion(path)
    else:
        motion = load_motion(path)
    assert motion.angles.shape == (AUTHOR_FRAMES[name], 15)
    assert motion.frame_duration == pytest.approx(0.03)
    assert motion.loop
    np.testing.assert_array_equal(motion.angles, np.clip(raw[:, 8:], 0.0, 2.0))
    assert motion.duration == pytest.approx((AUTHOR_FRAMES[name] - 1) * 0.03)


def _motion(loop: bool = True) -> ReferenceMotion:
    angles = np.linspace(0.0, 1.0, 5)[:, None] * np.arange(1, 16)[None, :] / 15.0
    return ReferenceMotion("ramp", angles, 0.1, loop=loop)


def test_parquet_round_trip_is_exact(tmp_path: Path) -> None:
    m = random_motion(3)
    m2 = ReferenceMotion(m.name, m.angles, m.frame_duration, m.loop, "src", {"hand": "right"})
    path = m2.save(tmp_path / "m.parquet")
    back = load_motion(path)
    np.testing.assert_array_equal(back.angles, m2.angles)
    assert (back.name, back.frame_duration, back.loop, back.source, back.metadata) == (
        m2.name, m2.frame_duration, m2.loop, "src", {"hand": "right"})
    table = pq.read_table(path)
    assert table.column_names == ["time", *JOINT_NAMES]
    assert [p.name for p in tmp_path.iterdir()] == ["m.parquet"], "no temporary file left behind"


def test_interpolation_at_and_between_frame_boundaries() -> None:
    m = _motion()
    for i in range(5):
        np.testing.assert_allclose(m.pose(i * 0.1 if i < 4 else 0.4 - 1e-12), m.angles[i], atol=1e-9)
    np.testing.assert_allclose(m.pose(0.15), 0.5 * (m.angles[1] + m.angles[2]))
    # Velocity = forward difference of the segment the time falls in.
    np.testing.assert_allclose(m.velocity(0.15), (m.angles[2] - m.angles[1]) / 0.1)


def test_wrap_around_and_non_looping() -> None:
    m = _motion()
    assert m.duration == pytest.approx(0.4)
    np.testing.assert_allclose(m.pose(0.4), m.angles[0], atol=1e-12)  # wraps to the start
    np.testing.assert_allclose(m.pose(0.45), m.pose(0.05))
    np.testing.assert_allclose(m.pose(-0.05), m.pose(0.35))
    assert m.phase(0.5) == pytest.approx(0.25)
    once = _motion(loop=False)
    np.testing.assert_allclose(once.pose(0.9), once.angles[-1])
    np.testing.assert_allclose(once.velocity(0.9), 0.0)
    assert once.phase(0.9) == 1.0


def test_random_motion_is_seeded_smooth_and_within_limits() -> None:
    a, b, c = random_motion(7), random_motion(7), random_motion(8)
    np.testing.assert_array_equal(a.angles, b.angles)
    assert not np.array_equal(a.angles, c.angles)
    assert a.angles.min() >= 0.0 and a.angles.max() <= 2.0
    step = np.abs(np.diff(a.angles, axis=0)).max()
    assert step < 0.25, "consecutive frames of a smooth motion differ by little"
    np.testing.assert_allclose(a.angles[0], a.angles[-1], atol=1e-9)  # it loops


def test_resample_keeps_the_motion() -> None:
    m = random_motion(1, duration_s=2.0, fps=30)
    r = m.resampled(120)
    assert r.duration == pytest.approx(m.duration)
    for t in (0.0, 0.31, 1.0, 1.7):
        np.testing.assert_allclose(r.pose(t), m.pose(t), atol=0.02)


# ---- bad input ---------------------------------------------------------------------------

def _write(tmp_path: Path, name: str, text: str) -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


def _frames(n: int = 3, width: int = 23, value: float = 0.5, last_angle: float | None = None) -> str:
    frames = [[0.03] + [value] * (width - 1) for _ in range(n)]
    if last_angle is not None:
        frames[-1][-1] = last_angle
    return json.dumps({"Loop": "wrap", "Frames": frames})


@pytest.mark.parametrize(
    ("name", "text", "match"),
    [
        ("bad.json", "{not json", "malformed JSON"),
        ("empty.json", "", "malformed JSON"),
        ("noframes.json", '{"Loop": "wrap"}', 'no "Frames"'),
        ("short.json", _frames(width=20), "has 20 values, expected 23"),
        ("nan.json", _frames(last_angle=float("nan")), "NaN or inf"),
        ("inf.json", _frames(last_angle=float("inf")), "NaN or inf"),
        ("text.json", _frames().replace("0.5]", '"x"]', 1), "non-numeric"),
        ("huge.json", _frames(value=4.0), "beyond \\+/-pi"),
        ("one.json", _frames(n=1), "expected at least 2"),
    ],
)
def test_bad_deepmimic_files_give_one_line_errors(tmp_path: Path, name: str, text: str, match: str) -> None:
    path = _write(tmp_path, name, text)
    with pytest.raises(MotionError, match=match) as info:
        load_motion(path)
    message = str(info.value)
    assert "\n" not in message and str(path) in message


def test_missing_and_corrupt_parquet(tmp_path: Path) -> None:
    with pytest.raises(MotionError, match="no such file"):
        load_motion(tmp_path / "nope.parquet")
    corrupt = tmp_path / "corrupt.parquet"
    corrupt.write_bytes(b"PAR1 this is not parquet")
    with pytest.raises(MotionError, match="not a readable Parquet"):
        load_motion(corrupt)
    good = random_motion(0).save(tmp_path / "good.parquet")
    table = pq.read_table(good).drop(["index_pip"])
    pq.write_table(table, tmp_path / "missing_col.parquet")
    with pytest.raises(MotionError, match="missing column.*index_pip"):
        load_motion(tmp_path / "missing_col.parquet")


def test_small_excursions_are_clipped_with_one_warning() -> None:
    angles = np.full((4, 15), 1.0)
    angles[0, 0], angles[1, 3], angles[2, 5] = -0.05, 2.1, 2.2
    with pytest.warns(ClippedAnglesWarning, match="clipped 3 angle") as record:
        m = ReferenceMotion("x", angles, 0.03)
    assert len(record) == 1
    assert m.angles.min() == 0.0 and m.angles.max() == 2.0


def test_nothing_is_written_on_failure(tmp_path: Path) -> None:
    (tmp_path / "a_file").write_text("not a folder")
    with pytest.raises(MotionError, match="a_file is a file, expected a folder"):
        random_motion(0).save(tmp_path / "a_file" / "such" / "m.parquet")
    with pytest.raises(MotionError, match="ending in .parquet"):
        random_motion(0).save(tmp_path / "m.txt")  # Parquet bytes under another name
    assert [p.name for p in tmp_path.iterdir()] == ["a_file"]
    locked = tmp_path / "locked"
    locked.mkdir()
    os.chmod(locked, 0o500)
    try:
        if os.access(locked, os.W_OK):
            pytest.skip("running as a user who can write anywhere; permission bits do not apply")
        with pytest.raises(MotionError, match="cannot write in"):
            random_motion(0).save(locked / "m.parquet")
        assert list(locked.iterdir()) == []
    finally:
        os.chmod(locked, 0o700)


def test_missing_folders_are_created_when_the_motion_is_written(tmp_path: Path) -> None:
    path = random_motion(0).save(tmp_path / "no" / "such" / "m.parquet")
    assert load_motion(path).num_frames == random_motion(0).num_frames


def test_saved_files_get_normal_permissions(tmp_path: Path) -> None:
    umask = os.umask(0o022)
    try:
        path = random_motion(0).save(tmp_path / "m.parquet")
    finally:
        os.umask(umask)
    assert (path.stat().st_mode & 0o777) == 0o644
