"""`sila-orchestrate extract` and `capture`: bad input, one-line errors, nothing written; headless cv2."""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
from pathlib import Path

import cv2
import numpy as np
import pytest

from orchestrator.cli import main
from sila_core.motion import load_parquet
from sila_core.sim.contact import ContactModel, ProjectionConfig

REPO = Path(__file__).resolve().parents[1]


def _write_video(path: Path, frames: list[np.ndarray], fps: float = 25.0) -> Path:
    h, w = frames[0].shape[:2]
    writer = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*"mp4v"), fps, (w, h))
    assert writer.isOpened()
    for f in frames:
        writer.write(f)
    writer.release()
    return path


@pytest.fixture(scope="module")
def clips(shared_data: Path, tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    src = shared_data / "video" / "hand_fist_to_open.mp4"
    if not src.is_file():
        pytest.skip(f"{src} not found")
    d = tmp_path_factory.mktemp("clips")
    cap = cv2.VideoCapture(str(src))
    real = []
    while len(real) < 40:
        ok, f = cap.read()
        assert ok
        real.append(f)
    cap.release()
    gray = np.full_like(real[0], 128)
    truncated = d / "truncated.mp4"
    data = src.read_bytes()
    truncated.write_bytes(data[: int(len(data) * 0.8)])  # moov first: opens, then runs out
    return {
        "short": _write_video(d / "short.mp4", real),
        "no_hand": _write_video(d / "no_hand.mp4", [gray] * 30),
        "few_hands": _write_video(d / "few_hands.mp4", real[:8] + [gray] * 32),
        "truncated": truncated,
    }


def _fails(capsys: pytest.CaptureFixture[str], argv: list[str], names: str, out: Path) -> str:
    rc = main(argv)
    err = capsys.readouterr().err.strip()
    assert rc == 2, err
    lines = err.splitlines()
    assert len(lines) == 1, err
    assert names in lines[0], lines[0]
    assert not out.exists()
    assert not list(out.parent.glob(f".{out.name}*")), "a temporary file was left behind"
    return lines[0]


def test_missing_file(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "m.parquet"
    line = _fails(capsys, ["extract", str(tmp_path / "nope.mp4"), "--out", str(out)], "nope.mp4", out)
    assert "no such file" in line


def test_not_a_video(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    fake = tmp_path / "clip.mp4"
    fake.write_text("this is not a video\n")
    out = tmp_path / "m.parquet"
    assert "not a readable video" in _fails(
        capsys, ["extract", str(fake), "--out", str(out), "--quiet"], "clip.mp4", out
    )
    garbage = tmp_path / "photo.jpg"
    garbage.write_bytes(np.random.default_rng(0).integers(0, 256, 4000, dtype=np.uint8).tobytes())
    assert "not a readable image" in _fails(capsys, ["extract", str(garbage), "--out", str(out)], "photo.jpg", out)


def test_empty_folder(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    empty = tmp_path / "empty"
    empty.mkdir()
    (empty / "notes.txt").write_text("no images here")
    out = tmp_path / "m.parquet"
    assert "empty folder" in _fails(capsys, ["extract", str(empty), "--out", str(out)], "empty", out)


def test_unwritable_output(clips: dict[str, Path], tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    (tmp_path / "a_file").write_text("not a folder")
    out = tmp_path / "a_file" / "such" / "m.parquet"
    line = _fails(capsys, ["extract", str(clips["short"]), "--out", str(out)], "m.parquet", out)
    assert "a_file is a file, expected a folder" in line
    existing = tmp_path / "old.parquet"
    existing.write_bytes(b"the user's")
    line = _fails(capsys, ["extract", str(clips["short"]), "--out", str(existing)], "old.parquet", out)
    assert "exists" in line and "--overwrite" in line and existing.read_bytes() == b"the user's"
    folder_out = tmp_path / "a_folder"
    folder_out.mkdir()
    rc = main(["extract", str(clips["short"]), "--out", str(folder_out)])
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 2 and len(err) == 1 and "is a folder" in err[0]


def test_bad_record_path(clips: dict[str, Path], tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    pytest.importorskip("orchestrator.recordings")  # without it, --record is skipped with a warning
    out = tmp_path / "m.parquet"
    (tmp_path / "a_file").write_text("not a folder")
    rrd = tmp_path / "a_file" / "x.rrd"
    argv = ["extract", str(clips["short"]), "--out", str(out), "--record", str(rrd)]
    assert "a_file is a file, expected a folder" in _fails(capsys, argv, "x.rrd", out)


def test_truncated_video(clips: dict[str, Path], tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "m.parquet"
    line = _fails(capsys, ["extract", str(clips["truncated"]), "--out", str(out), "--quiet"], "truncated.mp4", out)
    assert "truncated or corrupt" in line


def test_video_without_a_hand(clips: dict[str, Path], tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "m.parquet"
    line = _fails(capsys, ["extract", str(clips["no_hand"]), "--out", str(out), "--quiet"], "no_hand.mp4", out)
    assert "detection rate 0%" in line


def test_video_with_too_few_detections(
    clips: dict[str, Path], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "m.parquet"
    line = _fails(capsys, ["extract", str(clips["few_hands"]), "--out", str(out), "--quiet"], "few_hands.mp4", out)
    rate = float(re.search(r"detection rate ([0-9.]+)%", line).group(1))  # type: ignore[union-attr]
    assert 0 < rate < 50 and "below the 50% needed" in line


def test_extract_video_with_record_and_trim(
    clips: dict[str, Path], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out, rrd = tmp_path / "short.parquet", tmp_path / "short.rrd"
    rc = main(["extract", str(clips["short"]), "--out", str(out), "--fps", "20", "--trim", "--record", str(rrd)])
    captured = capsys.readouterr()
    assert rc == 0, captured.err
    assert re.search(r"40/40 processed, hand detected in 100.0% so far", captured.err)
    m = load_parquet(out)
    assert m.fps == pytest.approx(20.0)
    assert m.metadata["detection_rate"] == "1.0000" and m.metadata["trim"] != "none"
    try:
        import orchestrator.recordings  # noqa: F401, PLC0415
    except ImportError:
        assert "--record skipped" in captured.err
    else:
        assert rrd.is_file() and rrd.stat().st_size > 0
        from orchestrator.recordings import read_static_text  # noqa: PLC0415

        assert read_static_text(rrd, "/readout").startswith("read-out of short")
    assert m.metadata["angles_method"].startswith("fit:")
    assert json.loads(m.metadata["readout"])["library"][:6] == ["A", "B", "C", "D", "E", "F"]


def test_extract_read_and_method(shared_data: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    folder = shared_data / "images" / "asl_digits" / "Dataset" / "3"
    if not folder.is_dir():
        pytest.skip(f"{folder} not found")
    out = tmp_path / "three.parquet"
    assert main(["extract", str(folder), "--out", str(out), "--read", "--quiet"]) == 0
    text = capsys.readouterr().out
    print(text)
    assert "read-out of 3: 3 held shape(s)" in text and "  3 (thumb, index and middle up)" in text
    held = json.loads(load_parquet(out).metadata["readout"])["held_shapes"]
    assert [h["nearest"] for h in held] == ["5", "3", "5"] and held[1]["runner_up"] != "3"
    vec = tmp_path / "three_vectors.parquet"
    assert main(["extract", str(folder), "--out", str(vec), "--method", "vectors", "--quiet"]) == 0
    assert load_parquet(vec).metadata["angles_method"].startswith("vectors")
    assert not np.array_equal(load_parquet(vec).angles, load_parquet(out).angles)


def test_extract_single_image(shared_data: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    image = shared_data / "images" / "thumbs_up" / "thumb_up.jpg"
    if not image.is_file():
        pytest.skip(f"{image} not found")
    out = tmp_path / "thumb.parquet"
    assert main(["extract", str(image), "--out", str(out), "--hold", "0.5"]) == 0, capsys.readouterr().err
    m = load_parquet(out)
    assert m.metadata["kind"] == "images" and m.metadata["images_total"] == "1"
    assert "hold 0.5s" in m.metadata["timing"]
    np.testing.assert_array_equal(m.angles[0], 0.0)


def test_extract_feasible_takes_every_frame_out_of_overlap(shared_data: Path, tmp_path: Path) -> None:
    # The thumbs-up footage, fitted onto this hand, puts the thumb inside the curled fingers in
    # most frames (up to 11 mm deep at 30 fps); --feasible moves each such frame out.
    video = shared_data / "video" / "fist_to_thumbs_up.mp4"
    if not video.is_file():
        pytest.skip(f"{video} not found")
    raw, feasible = tmp_path / "raw.parquet", tmp_path / "feasible.parquet"
    common = ["--fps", "10", "--max-hands", "1", "--quiet"]
    assert main(["extract", str(video), "--out", str(raw), *common]) == 0
    assert main(["extract", str(video), "--out", str(feasible), "--feasible", *common]) == 0
    before, after = load_parquet(raw), load_parquet(feasible)
    with ContactModel() as model:
        assert max(model.deepest(q) for q in before.angles) > 5e-3
        assert max(model.deepest(q) for q in after.angles) <= ProjectionConfig().tolerance
    note = after.metadata["contact_projection"]
    assert note.endswith("(tolerance 0.5 mm)") and int(note.split()[0]) > 0
    assert "contact_projection" not in before.metadata


def test_image_without_a_hand(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    blank = tmp_path / "blank.png"
    cv2.imwrite(str(blank), np.full((240, 320, 3), 200, np.uint8))
    out = tmp_path / "m.parquet"
    assert "detection rate 0%" in _fails(
        capsys, ["extract", str(blank), "--out", str(out), "--quiet"], "blank.png", out
    )


# ---- capture -------------------------------------------------------------------------------------
def test_capture_without_a_camera(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "clip.mp4"
    line = _fails(capsys, ["capture", "--camera", "99", "--seconds", "1", "--out", str(out)], "camera 99", out)
    assert "cannot open the video device" in line


def test_capture_records_from_a_source(
    clips: dict[str, Path], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    # Any OpenCV source goes through the same loop as a webcam; a file stands in for one here.
    out = tmp_path / "clip.mp4"
    assert main(["capture", "--camera", str(clips["short"]), "--seconds", "1", "--out", str(out)]) == 0
    assert "25 frames at 25 fps" in capsys.readouterr().out
    cap = cv2.VideoCapture(str(out))
    assert cap.isOpened() and int(cap.get(cv2.CAP_PROP_FRAME_COUNT)) == 25
    cap.release()


def test_capture_bad_output(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "clip.txt"
    assert "expected a file name ending in" in _fails(capsys, ["capture", "--out", str(out)], "clip.txt", out)


# ---- environment ---------------------------------------------------------------------------------
def test_cv2_imports_headless() -> None:
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY", "QT_QPA_PLATFORM")}
    code = (
        "import cv2, re, importlib.metadata as md\n"
        "gui = re.search(r'GUI:\\s*(\\S+)', cv2.getBuildInformation()).group(1)\n"
        "dists = sorted(d.metadata['Name'] for d in md.distributions() if d.metadata['Name'].lower().startswith('opencv'))\n"
        "print(gui, ','.join(dists))\n"
    )
    res = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=60)
    assert res.returncode == 0, res.stderr
    gui, dists = res.stdout.split()
    assert gui == "NONE"
    # One OpenCV distribution, the headless one (mediapipe's opencv-contrib-python would clash).
    assert dists.split(",") == ["opencv-python-headless"]


def test_mediapipe_stays_behind_one_module() -> None:
    importers = []
    for root in ("sila_core", "orchestrator"):
        for path in (REPO / root).rglob("*.py"):
            if re.search(r"^\s*(import mediapipe|from mediapipe)", path.read_text(), re.M):
                importers.append(path.relative_to(REPO).as_posix())
    assert importers == ["sila_core/extraction/mediapipe_hands.py"]
    code = "import sys, sila_core.extraction, orchestrator.commands.extract; print('mediapipe' in sys.modules)"
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120, cwd=REPO)
    assert res.returncode == 0 and res.stdout.strip() == "False", res.stderr
