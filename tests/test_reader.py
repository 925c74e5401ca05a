"""The letter reader trained on real signers: its features, its parameter file, its committed
accuracy on the fixed held-out split, and how spelling and the CLI use it."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from sila_core.extraction.angles import skeleton_from_angles
from sila_core.motion.alphabet import ALPHABET
from sila_core.reader import LetterReader, ReaderError, default_reader, reads_right, viewer_landmarks
from sila_core.reader.features import handshape, orientation
from sila_core.reader.model import PARAMS_PATH

REPO = Path(__file__).resolve().parents[1]


def _rotation(rng: np.random.Generator) -> np.ndarray:
    q, r = np.linalg.qr(rng.normal(size=(3, 3)))
    q = q * np.sign(np.diag(r))
    return q if np.linalg.det(q) > 0 else -q


def test_handshape_features_ignore_scale_rotation_and_mirroring_but_orientation_does_not() -> None:
    rng = np.random.default_rng(0)
    p = skeleton_from_angles(np.array([ALPHABET[n].angles for n in "AKVW"]))
    moved = 3.7 * p @ _rotation(rng).T + np.array([0.1, -2.0, 0.5])
    mirrored = p * np.array([-1.0, 1.0, 1.0])
    np.testing.assert_allclose(handshape(moved), handshape(p), atol=1e-6)  # arccos of straight bones
    np.testing.assert_allclose(handshape(mirrored), handshape(p), atol=1e-6)
    # Orientation: |x| makes a mirrored hand agree; a turned hand does not.
    np.testing.assert_allclose(orientation(mirrored), orientation(p), atol=1e-12)
    assert np.abs(orientation(moved) - orientation(p)).max() > 0.1
    # Different shapes differ.
    assert np.abs(handshape(p[0]) - handshape(p[2])).max() > 0.1


def test_viewer_frame_holds_the_palm_up_and_facing_the_viewer() -> None:
    lm = viewer_landmarks(np.zeros(15))[0]
    palm = lm[9] - lm[0]
    assert np.allclose(palm / np.linalg.norm(palm), [0.0, -1.0, 0.0])  # fingers up (y is down)
    # The palm's normal, on the palm side, points at the viewer (negative z).
    from sila_core.extraction.angles import palm_frame

    assert palm_frame(lm)[2][2] < -0.99


def test_the_committed_reader_loads_and_its_json_round_trips() -> None:
    reader = default_reader()
    assert reader.meta["provenance"]["trained_by"] == "python benchmarks/reader.py"
    again = LetterReader.from_json(json.loads(json.dumps(reader.as_json())))
    lm = viewer_landmarks(np.array([ALPHABET[n].angles for n in ALPHABET]))
    np.testing.assert_allclose(again.probabilities(lm), reader.probabilities(lm), atol=1e-6)
    assert "J" not in reader.classes and "Z" not in reader.classes  # movements, not handshapes
    assert reads_right("2", "V") and reads_right("V", "V") and not reads_right("V", "U")


@pytest.mark.parametrize(
    "mutate, message",
    [
        (lambda d: "{not json", "not JSON"),
        (lambda d: {**d, "version": 99}, "version 99"),
        (lambda d: {**d, "classes": ["A"]}, "classes"),
        (lambda d: {**d, "standardize": {**d["standardize"], "scale": d["standardize"]["scale"][:-1]}}, "standardize.scale"),
        (lambda d: {**d, "layers": [{**d["layers"][0], "bias": [float("nan")] * len(d["layers"][0]["bias"])}]}, "bias"),
        (lambda d: {**d, "layers": [{**d["layers"][0], "activation": "tanh"}]}, "activation"),
        (lambda d: {**d, "features": {**d["features"], "count": 3}}, "features.count"),
    ],
)
def test_a_bad_parameter_file_gives_a_one_line_error(tmp_path: Path, mutate, message: str) -> None:
    data = json.loads(PARAMS_PATH.read_text())
    bad = mutate(data)
    path = tmp_path / "reader.json"
    path.write_text(bad if isinstance(bad, str) else json.dumps(bad))
    with pytest.raises(ReaderError) as err:
        LetterReader.load(path)
    text = str(err.value)
    assert "\n" not in text and str(path) in text and message in text, text
    with pytest.raises(ReaderError, match="cannot read"):
        LetterReader.load(tmp_path / "missing.json")


def test_the_reader_reproduces_its_committed_held_out_accuracy(shared_data: Path) -> None:
    """The fixed split: Roboflow's valid/ and test/ photos (sources never in train/) and the odd
    half of the digit photos. From the landmark cache where it is fresh, else MediaPipe on these
    photos alone (about 300 small images)."""
    from sila_core.reader import data as rdata
    from sila_core.reader import train as rtrain

    reader = default_reader()
    cache = REPO / "artifacts" / "reader"
    held = rdata.held_out_roboflow(shared_data, cache)
    digits = rdata.load_digits(shared_data, cache)
    committed = reader.meta["held_out"]
    for ls, mask, key in ((held, None, "roboflow_static_letters"), (digits, digits.split == "odd", "digits")):
        s = rtrain.samples(ls, reader.feature_set, reader.orientation, mask)
        read = rtrain.predict_features(reader, s.x)
        right = sum(reads_right(c, r) for c, r in zip(s.labels, read, strict=True))
        print(f"{key}: {right}/{len(read)}")
        assert (right, len(read)) == (committed[key]["right"], committed[key]["samples"])
    # Nothing of the held-out photos' sources was trained on.
    assert held.split.tolist() and set(held.split) <= {"valid", "test"}


def test_spelling_reads_against_the_text_by_both_readers() -> None:
    from sila_core.control import make_controller
    from sila_core.legibility import spell_score
    from sila_core.motion.words import SpellingConfig, compose

    controller, env_config = make_controller("feedback")
    result = spell_score(controller, compose("VOX", SpellingConfig(rate=6)), env_config)
    # Against twin classes V (held as U) is right; against the text it is not.
    assert result.letters_correct == 3 and result.read_text == "UOX"
    assert result.template_right_text == 2 and result.template_cer_text == pytest.approx(1 / 3)
    # The reader of real hands read every hold, from the hand's landmarks.
    assert len(result.human_read_text) == 3 and "?" not in result.human_read_text
    assert result.human_right_text == sum(r.human_read == c for r, c in zip(result.letters, "VOX", strict=True))


def test_read_cli_takes_a_reader(capsys: pytest.CaptureFixture[str]) -> None:
    from orchestrator.cli import main
    from sila_core.motion import shipped_motion_path

    path = str(shipped_motion_path("A"))
    assert main(["read", path, "--reader", "human"]) == 0
    out = capsys.readouterr().out
    assert "reader of real hands" in out and " A p " in out
    assert main(["read", path]) == 0
    assert "read-out of" in capsys.readouterr().out


def test_a_forearm_hand_is_seen_palm_out_by_its_own_kinematics() -> None:
    from sila_core.extraction.angles import palm_frame
    from sila_core.model.hands import hand_model
    from sila_core.reader.hand import hand_viewer_landmarks

    n = len(hand_model("human23").joint_names)
    lm = hand_viewer_landmarks(np.zeros(n), "human23")[0]
    u, _, normal = palm_frame(lm)
    assert u[1] < -0.95 and normal[2] < -0.95  # fingers up, palm to the viewer
    turned = np.zeros(n)
    turned[1] = 1.2  # wrist flexion: the hand bends, and the reader's orientation features see it
    assert palm_frame(hand_viewer_landmarks(turned, "human23")[0])[0][1] > -0.5
    np.testing.assert_allclose(hand_viewer_landmarks(np.zeros(15)), viewer_landmarks(np.zeros(15)))


def test_extract_reads_real_photos_with_the_reader(shared_data: Path, tmp_path: Path,
                                                   capsys: pytest.CaptureFixture[str]) -> None:
    from orchestrator.cli import main
    from sila_core.motion import load_motion

    folder = shared_data / "images" / "asl_digits" / "Dataset" / "3"
    if not folder.is_dir():
        pytest.skip(f"{folder} not found")
    out = tmp_path / "three.parquet"
    assert main(["extract", str(folder), "--out", str(out), "--read", "--quiet"]) == 0
    text = capsys.readouterr().out
    assert "read-out of 3" in text and "reader of real hands, 3" in text
    held = json.loads(load_motion(out).metadata["readout_reader"])["held_shapes"]
    assert all(h["image"].endswith(".JPG") for h in held)
    assert sum(h["read"] == "3" for h in held) >= 0.8 * len(held)  # 18 of the 20 photos are detected
    out2 = tmp_path / "three_templates.parquet"
    assert main(["extract", str(folder), "--out", str(out2), "--read", "--quiet", "--reader", "templates"]) == 0
    assert "reader of real hands" not in capsys.readouterr().out
    assert "readout_reader" not in load_motion(out2).metadata


def test_read_cli_reads_a_human23_motion_with_the_reader(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    from orchestrator.cli import main
    from sila_core.motion.words import SpellingConfig, compose

    path = compose("VOX", SpellingConfig(rate=1.5), hand="human23").save(tmp_path / "vox.parquet")
    assert main(["read", str(path), "--reader", "human"]) == 0
    out = capsys.readouterr().out
    assert "reader of real hands" in out and " V p " in out and " X p " in out
