"""SiLa's own letter motions A-F: shipped files, shapes, and the comparison with the authors'."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from sila_core.errors import ConfigError
from sila_core.model.hand import JOINT_LOWER, JOINT_UPPER, NUM_JOINTS
from sila_core.motion import load_deepmimic, load_parquet, shipped_motion_path
from sila_core.motion.letters import (
    HANDSHAPES,
    LETTERS,
    OPEN_HAND,
    StaticMotionTiming,
    distance_matrix,
    held_pose,
    letter_motion,
    nearest_neighbour_confusion,
    static_shape_motion,
)


@pytest.mark.parametrize("letter", LETTERS)
def test_shipped_file_equals_generator(letter: str) -> None:
    path = shipped_motion_path(letter)
    assert path.is_file(), f"{path} missing: run python -m sila_core.motion.letters"
    shipped = load_parquet(path)
    fresh = letter_motion(letter)
    assert shipped.name == fresh.name
    assert shipped.frame_duration == pytest.approx(fresh.frame_duration, abs=1e-15)
    assert shipped.loop is True
    np.testing.assert_array_equal(shipped.angles, fresh.angles)
    assert shipped.metadata == fresh.metadata


@pytest.mark.parametrize("letter", LETTERS)
def test_motion_structure(letter: str) -> None:
    m = letter_motion(letter)
    assert m.angles.shape[1] == NUM_JOINTS
    assert np.all(m.angles >= JOINT_LOWER) and np.all(m.angles <= JOINT_UPPER)
    # Starts and ends on the open hand, so the wrap is continuous.
    np.testing.assert_array_equal(m.angles[0], OPEN_HAND)
    np.testing.assert_array_equal(m.angles[-1], OPEN_HAND)
    # The shape is held for the hold duration (within one frame).
    timing = StaticMotionTiming()
    held = np.all(np.isclose(m.angles, HANDSHAPES[letter][None, :]), axis=1)
    assert abs(held.sum() * m.frame_duration - timing.hold_s) <= 1.5 * m.frame_duration
    # Smooth: no frame-to-frame jump bigger than the quintic's peak step.
    step = np.abs(np.diff(m.angles, axis=0)).max()
    assert step < 2.0 * 1.875 * m.frame_duration / timing.transition_s + 1e-9
    np.testing.assert_allclose(held_pose(m), HANDSHAPES[letter])


def test_shapes_are_distinct() -> None:
    d = distance_matrix(HANDSHAPES, HANDSHAPES)
    off = d[~np.eye(len(LETTERS), dtype=bool)]
    assert off.min() > 0.2


def test_described_features() -> None:
    s = HANDSHAPES
    fingers = slice(3, 15)
    assert np.all(s["A"][fingers] >= 0.9) and s["A"][:3].sum() < 1.0  # fist, thumb alongside
    assert np.all(s["B"][fingers] == 0) and s["B"][0] >= 1.0  # flat, thumb across palm
    assert np.all((s["C"][fingers] > 0.3) & (s["C"][fingers] < 1.2))  # curved, not closed
    assert np.all(s["D"][3:6] == 0) and np.all(s["D"][6:15] > 0.7)  # index up
    assert np.all(s["F"][6:15] == 0) and np.all(s["F"][3:6] > 0.7)  # three up


def test_timing_validation() -> None:
    with pytest.raises(ConfigError):
        StaticMotionTiming(hold_s=-1.0)
    with pytest.raises(ConfigError):
        StaticMotionTiming(frame_duration=0.0)
    with pytest.raises(ConfigError):
        letter_motion("Z")
    m = static_shape_motion(HANDSHAPES["B"], "B", StaticMotionTiming(hold_s=2.0, frame_duration=0.03))
    assert m.frame_duration == 0.03


def test_confusion_against_authors(authors_motion_dir: Path) -> None:
    theirs = {L: held_pose(load_deepmimic(authors_motion_dir / f"{L}.txt")) for L in LETTERS}
    d = distance_matrix(HANDSHAPES, theirs)
    conf = nearest_neighbour_confusion(HANDSHAPES, theirs)
    print("\nmean |dq| (rows ours, cols authors')\n", np.round(d, 3), "\n", conf)
    assert conf.sum() == len(LETTERS)
    # Measured 2026-12-14: A, B, D, F nearest to their own letter; C and E are not (see README).
    assert np.trace(conf) >= 4
