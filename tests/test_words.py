"""Composing fingerspelled words, and their legibility read-out."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from sila_core.control.retargeting import RetargetingController, ZeroActionController
from sila_core.env import EnvConfig
from sila_core.errors import ConfigError
from sila_core.legibility import edit_distance, read_holds, spell_score
from sila_core.motion import load_motion
from sila_core.motion.alphabet import ALPHABET
from sila_core.motion.readout import DISTANCES, ReadoutConfig
from sila_core.motion.transitions import TransitionConfig
from sila_core.motion.wordlist import HELD_OUT, TRAINING
from sila_core.motion.words import OPEN, SpellingConfig, compose, letter_holds, min_jerk


def _times(motion) -> np.ndarray:
    return np.arange(motion.angles.shape[0]) * motion.frame_duration


def test_a_word_starts_and_ends_open_and_holds_each_letter() -> None:
    cfg = SpellingConfig(rate=4.0, hold_fraction=0.5, edge_s=0.25)
    m = compose("CAB", cfg)
    np.testing.assert_allclose(m.angles[0], OPEN)
    np.testing.assert_allclose(m.angles[-1], OPEN)
    holds = letter_holds(m)
    assert [h.char for h in holds] == ["C", "A", "B"]
    tc = SpellingConfig().transitions
    for k, h in enumerate(holds):
        assert h.start == pytest.approx(0.25 + k * 0.25 + 0.125) and h.end == pytest.approx(0.25 + (k + 1) * 0.25)
        approached = h.start + min(tc.approach * (h.end - h.start), tc.approach_max_s)
        h_end = (approached + h.end) / 2  # after any approach to a contact
        np.testing.assert_allclose(m.pose(h_end), ALPHABET[h.char].angles, atol=1e-9)
    # Without the approach each shape is held from the hold's start.
    still = compose("CAB", replace(cfg, transitions=TransitionConfig(approach=0.0)))
    for h in letter_holds(still):
        np.testing.assert_allclose(still.pose((h.start + h.end) / 2), ALPHABET[h.char].angles, atol=1e-9)
    assert m.duration == pytest.approx(0.25 + 3 * 0.25 + 0.125 + 0.25, abs=m.frame_duration)
    assert not m.loop


def test_transitions_are_minimum_jerk() -> None:
    u = np.linspace(0, 1, 101)
    s = min_jerk(u)
    assert s[0] == 0 and s[-1] == 1 and np.all(np.diff(s) >= 0)
    ds = np.gradient(s, u)
    assert abs(ds[0]) < 1e-3 and abs(ds[-1]) < 1e-3  # zero velocity at both ends
    assert s[50] == pytest.approx(0.5)


def test_a_double_letter_releases_and_returns() -> None:
    m = compose("LL", SpellingConfig(rate=4.0, release=0.5))
    first, second = letter_holds(m)
    between = m.pose((first.end + second.start) / 2)
    np.testing.assert_allclose(between, 0.5 * ALPHABET["L"].angles, atol=0.05)


def test_a_space_is_a_pause_at_the_open_hand() -> None:
    m = compose("A B", SpellingConfig(rate=4.0))
    a, b = letter_holds(m)
    np.testing.assert_allclose(m.pose(a.end + 0.25 - 0.01), OPEN, atol=1e-9)
    assert b.start - a.end == pytest.approx(0.25 + 0.125)


@pytest.mark.parametrize("text, message", [
    ("HELLO!", "character '!' in 'HELLO!' has no handshape"),
    ("   ", "expected letters A-Z, digits 0-9 and spaces"),
])
def test_unknown_characters_are_one_line_errors(text: str, message: str) -> None:
    with pytest.raises(ConfigError, match=message) as info:
        compose(text)
    assert "\n" not in str(info.value)


def test_bad_spelling_settings_are_refused() -> None:
    for kw in ({"rate": 0.0}, {"rate": float("nan")}, {"hold_fraction": 1.0}, {"release": -0.1}):
        with pytest.raises(ConfigError, match="expected a number in"):
            SpellingConfig(**kw)


def test_the_reference_reads_back_every_letter_and_digit() -> None:
    text = "".join(ALPHABET)
    m = compose(text, SpellingConfig(rate=8.0))
    for distance in DISTANCES:  # the spelling read-out's, and the one calibrated on photos
        readings = read_holds(m.angles, _times(m), letter_holds(m), ReadoutConfig(distance=distance))
        assert len(readings) == len(text) and all(r.correct for r in readings), [r.reading.nearest for r in readings]


def test_a_saved_word_keeps_its_letters(tmp_path) -> None:
    m = compose("HI 2", SpellingConfig(rate=5.0))
    back = load_motion(m.save(tmp_path / "w.parquet"))
    assert letter_holds(back) == letter_holds(m)


def test_spelled_scores_are_per_2000_steps_and_the_feedback_leads() -> None:
    m = compose("QUIZ", SpellingConfig(rate=6.0))
    retarget = spell_score(RetargetingController(), m)
    feedback = spell_score(ZeroActionController(), m, EnvConfig.residual())
    assert retarget.evaluation.steps == feedback.evaluation.steps == int(m.duration * 240 + 1e-9)
    assert retarget.score_per_2000 == pytest.approx(retarget.evaluation.total / retarget.evaluation.steps * 2000)
    assert feedback.score_per_2000 > retarget.score_per_2000
    assert feedback.read_text == "GUID" and feedback.character_error_rate == 0.0


def test_edit_distance() -> None:
    assert edit_distance("KITTEN", "SITTING") == 3 and edit_distance("", "AB") == 2 and edit_distance("AB", "AB") == 0


def test_held_out_words_are_disjoint_from_training_words() -> None:
    assert len(HELD_OUT) == 50 and not set(HELD_OUT) & set(TRAINING)


def test_vox_quiz_jumpy_on_human23_reads_back_as_the_text() -> None:
    # Every letter of the text is its own class on the human-range hand: the read-out, against
    # the text itself, has no twin to hide behind (V, Q, Z, J and P are each their own sign).
    from sila_core.env import EnvConfig
    from sila_core.evaluation import evaluate_retargeting
    from sila_core.legibility import read_holds, word_steps
    from sila_core.motion.readout import ReadoutConfig
    from sila_core.sim import SimConfig

    text = "VOX QUIZ JUMPY"
    motion = compose(text, SpellingConfig(rate=4), hand="human23")
    assert motion.hand_model == "human23" and motion.angles.shape[1] == 23
    config = EnvConfig(sim=SimConfig(hand_model="human23"))
    result = evaluate_retargeting(motion, word_steps(motion, config), config)
    readings = read_holds(result.trace.sim_angles, result.trace.time, letter_holds(motion),
                          ReadoutConfig(distance="fingertips", hand_model="human23"))
    assert "".join(r.read for r in readings) == text.replace(" ", "")
