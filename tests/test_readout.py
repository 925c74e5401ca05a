"""Handshape read-out: the library, held shapes of motions (SiLa's, the authors', a simulated
one), the `read` command, and the confusion matrix over the real ASL digit photos."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from orchestrator.cli import main
from sila_core.errors import ConfigError
from sila_core.extraction.fit import METHODS
from sila_core.extraction.pipeline import ExtractionConfig, detect_images, detection_angles, image_files
from sila_core.model.hand import JOINT_LOWER, JOINT_UPPER
from sila_core.model.hands import hand_model as hand_model_spec
from sila_core.motion import ReferenceMotion, load_motion
from sila_core.motion.alphabet import ALPHABET, CLASSES
from sila_core.motion.letters import HANDSHAPES, LETTERS, letter_motion
from sila_core.motion.readout import (
    LIBRARIES,
    READOUT_WEIGHTS,
    ReadoutConfig,
    calibrate_weights,
    classify,
    distances,
    read_motion,
    reads_as,
)

DIGITS = LIBRARIES["digits"]
DIGITS_ONLY = ReadoutConfig(names=DIGITS)
# Targets of the read-out over the real digit photos (default method, digits library).
MIN_OVERALL, MIN_PER_DIGIT = 0.8, 0.5


def test_library_is_the_alphabet_within_limits() -> None:
    assert LIBRARIES["all"] == tuple(ALPHABET) and ReadoutConfig().library == CLASSES
    assert "".join(LIBRARIES["letters"]) == "ABCDEFGHIJKLMNOPQRSTUVWXYZ" and "".join(DIGITS) == "0123456789"
    for shape in ALPHABET.values():
        assert np.all((shape.angles >= JOINT_LOWER) & (shape.angles <= JOINT_UPPER))
    np.testing.assert_array_equal(ALPHABET["A"].angles, HANDSHAPES["A"])
    # The digits are ten classes on their own; with the letters, 0 4 6 9 and 2 join their twins.
    assert DIGITS_ONLY.library == DIGITS
    assert {d: reads_as(d) for d in DIGITS if reads_as(d) != d} == {"0": "O", "2": "U", "4": "B", "6": "W", "9": "F"}
    # Every shape reads as its class, and the nearest other class is some way off: 0.05 rad among
    # A-F and the digits; letters that differ by the thumb alone (G and L, A and S) are closer,
    # the thumb being the joint the weights trust least.
    for names in (*LIBRARIES.values(), tuple("ABCDEF") + DIGITS):
        config = ReadoutConfig(names=names)
        label = dict(zip(map(reads_as, config.library), config.library, strict=True))
        apart = 0.05 if set(names) <= set("ABCDEF0123456789") else 0.025
        for name in names:
            r = classify(ALPHABET[name].angles[None], config)[0]
            assert r.nearest == label[reads_as(name)] and r.distance == 0.0 and r.runner_up_distance > apart, (name, r)


def test_held_shapes_of_sila_letters() -> None:
    for letter in LETTERS:
        held = read_motion(letter_motion(letter))
        names = [h.reading.nearest for h in held]
        # open hand -> the letter -> open hand
        assert names[0] == names[2] == "5" and names[1] == reads_as(letter), (letter, names)
        hold = held[1]
        # The shape is reached at 0.9 s and left at 1.9 s (StaticMotionTiming); the band widens that.
        assert 0.5 <= hold.start_s <= 0.9 and 1.9 <= hold.end_s < 2.3


def test_no_hold_in_a_moving_motion() -> None:
    t = np.linspace(0, 2, 61)
    angles = 1.0 + 0.9 * np.sin(2 * np.pi * 1.5 * t)[:, None] * np.ones(15)
    assert read_motion(ReferenceMotion("wave", angles, 1 / 30)) == []


def test_readout_config_validates() -> None:
    with pytest.raises(ConfigError):
        ReadoutConfig(names=("?", "A"))
    with pytest.raises(ConfigError):  # twins: one class only
        ReadoutConfig(names=("F", "9"))
    with pytest.raises(ConfigError):
        ReadoutConfig(distance="pixels")
    with pytest.raises(ConfigError):
        ReadoutConfig(weights=(1.0,) * 14)


def test_read_command_on_files(authors_motion_dir: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["read", str(authors_motion_dir / "B.txt"), "--library", "letters"]) == 0
    out = capsys.readouterr().out
    assert "B (flat hand" in out and "runner-up" in out
    assert main(["read", "sila_core/motion/shipped/D.parquet"]) == 0
    assert " D (index up" in capsys.readouterr().out
    assert main(["read", "sila_core/motion/shipped/D.parquet", "--library", "digits", "--distance", "fingertips"]) == 0
    out = capsys.readouterr().out
    assert "fingertip" in out and "(mm)" in out and " D (" not in out
    assert main(["read", str(tmp_path / "missing.parquet")]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "missing.parquet" in err


def test_read_a_simulated_motion(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    from sila_core.evaluation import evaluate_retargeting  # noqa: PLC0415

    ref = letter_motion("B")
    res = evaluate_retargeting(ref, steps=int(ref.duration * 240))
    # The simulated joints overshoot the limits by a hair; a motion file holds angles in [0, 2].
    sim = ReferenceMotion("B-simulated", np.clip(res.trace.sim_angles, 0, 2), 1 / 240, source="PD-tracked SiLa hand")
    path = sim.save(tmp_path / "sim.parquet")
    assert main(["read", str(path), "--library", "letters"]) == 0
    out = capsys.readouterr().out
    print(out)
    held = read_motion(load_motion(path), ReadoutConfig(names=tuple(LETTERS)))
    assert any(h.reading.nearest == "B" and h.end_s - h.start_s > 0.5 for h in held)


# ---- real photos of the ASL digits ---------------------------------------------------------
@pytest.fixture(scope="module")
def digit_readings(shared_data: Path) -> dict[str, dict[int, list[np.ndarray | None]]]:
    """Per method, per digit: the angles of each photo (None where no hand is detected)."""
    root = shared_data / "images" / "asl_digits" / "Dataset"
    if not root.is_dir():
        pytest.skip(f"{root} not found")
    out: dict[str, dict[int, list[np.ndarray | None]]] = {m: {} for m in METHODS}
    for digit in range(10):
        per_image = detect_images(image_files(root / str(digit)), ExtractionConfig())
        for m in METHODS:
            out[m][digit] = [
                detection_angles(max(d, key=lambda x: x.image_area), m) if d else None for d in per_image
            ]
    return out


def _confusion(readings: dict[int, list[np.ndarray | None]], half: int | None,
               config: ReadoutConfig = DIGITS_ONLY) -> np.ndarray:
    """Rows the true digit, columns the class read (config.library)."""
    labels = config.library
    cm = np.zeros((10, len(labels)), dtype=np.int64)
    for digit, angles in readings.items():
        kept = [a for i, a in enumerate(angles) if a is not None and (half is None or i % 2 == half)]
        for r in classify(np.array(kept), config):
            cm[digit, labels.index(r.nearest)] += 1
    return cm


def _per_digit(cm: np.ndarray, config: ReadoutConfig = DIGITS_ONLY) -> np.ndarray:
    """Share of each digit's photos read as the digit's class (its twins' class counts)."""
    right = [cm[d, config.library.index(next(n for n in config.library if reads_as(n) == reads_as(str(d))))]
             for d in range(10)]
    return np.array(right) / np.maximum(cm.sum(axis=1), 1)


def _table(cm: np.ndarray, title: str, config: ReadoutConfig = DIGITS_ONLY) -> str:
    per = _per_digit(cm, config)
    right = int(round(float((per * cm.sum(axis=1)).sum())))
    used = [j for j, label in enumerate(config.library) if cm[:, j].any() or label in DIGITS]
    lines = [f"{title}: {right}/{cm.sum()} = {right / cm.sum():.1%} correct (rows true, columns read)"]
    lines.append("      " + " ".join(f"{config.library[j]:>3}" for j in used) + "   right")
    for d in range(10):
        lines.append(f"  {d}:  " + " ".join(f"{cm[d, j]:>3}" for j in used) + f"   {per[d]:4.0%}")
    return "\n".join(lines)


def test_digit_confusion_matrix(digit_readings: dict[str, dict[int, list[np.ndarray | None]]]) -> None:
    """Over the digits library (the headline), and over the whole alphabet: there 0 4 6 9 and 2
    are read as their letter twins' classes (O B W F U), which count as right."""
    default = ExtractionConfig().method
    everything = ReadoutConfig()
    report = []
    for m in METHODS:
        for half, what in ((None, "all detected photos"), (1, "held-out odd half")):
            report.append(_table(_confusion(digit_readings[m], half), f"{m}, digits library ({what})"))
            cm = _confusion(digit_readings[m], half, everything)
            report.append(_table(cm, f"{m}, all library ({what})", everything))
    print("\n" + "\n".join(report))
    for half in (None, 1):
        cm = _confusion(digit_readings[default], half)
        per = _per_digit(cm)
        assert np.trace(cm) / cm.sum() >= MIN_OVERALL, _table(cm, default)
        assert per.min() >= MIN_PER_DIGIT, _table(cm, default)


def test_shipped_weights_are_the_calibration(digit_readings: dict[str, dict[int, list[np.ndarray | None]]]) -> None:
    """READOUT_WEIGHTS = calibrate_weights on the even half of the photos, default method."""
    readings, truths = [], []
    for digit, angles in digit_readings[ExtractionConfig().method].items():
        kept = [a for a in angles[0::2] if a is not None]
        readings += kept
        truths += [ALPHABET[str(digit)].angles] * len(kept)
    w = calibrate_weights(np.array(readings), np.array(truths))
    print("\ncalibrated weights: " + " ".join(f"{v:.2f}" for v in w))
    np.testing.assert_allclose(w, READOUT_WEIGHTS, atol=0.05)


def test_calibrated_distance_reads_best(digit_readings: dict[str, dict[int, list[np.ndarray | None]]]) -> None:
    """On the held-out odd half: the calibrated weights against a plain mean angle error and
    the fingertip distance (forward kinematics, palm frame), both methods."""
    lib = np.array([ALPHABET[d].angles for d in DIGITS])
    fingertips = ReadoutConfig(names=DIGITS, distance="fingertips")
    scores: dict[str, dict[str, float]] = {}
    for m in METHODS:
        kept = [(d, a) for d, angles in digit_readings[m].items() for a in angles[1::2] if a is not None]
        y = np.array([d for d, _ in kept])
        x = np.array([a for _, a in kept])
        by = {
            "mean angle": np.abs(x[:, None] - lib[None]).mean(-1),
            "fingertips": distances(x, fingertips),
            "calibrated": distances(x, DIGITS_ONLY),
        }
        scores[m] = {k: float((v.argmin(1) == y).mean()) for k, v in by.items()}
    print("\nheld-out half, share read right: " + "; ".join(
        f"{m}: " + ", ".join(f"{k} {v:.1%}" for k, v in s.items()) for m, s in scores.items()))
    default = scores[ExtractionConfig().method]
    assert default["calibrated"] >= max(default["mean angle"], default["fingertips"])


def test_the_authors_letters_read_as_themselves(authors_motion_dir: Path) -> None:
    """The paper authors' FrankMocap captures of A-F, another real source than the digit photos:
    the held shape of each furthest from the open hand, read against SiLa's letters."""
    letters = ReadoutConfig(names=tuple(LETTERS))
    lines, right = [""], 0
    for letter in LETTERS:
        held = read_motion(load_motion(authors_motion_dir / f"{letter}.txt"), letters)
        # The letter's hold is the one furthest from the open hand the captures start from.
        r = max(held, key=lambda h: float(h.angles.sum())).reading
        right += r.nearest == letter
        lines.append(f"  {letter}: read {r.nearest} ({r.distance:.3f}), runner-up {r.runner_up} ({r.runner_up_distance:.3f})")
    print("\nauthors' letters:" + "\n".join(lines))
    # Measured: A-F read right, F only just (0.290, C 0.298: their F's circle is open).
    assert right >= 5


def test_a_hand_with_a_wrist_reads_the_handshape_apart_from_a_lean_of_the_whole_hand() -> None:
    from sila_core.motion.alphabet import alphabet
    from sila_core.motion.alphabet_human23 import orientation_difference_deg, shape_distance_mm
    from sila_core.motion.readout import ORIENTATION_MM_PER_DEG

    table = alphabet("human23")
    config = ReadoutConfig(distance="fingertips", hand_model="human23")
    wrist = list(hand_model_spec("human23").wrist_joints)
    upright = [n for n in config.library if table[n].orientation == "up" and table[n].movement is None]
    leaned = np.array([table[n].angles for n in upright])
    # The lean real signers' photos show (forearm -0.37, flexion 0.16, deviation -0.13 rad): through
    # the elbow's frame it moves the fingertips more than some handshapes differ.
    leaned[:, wrist] = (-0.37, 0.16, -0.13)
    assert [r.nearest for r in classify(leaned, config)] == upright
    # The distance is the handshape's and the orientation's, each as the alphabet measures it.
    g, q = table["G"].angles, table["Q"].angles
    d = distances(q, config)[list(config.library).index("G")]
    expected = np.hypot(shape_distance_mm(q, g), ORIENTATION_MM_PER_DEG * orientation_difference_deg(q, g))
    assert d == pytest.approx(expected, rel=1e-9)
    assert [r.nearest for r in classify(np.array([g, q]), config)] == ["G", "Q"]


def test_on_a_hand_without_a_wrist_the_fingertip_distance_is_the_handshape_alone() -> None:
    from sila_core.motion.alphabet import alphabet

    config = ReadoutConfig(distance="fingertips", hand_model="leap")
    table = alphabet("leap")
    a, b = (table[n].angles for n in config.library[:2])
    from sila_core.model.kinematics import HandKinematics

    kin = HandKinematics(hand="leap")
    rms = 1000.0 * np.sqrt(((kin.fingertips(a) - kin.fingertips(b)) ** 2).sum(axis=1).mean())
    assert distances(a, config)[1] == pytest.approx(rms, rel=1e-9)
