"""The manual alphabet table, read back by the fingertip distance."""

from __future__ import annotations

import numpy as np
import pytest

from sila_core.errors import ConfigError
from sila_core.motion.alphabet import ALPHABET, CLASSES, handshape
from sila_core.motion.letters import HANDSHAPES
from sila_core.motion.readout import ReadoutConfig, classify

FINGERTIPS = ReadoutConfig(distance="fingertips")


def test_the_table_holds_every_letter_and_digit() -> None:
    assert set(ALPHABET) == set("ABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789")
    for shape in ALPHABET.values():
        assert shape.angles.shape == (15,) and np.all((shape.angles >= 0) & (shape.angles <= 2))
        assert shape.description


def test_a_to_f_are_the_shipped_letters() -> None:
    for letter, angles in HANDSHAPES.items():
        np.testing.assert_array_equal(ALPHABET[letter].angles, angles)


def test_twins_are_identical_to_their_shape_and_read_as_it() -> None:
    twins = {n: s for n, s in ALPHABET.items() if s.twin_of}
    assert {"P": "K", "Q": "G", "H": "U", "J": "I", "Z": "D"}.items() <= {n: s.twin_of for n, s in twins.items()}.items()
    for name, shape in twins.items():
        assert shape.twin_reason, name
        np.testing.assert_array_equal(shape.angles, ALPHABET[shape.twin_of].angles)
        assert shape.reads_as == shape.twin_of and ALPHABET[shape.twin_of].twin_of is None
    assert set(CLASSES) == {n for n, s in ALPHABET.items() if s.twin_of is None}


def test_every_shape_reads_back_as_its_class_and_classes_stay_apart() -> None:
    assert FINGERTIPS.library == CLASSES
    for name, shape in ALPHABET.items():
        reading = classify(shape.angles[None], FINGERTIPS)[0]
        assert reading.nearest == shape.reads_as and reading.distance == pytest.approx(0.0, abs=1e-9), name
        # The nearest other class is at least 2 cm (RMS over the fingertips) away.
        assert reading.runner_up_distance > 20.0, (name, reading)


def test_a_small_perturbation_still_reads_right() -> None:
    rng = np.random.default_rng(0)
    for name in CLASSES:
        noisy = np.clip(ALPHABET[name].angles + rng.normal(0, 0.05, 15), 0, 2)
        assert classify(noisy[None], FINGERTIPS)[0].nearest == name


def test_an_unknown_character_is_a_one_line_error() -> None:
    with pytest.raises(ConfigError, match=r"character '\?' has no handshape, expected a letter A-Z or a digit 0-9"):
        handshape("?")
    assert handshape("q").name == "Q"
